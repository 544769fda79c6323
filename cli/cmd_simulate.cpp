// masonry simulate SCENE.json --out DIR: Bullet stability protocols on an assembly scene.
#include <chrono>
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
#include "masonry/verify/rbe.h"

namespace masonry::cli {
namespace {

using Json = nlohmann::ordered_json;

struct SimArgs {
  std::string scene, out, protocol, preset;
  std::vector<std::string> sets;
  int block = -1;
  bool record = false, quiet = false, fail_on_collapse = false;
};

Json stability_json(const sim::StabilityReport& r) {
  char hash[32];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(r.state_hash));
  return {{"stable", r.stable},
          {"max_displacement", r.max_displacement},
          {"mean_displacement", r.mean_displacement},
          {"max_rotation_deg", r.max_rotation_deg},
          {"residual_kinetic_energy_J", r.residual_kinetic_energy_J},
          {"blocks_fallen", r.blocks_fallen},
          {"time_to_failure_s", r.time_to_failure_s >= 0 ? Json(r.time_to_failure_s) : Json(nullptr)},
          {"simulated_time_s", r.simulated_s},
          {"wall_time_s", r.wall_s},
          {"simulation_scale", r.scale},
          {"state_hash", hash}};
}

int run_simulate(const SimArgs& a) {
  std::vector<std::string> sets = a.sets;
  if (!a.preset.empty()) sets.push_back("simulation.preset=" + a.preset);
  sim::AssemblyScene sc = load_assembly_scene(a.scene, sets,
                                              "/assembly: missing; simulating a fitted target needs its blocks (the "
                                              "blocks stage is not available yet): use an assembly scene");
  const std::string protocol = a.protocol.empty() ? sc.protocol : a.protocol;
  const int block = a.block >= 0 ? a.block : sc.load_block;
  if (block >= static_cast<int>(sc.assembly.blocks.size()))
    throw InvalidInput(a.scene + ": --block " + std::to_string(block) + ": out of range");
  if (!a.quiet)
    std::cerr << "[masonry simulate] " << sc.kind << ": " << sc.assembly.blocks.size() << " blocks, protocol " << protocol
              << ", preset " << sc.settings.preset << " (dt " << sc.settings.world.time_step_s << " s, "
              << sc.settings.world.solver_iterations << " iterations)\n";
  sim::Recording rec;
  sim::Recording* recp = a.record ? &rec : nullptr;
  Json r;
  r["scene"] = sc.name;
  r["command"] = "simulate";
  r["assembly"] = sc.kind;
  r["protocol"] = protocol;
  r["preset"] = sc.settings.preset;
  r["blocks"] = sc.assembly.blocks.size();
  bool collapsed = false;
  double wall = 0;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    if (protocol == "formwork") {
      const auto rep = sim::run_formwork_removal(sc.assembly, sc.settings, recp);
      r["stable"] = rep.stable;
      r["max_displacement"] = rep.max_displacement;
      r["collapse_load_factor"] = nullptr;
      r["critical_tilt_factor"] = nullptr;
      r["release"] = stability_json(rep);
      r["total_weight_N"] = rep.total_weight_N;
      collapsed = !rep.stable;
    } else if (protocol == "point-load") {
      const auto rep = sim::run_point_load(sc.assembly, sc.settings, block, recp);
      r["stable"] = rep.release.stable;
      r["max_displacement"] = rep.release.max_displacement;
      r["load_block"] = rep.block;
      r["collapse_load_factor"] = rep.collapse_load_factor;
      r["collapse_load_N"] = rep.collapse_load_N;
      r["collapsed_under_load"] = rep.collapsed;
      r["critical_tilt_factor"] = nullptr;
      r["release"] = stability_json(rep.release);
      r["total_weight_N"] = rep.release.total_weight_N;
      collapsed = !rep.release.stable;
    } else if (protocol == "tilt") {
      const auto rep = sim::run_tilt(sc.assembly, sc.settings, recp);
      r["stable"] = rep.release.stable;
      r["max_displacement"] = rep.release.max_displacement;
      r["collapse_load_factor"] = nullptr;
      r["critical_tilt_factor"] = rep.critical_tilt_factor;
      r["collapsed_under_tilt"] = rep.collapsed;
      r["release"] = stability_json(rep.release);
      r["total_weight_N"] = rep.release.total_weight_N;
      collapsed = !rep.release.stable;
    } else {
      throw InvalidInput("--protocol " + protocol + ": expected formwork, point-load or tilt");
    }
  } catch (const std::invalid_argument& e) {
    if (dynamic_cast<const InvalidInput*>(&e)) throw;
    throw InvalidInput(a.scene + ": " + e.what());
  }
  wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r["time_simulation_s"] = wall;
  // the static verdict next to the dynamic one (independent check, milliseconds)
  try {
    const auto pattern = protocol == "formwork" ? verify::LoadPattern::None
                         : protocol == "point-load" ? verify::LoadPattern::PointLoad
                                                    : verify::LoadPattern::Horizontal;
    const auto ifs = verify::find_interfaces(sc.assembly);
    const auto st = verify::solve_rbe(sc.assembly, ifs, pattern, block >= 0 ? block : sc.assembly.load_block);
    r["static_equilibrium"] = st.feasible;
    r["static_load_factor"] = pattern == verify::LoadPattern::None ? Json(nullptr) : Json(st.load_factor);
    r["static_status"] = st.status;
    r["time_verify_s"] = st.solve_s;
  } catch (const std::exception& e) {
    r["static_equilibrium"] = nullptr;
    r["static_load_factor"] = nullptr;
    sc.warnings.push_back(std::string("static verifier: ") + e.what());
  }
  r["settings"] = {{"time_step_s", sc.settings.world.time_step_s},
                   {"solver_iterations", sc.settings.world.solver_iterations},
                   {"friction", sc.assembly.friction},
                   {"margin_m", sc.settings.world.margin_m},
                   {"friction_anchors", sc.settings.world.friction_anchors},
                   {"sleeping", sc.settings.world.sleeping},
                   {"gravity_ramp_s", sc.settings.gravity_ramp_s},
                   {"settle_s", sc.settings.settle_s},
                   {"collapse_displacement", sc.settings.collapse_displacement}};
  r["warnings"] = sc.warnings;
  if (!a.quiet)
    std::cerr << "[masonry simulate] " << (r["stable"].get<bool>() ? "stable" : "collapsed") << ", max displacement "
              << r["max_displacement"].get<double>() << " of the span, " << wall << " s wall\n";
  gen::AtomicOutputDir out(a.out);
  out.write("report.json", r.dump(2) + "\n");
  if (a.record) {
    out.write("sequence.csv", sim::recording_csv(rec));
    out.write("sequence.json", sim::recording_json(rec));
    out.write("collapse.glb", sim::recording_glb(sc.assembly, rec));
    write_frames(out, sc.assembly, rec);
  }
  out.commit();
  return a.fail_on_collapse && collapsed ? kExitCollapsed : kExitOk;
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
