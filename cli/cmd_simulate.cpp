// masonry simulate SCENE.json --out DIR: Bullet stability protocols on an assembly scene.
#include "cli/commands.h"
#include "pipeline/outputs.h"
#include "pipeline/report.h"
#include "sim/recording_io.h"

namespace masonry::cli {
namespace {

struct SimArgs {
  std::string scene, out, protocol, preset;
  std::vector<std::string> sets;
  int block = -1;
  bool record = false, quiet = false, fail_on_collapse = false;
};

int run_simulate(const SimArgs& a) {
  gen::AtomicOutputDir::check(a.out, {a.scene});
  const pipeline::RunOptions ro{a.quiet, "simulate"};
  std::vector<std::string> sets = a.sets;
  if (!a.preset.empty()) sets.push_back("simulation.preset=" + a.preset);
  const sim::AssemblyScene sc = pipeline::load_assembly_scene(
      a.scene, sets, "/assembly: missing; `simulate` runs validation assemblies: use `masonry run` for a target scene", ro);
  const pipeline::Protocol protocol = pipeline::parse_protocol(a.protocol.empty() ? sc.protocol : a.protocol, "--protocol");
  const int block = a.block >= 0 ? a.block : sc.load_block;
  const pipeline::SimulateStage s = pipeline::run_simulate(sc, protocol, block, a.record, ro);
  gen::AtomicOutputDir out(a.out);
  out.write("report.json", pipeline::simulate_report(sc, s).dump(2) + "\n");
  if (s.static_ok) pipeline::write_interfaces(out, sc.assembly, s.static_interfaces, s.static_result, s.static_load);
  if (a.record) {
    out.write("sequence.csv", sim::recording_csv(s.recording));
    out.write("sequence.json", sim::recording_json(s.recording));
    out.write("collapse.glb", sim::recording_glb(sc.assembly, s.recording));
    pipeline::write_frames(out, sc.assembly, s.recording);
  }
  out.commit();
  return a.fail_on_collapse && !s.release.stable ? kExitCollapsed : kExitOk;
}

}  // namespace

CLI::App* add_simulate_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<SimArgs>();
  CLI::App* cmd = app.add_subcommand("simulate", "Bullet stability protocols on an assembly scene");
  cmd->add_option("scene", args->scene, "Scene file with an `assembly` key (scenes/README.md)")->required();
  cmd->add_option("--out", args->out, "Output folder (created; written atomically)")->required();
  cmd->add_option("--protocol", args->protocol, "formwork | point-load | tilt (default: the scene's, else formwork)")
      ->check(CLI::IsMember({"formwork", "point-load", "tilt"}));
  cmd->add_option("--preset", args->preset, "screening | reference")->check(CLI::IsMember({"screening", "reference"}));
  cmd->add_option("--block", args->block, "Block loaded by the point-load protocol (default: the assembly's)");
  cmd->add_option("--set", args->sets, "Override a scene key: --set assembly.arch.thickness=0.12 (repeatable)");
  cmd->add_flag("--record", args->record, "Write sequence.csv, sequence.json and collapse.glb (animation)");
  cmd->add_flag("--fail-on-collapse", args->fail_on_collapse, "Exit 7 when the structure does not stand");
  cmd->add_flag("--quiet,-q", args->quiet, "No progress on stderr");
  cmd->callback([args, &exit_code] { exit_code = guarded([&] { return run_simulate(*args); }); });
  return cmd;
}

}  // namespace masonry::cli
