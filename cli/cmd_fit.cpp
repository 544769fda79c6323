// masonry fit SCENE.json --out DIR: form diagram -> least-squares diagrams -> best fit.
#include "cli/commands.h"
#include "pipeline/outputs.h"
#include "pipeline/report.h"

namespace masonry::cli {
namespace {

struct FitArgs {
  std::string scene;
  std::string out;
  std::vector<std::string> sets;
  bool quiet = false;
  bool strict = false;
  bool retry = false;
  int hausdorff_refine = 0;  // 0: the scene's fit.hausdorff_refine, else adaptive
  bool no_hausdorff = false;
};

int run_fit(const FitArgs& a) {
  const pipeline::RunOptions ro{a.quiet, "fit"};
  gen::AtomicOutputDir::check(a.out, {a.scene});
  gen::Scene scene = gen::load_scene(a.scene, a.sets);
  ro.warn(a.scene, scene.warnings);
  const pipeline::FitStage fit = pipeline::run_fit(std::move(scene), {.hausdorff_refine = a.hausdorff_refine, .skip_hausdorff = a.no_hausdorff, .retry = a.retry}, ro);
  gen::AtomicOutputDir out(a.out);
  pipeline::write_fit_outputs(out, fit, true);
  out.write("report.json", pipeline::fit_report(fit).dump(2) + "\n");
  out.commit();
  ro.log("wrote " + a.out + "/{report.json, thrust.obj, diagrams.json, form.svg, force.svg}");
  if (a.strict && (fit.net.status != gen::FitStatus::Converged || !fit.net.self_supporting)) return kExitStrict;
  return kExitOk;
}

}  // namespace

CLI::App* add_fit_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<FitArgs>();
  CLI::App* cmd = app.add_subcommand("fit", "Fit a self-supporting thrust network to the scene's target (paper §3-5)");
  cmd->add_option("scene", args->scene, "Scene file (JSON, see scenes/README.md)")->required();
  cmd->add_option("--out", args->out, "Output folder (created; written atomically)")->required();
  cmd->add_option("--set", args->sets, "Override a scene key: --set fit.max_angle_deg=0.001 (repeatable)");
  cmd->add_option("--hausdorff-refine", args->hausdorff_refine, "Fixed Hausdorff target sampling, subdivisions per triangle (default: fit.hausdorff_refine, else adaptive from fit.hausdorff_error)")
      ->check(CLI::Range(1, 64));
  cmd->add_flag("--no-hausdorff", args->no_hausdorff, "Skip the Hausdorff distance (as fit.hausdorff = false; report keys null, hausdorff_skipped true)");
  cmd->add_flag("--quiet,-q", args->quiet, "No progress on stderr");
  cmd->add_flag("--retry", args->retry, "When the fit gives no surface, try a grid form diagram (~576 square cells), then fit.method=reciprocal; report which was used");
  cmd->add_flag("--strict", args->strict, "Exit 6 unless the result is converged and self-supporting");
  cmd->callback([args, &exit_code] { exit_code = guarded([&] { return run_fit(*args); }); });
  return cmd;
}

}  // namespace masonry::cli
