// masonry run SCENE.json --out DIR: the whole job on a scene, one report.
// Target scenes: form diagram -> best fit -> blocks -> Bullet (blocks on supports and formwork,
// formwork removed, point load ramped to collapse, recorded) -> report, pictures, exports.
// Assembly scenes: release (formwork removal) -> point-load collapse (recorded) -> static
// verdicts.
#include "cli/commands.h"
#include "pipeline/outputs.h"
#include "pipeline/report.h"
#include "sim/recording_io.h"
#include "verify/rbe_svg.h"

namespace masonry::cli {
namespace {

struct RunArgs {
  std::string scene, out;
  std::vector<std::string> sets;
  bool quiet = false, fail_on_collapse = false, retry = false, sequential = false;
  std::string formats = "glb,obj";
  std::string bed = "250x210";
};

int run_target(const RunArgs& a, const std::string& text) {
  const pipeline::RunOptions ro{a.quiet, "run", !a.sequential};
  const std::set<std::string> formats = pipeline::parse_formats(a.formats);
  gen::PrintKitOptions print;
  print.bed_mm = gen::parse_bed(a.bed, "--bed");
  const pipeline::TargetRun t = pipeline::run_target(text, a.scene, ro, {.retry = a.retry}, print);
  const pipeline::FitStage& fit = t.fit;
  if (t.stopped_after_fit) {
    pipeline::write_failed_fit(fit, a.out, "run");
    return kExitStrict;
  }
  const gen::Scene& sc = fit.scene;
  const pipeline::BlocksStage& b = *t.blocks;
  const pipeline::GeneratedSimulation& g = *t.simulation;
  gen::AtomicOutputDir out(a.out);
  pipeline::write_fit_outputs(out, fit, true);
  pipeline::write_block_outputs(out, sc, b, formats);
  pipeline::write_block_forces(out, fit, b);
  if (t.statics->error.empty())
    pipeline::write_interfaces(out, t.statics->assembly.assembly, t.statics->interfaces, t.statics->lp, "none", &t.statics->contact);
  out.write("sequence.csv", sim::recording_csv(g.recording));
  out.write("collapse.glb", sim::recording_glb(g.assembly.assembly, g.recording));
  pipeline::write_frames(out, g.assembly.assembly, g.recording);
  out.write("report.json", pipeline::run_report(fit, b, *t.statics, g, t.verdicts_concurrent ? std::optional<double>(t.verdicts_wall_s) : std::nullopt).dump(2) + "\n");
  out.commit();
  ro.log("wrote " + a.out +
         "/{report.json, thrust.obj, diagrams.json, form.svg, force.svg, pattern.svg, render.png, parts.json, parts.csv, " +
         "block_forces.json, " + (t.statics->error.empty() ? "interfaces.json, " : "") +
         "collapse.glb, sequence.csv, frame_*.png" + (formats.count("glb") ? ", blocks.glb" : "") +
         (formats.count("obj") ? ", blocks.obj" : "") + (formats.count("stl") ? ", stl/" : "") +
         (formats.count("3mf") ? ", plates/" : "") + "}");
  return a.fail_on_collapse && !g.load.release.stable ? kExitCollapsed : kExitOk;
}

int run_all(const RunArgs& a) {
  gen::AtomicOutputDir::check(a.out, {a.scene});
  const std::string text = pipeline::scene_text(a.scene, a.sets);
  if (!sim::has_assembly(text)) return run_target(a, text);
  const pipeline::RunOptions ro{a.quiet, "run"};
  const sim::AssemblyScene sc = pipeline::load_assembly_scene(a.scene, a.sets, "expected an assembly", ro);
  const pipeline::AssemblyRun r = pipeline::run_assembly(sc, ro);
  gen::AtomicOutputDir out(a.out);
  out.write("report.json", pipeline::assembly_run_report(sc, r).dump(2) + "\n");
  out.write("sequence.csv", sim::recording_csv(r.recording));
  out.write("collapse.glb", sim::recording_glb(sc.assembly, r.recording));
  out.write("equilibrium.svg", verify::rbe_svg(sc.assembly, r.interfaces, r.loaded, sc.name + " (point load)"));
  pipeline::write_interfaces(out, sc.assembly, r.interfaces, r.unloaded, "none");
  pipeline::write_frames(out, sc.assembly, r.recording);
  out.commit();
  return a.fail_on_collapse && !r.load.release.stable ? kExitCollapsed : kExitOk;
}

}  // namespace

CLI::App* add_run_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand(
      "run", "The whole job: form diagram, fit, blocks, Bullet formwork removal and point-load collapse, report and exports");
  cmd->add_option("scene", args->scene, "Scene file")->required();
  cmd->add_option("--out", args->out, "Output folder (created; written atomically)")->required();
  cmd->add_option("--set", args->sets, "Override a scene key (repeatable)");
  cmd->add_option("--formats", args->formats, "Block exports: comma list of stl, 3mf, glb, obj (default glb,obj)");
  cmd->add_option("--bed", args->bed, "Printer bed WxD [mm] the print kit is packed onto (default 250x210)");
  cmd->add_flag("--retry", args->retry, "When the fit gives no surface, try a grid form diagram (~576 square cells), then fit.method=reciprocal; report which was used");
  cmd->add_flag("--fail-on-collapse", args->fail_on_collapse, "Exit 7 when the structure does not stand");
  cmd->add_flag("--quiet,-q", args->quiet, "No progress on stderr");
  cmd->add_flag("--sequential", args->sequential,
                "Run the static verdicts, then Bullet, on one thread (default: side by side on two threads when the machine has two)");
  cmd->callback([args, &exit_code] { exit_code = guarded([&] { return run_all(*args); }); });
  return cmd;
}

}  // namespace masonry::cli
