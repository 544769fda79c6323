// masonry run SCENE.json --out DIR: the whole job on a scene, one report.
// Target scenes: form diagram -> best fit -> blocks -> Bullet (blocks on supports and formwork,
// formwork removed, point load ramped to collapse, recorded) -> report, pictures, exports.
// Assembly scenes: release (formwork removal) -> point-load collapse (recorded) -> static
// verdicts.
#include <algorithm>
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
#include "masonry/sim/generated_assembly.h"
#include "masonry/sim/recording_io.h"
#include "masonry/verify/rbe_svg.h"

namespace masonry::cli {
namespace {

using Json = nlohmann::ordered_json;

struct RunArgs {
  std::string scene, out;
  std::vector<std::string> sets;
  bool quiet = false, fail_on_collapse = false;
  std::string formats = "glb,obj";
};

std::string fmt(double x) {
  std::ostringstream o;
  o.precision(4);
  o << x;
  return o.str();
}

int run_target(const RunArgs& a, const std::string& text) {
  auto log = [&](const std::string& s) {
    if (!a.quiet) std::cerr << "[masonry run] " << s << "\n";
  };
  const std::set<std::string> formats = parse_formats(a.formats);
  // simulation settings first: a bad key fails before minutes of work
  std::vector<std::string> sim_warnings;
  sim::SimulationSpec spec = sim::parse_simulation(text, a.scene, &sim_warnings);
  for (const auto& w : sim_warnings) std::cerr << a.scene << ": warning: " << w << "\n";
  // Generated shells have hundreds of joints: their settlement under the gravity ramp is
  // reported, the verdict is on motion after it (unless the scene says otherwise).
  if (!spec.verdict_after_ramp_set) spec.settings.verdict_after_ramp = true;
  FitStage fit = fit_stage(a.scene, a.sets, a.quiet, 8, "run");
  const gen::Scene& sc = fit.scene;
  if (fit_failed(fit)) return stop_after_failed_fit(fit, a.out, "run");
  gen::TessellationOptions to = sc.blocks;
  to.form_spacing = form_spacing(fit);
  const BlocksStage b = blocks_stage(sc, *fitted_surface(fit), to, sc.print_scale, a.quiet, "run");
  sim::GeneratedAssemblyOptions go;
  go.density_kg_m3 = sc.material.density_kg_m3;
  go.friction = spec.friction;
  go.fix_supported = spec.supported_blocks == "fixed";
  sim::GeneratedAssembly ga;
  try {
    ga = sim::assembly_from_tessellation(b.t, go);
  } catch (const std::invalid_argument& e) {
    throw InvalidInput(a.scene + ": /supports: " + e.what());
  }
  ga.assembly.name = sc.name;
  int load_block = -1;
  if (spec.load_block >= 0) {  // a block id of parts.json (the tessellation)
    const auto it = std::find(ga.tessellation_block.begin(), ga.tessellation_block.end(), spec.load_block);
    if (it == ga.tessellation_block.end())
      throw InvalidInput(a.scene + ": /simulation/load_block: block " + std::to_string(spec.load_block) +
                         (spec.load_block < int(b.t.solids.size()) ? " rests on a support (fixed)" : " does not exist (" + std::to_string(b.t.solids.size()) + " blocks)"));
    load_block = int(it - ga.tessellation_block.begin());
  }
  log("Bullet: " + std::to_string(ga.assembly.blocks.size()) + " dynamic blocks, " + std::to_string(ga.abutments) + " abutments, " +
      std::to_string(ga.fixed_springers) + " fixed springers, " + std::to_string(ga.compound_blocks) + " blocks as convex compounds, preset " + spec.settings.preset + ", friction " + fmt(spec.friction));
  if (!a.quiet)
    spec.settings.progress = [](double t, double d) {
      std::cerr << "[masonry run] simulated " << fmt(t) << " s, max displacement " << fmt(d) << " L\n";
    };
  sim::Recording rec;
  sim::LoadReport lr;
  try {
    lr = sim::run_point_load(ga.assembly, spec.settings, load_block, &rec);
  } catch (const std::invalid_argument& e) {
    throw InvalidInput(a.scene + ": /blocks: " + e.what());
  }
  const int load_id = ga.tessellation_block[size_t(lr.block)];
  log(std::string("after formwork removal: ") + (lr.release.stable ? "stands" : "collapses") + " (max displacement " +
      fmt(lr.release.max_displacement) + " of the span)" +
      (lr.release.stable ? ", point load on block " + std::to_string(load_id) + ": collapse at " + fmt(lr.collapse_load_factor) + " x weight" +
                               (lr.collapsed ? "" : " (cap reached, no collapse)")
                         : ""));
  double dynamic_volume = 0;
  for (int tb : ga.tessellation_block) dynamic_volume += b.t.info[size_t(tb)].mass.volume;
  nlohmann::ordered_json r = fit.report;
  r["command"] = "run";
  r["blocks"] = b.t.metrics.blocks;
  r["time_tessellation_s"] = b.t.metrics.time_total_s;
  r["time_simulation_s"] = lr.wall_s;
  r["stable"] = lr.release.stable;
  r["max_displacement"] = lr.release.max_displacement;
  r["collapse_load_factor"] = lr.release.stable ? nlohmann::ordered_json(lr.collapse_load_factor) : nlohmann::ordered_json(0.0);
  r["collapsed_under_load"] = lr.collapsed;
  r["load_block"] = load_id;
  r["collapse_load_N"] = lr.collapse_load_N;
  r["critical_tilt_factor"] = nullptr;
  r["static_equilibrium"] = nullptr;
  r["static_load_factor"] = nullptr;
  r["tessellation"] = b.report;
  r["simulation"] = {{"preset", spec.settings.preset},
                     {"friction", spec.friction},
                     {"time_step_s", spec.settings.world.time_step_s},
                     {"solver_iterations", spec.settings.world.solver_iterations},
                     {"supported_blocks", spec.supported_blocks},
                     {"dynamic_blocks", ga.assembly.blocks.size()},
                     {"dynamic_volume_m3", dynamic_volume},
                     {"abutments", ga.abutments},
                     {"fixed_springers", ga.fixed_springers},
                     {"max_concavity", ga.max_concavity},
                     {"compound_blocks", ga.compound_blocks},
                     {"collision_pieces", ga.collision_pieces},
                     {"characteristic_length_m", ga.assembly.characteristic_length_m},
                     {"span_m", ga.assembly.span_m},
                     {"total_weight_N", lr.release.total_weight_N},
                     {"verdict_after_ramp", spec.settings.verdict_after_ramp},
                     {"ramp_settlement", lr.release.ramp_settlement},
                     {"release_max_rotation_deg", lr.release.max_rotation_deg},
                     {"release_blocks_fallen", lr.release.blocks_fallen},
                     {"release_time_to_failure_s", lr.release.time_to_failure_s},
                     {"simulated_time_s", lr.release.simulated_s},
                     {"release_wall_s", lr.release.wall_s},
                     {"state_hash", std::to_string(lr.release.state_hash)}};
  r["time_total_s"] = fit.report.value("time_form_diagram_s", 0.0) + fit.report.value("time_best_fit_s", 0.0) +
                      b.t.metrics.time_total_s + lr.wall_s;
  gen::AtomicOutputDir out(a.out);
  out.write("thrust.obj", gen::thrust_obj(fit.final_form, fit.net));
  out.write("diagrams.json", gen::diagrams_json(fit.final_form, fit.pf.topo, fit.net));
  out.write("form.svg", gen::form_svg(fit.final_form, fit.pf.topo, fit.net));
  out.write("force.svg", gen::force_svg(fit.final_form, fit.pf.topo, fit.net));
  write_block_outputs(out, sc, b, formats);
  out.write("sequence.csv", sim::recording_csv(rec));
  out.write("collapse.glb", sim::recording_glb(ga.assembly, rec));
  write_frames(out, ga.assembly, rec);
  out.write("report.json", r.dump(2) + "\n");
  out.commit();
  log("wrote " + a.out + "/{report.json, thrust.obj, diagrams.json, form.svg, force.svg, pattern.svg, render.png, parts.json, parts.csv, " +
      "collapse.glb, sequence.csv, frame_*.png" + (formats.count("glb") ? ", blocks.glb" : "") + (formats.count("obj") ? ", blocks.obj" : "") +
      (formats.count("stl") ? ", stl/" : "") + (formats.count("3mf") ? ", kit.3mf" : "") + "}");
  return a.fail_on_collapse && !lr.release.stable ? kExitCollapsed : kExitOk;
}

int run_all(const RunArgs& a) {
  const std::string text = scene_text(a.scene, a.sets);
  if (!sim::has_assembly(text)) return run_target(a, text);
  sim::AssemblyScene sc = load_assembly_scene(a.scene, a.sets, "expected an assembly");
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
  CLI::App* cmd = app.add_subcommand("run", "The whole job: form diagram, fit, blocks, Bullet formwork removal and point-load collapse, report and exports");
  cmd->add_option("scene", args->scene, "Scene file")->required();
  cmd->add_option("--out", args->out, "Output folder (created; written atomically)")->required();
  cmd->add_option("--set", args->sets, "Override a scene key (repeatable)");
  cmd->add_option("--formats", args->formats, "Block exports: comma list of stl, 3mf, glb, obj (default glb,obj)");
  cmd->add_flag("--fail-on-collapse", args->fail_on_collapse, "Exit 7 when the structure does not stand");
  cmd->add_flag("--quiet,-q", args->quiet, "No progress on stderr");
  cmd->callback([args, &exit_code] { exit_code = guarded([&] { return run_all(*args); }); });
  return cmd;
}

}  // namespace masonry::cli
