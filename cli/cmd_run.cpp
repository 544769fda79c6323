// masonry run SCENE.json --out DIR: the whole job on a scene, one report.
// Assembly scenes: release (formwork removal) -> point-load collapse (recorded) -> static
// verdicts. Target scenes need the blocks stage (not available yet): a clear error, no output.
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.h"
#include "common.h"
#include "masonry/generator/errors.h"
#include "masonry/generator/output.h"
#include "masonry/generator/scene.h"
#include "masonry/sim/assembly_scene.h"
#include "masonry/sim/recording_io.h"
#include "masonry/verify/rbe_svg.h"

namespace masonry::cli {
namespace {

using Json = nlohmann::ordered_json;

struct RunArgs {
  std::string scene, out;
  std::vector<std::string> sets;
  bool quiet = false, fail_on_collapse = false;
};

int run_all(const RunArgs& a) {
  sim::AssemblyScene sc = load_assembly_scene(
      a.scene, a.sets,
      "run on a target scene needs the blocks stage, not available yet: use `masonry fit` for the thrust network, or an "
      "assembly scene");
  auto log = [&](const std::string& s) {
    if (!a.quiet) std::cerr << "[masonry run] " << s << "\n";
  };
  log(sc.kind + ": " + std::to_string(sc.assembly.blocks.size()) + " blocks, preset " + sc.settings.preset);
  sim::Recording rec;
  sim::LoadReport lr;
  std::vector<verify::Interface> ifs;
  verify::RbeResult st, sl;
  try {
    lr = sim::run_point_load(sc.assembly, sc.settings, sc.load_block, &rec);
    ifs = verify::find_interfaces(sc.assembly);
    st = verify::solve_rbe(sc.assembly, ifs, verify::LoadPattern::None);
    sl = verify::solve_rbe(sc.assembly, ifs, verify::LoadPattern::PointLoad, lr.block);
  } catch (const std::invalid_argument& e) {
    if (dynamic_cast<const InvalidInput*>(&e)) throw;
    throw InvalidInput(a.scene + ": " + e.what());
  }
  log(std::string("Bullet: ") + (lr.release.stable ? "stands" : "collapses") + ", collapse load factor " +
      std::to_string(lr.collapse_load_factor) + "; LP: " + (st.feasible ? "equilibrium" : "no equilibrium") +
      ", load factor " + std::to_string(sl.load_factor));
  Json r;
  r["scene"] = sc.name;
  r["command"] = "run";
  r["assembly"] = sc.kind;
  r["blocks"] = sc.assembly.blocks.size();
  r["unsupported_edges"] = nullptr;
  r["time_form_diagram_s"] = nullptr;
  r["time_best_fit_s"] = nullptr;
  r["time_tessellation_s"] = nullptr;
  r["time_simulation_s"] = lr.wall_s;
  r["stable"] = lr.release.stable;
  r["max_displacement"] = lr.release.max_displacement;
  r["collapse_load_factor"] = lr.release.stable ? Json(lr.collapse_load_factor) : Json(0.0);
  r["load_block"] = lr.block;
  r["critical_tilt_factor"] = nullptr;
  r["static_equilibrium"] = st.feasible;
  r["static_load_factor"] = st.feasible ? Json(sl.load_factor) : Json(0.0);
  r["static_hinges_at_collapse"] = sl.hinges;
  r["time_verify_s"] = st.solve_s + sl.solve_s;
  r["verdicts_agree"] = st.feasible == lr.release.stable;
  r["simulated_time_s"] = lr.release.simulated_s;
  r["preset"] = sc.settings.preset;
  r["warnings"] = sc.warnings;
  gen::AtomicOutputDir out(a.out);
  out.write("report.json", r.dump(2) + "\n");
  out.write("sequence.csv", sim::recording_csv(rec));
  out.write("collapse.glb", sim::recording_glb(sc.assembly, rec));
  out.write("equilibrium.svg", verify::rbe_svg(sc.assembly, ifs, sl, sc.name + " (point load)"));
  write_frames(out, sc.assembly, rec);
  out.commit();
  return a.fail_on_collapse && !lr.release.stable ? kExitCollapsed : kExitOk;
}

}  // namespace

CLI::App* add_run_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "The whole job on a scene (assembly scenes: release, point-load collapse, static verdicts)");
  cmd->add_option("scene", args->scene, "Scene file")->required();
  cmd->add_option("--out", args->out, "Output folder (created; written atomically)")->required();
  cmd->add_option("--set", args->sets, "Override a scene key (repeatable)");
  cmd->add_flag("--fail-on-collapse", args->fail_on_collapse, "Exit 7 when the structure does not stand");
  cmd->add_flag("--quiet,-q", args->quiet, "No progress on stderr");
  cmd->callback([args, &exit_code] { exit_code = guarded([&] { return run_all(*args); }); });
  return cmd;
}

}  // namespace masonry::cli
