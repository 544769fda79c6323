// masonry form SCENE.json --out DIR: the structurally-informed form diagram (paper §4) alone.
#include "cli/commands.h"
#include "pipeline/outputs.h"
#include "pipeline/report.h"

namespace masonry::cli {
namespace {

struct FormArgs {
  std::string scene, out;
  std::vector<std::string> sets;
  bool quiet = false;
};

int run_form(const FormArgs& a) {
  gen::AtomicOutputDir::check(a.out, {a.scene});
  const pipeline::RunOptions ro{a.quiet, "form"};
  gen::Scene scene = gen::load_scene(a.scene, a.sets);
  ro.warn(a.scene, scene.warnings);
  const pipeline::FormStage f = pipeline::run_form(std::move(scene), ro);
  gen::AtomicOutputDir out(a.out);
  pipeline::write_form_outputs(out, f);
  out.write("report.json", pipeline::form_report(f).dump(2) + "\n");
  out.commit();
  ro.log("wrote " + a.out + "/{form_diagram.json, field.svg, form.svg, report.json}");
  return kExitOk;
}

}  // namespace

CLI::App* add_form_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<FormArgs>();
  CLI::App* cmd = app.add_subcommand("form", "Generate the structurally-informed form diagram Γ+ (paper §4)");
  cmd->add_option("scene", args->scene, "Scene file with form_diagram.generate")->required();
  cmd->add_option("--out", args->out, "Output folder (created; written atomically)")->required();
  cmd->add_option("--set", args->sets, "Override a scene key (repeatable)");
  cmd->add_flag("--quiet,-q", args->quiet, "No progress on stderr");
  cmd->callback([args, &exit_code] { exit_code = guarded([&] { return run_form(*args); }); });
  return cmd;
}

}  // namespace masonry::cli
