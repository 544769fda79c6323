// masonry verify SCENE.json --out DIR [--load none|point[:BLOCK]|tilt]: rigid-block equilibrium (LP)
// of an assembly scene; on a target scene: fit → blocks → the LP and the quasi-static contact
// verdict on the generated blocks (no Bullet).
#include <thread>

#include "cli/commands.h"
#include "pipeline/outputs.h"
#include "pipeline/report.h"
#include "generator/core/json_reader.h"
#include "verify/rbe_svg.h"

namespace masonry::cli {
namespace {

struct VerifyArgs {
  std::string scene, out, load = "none";
  std::vector<std::string> sets;
  int sides = 8;
  std::string lp_solver = "interior-point";
  bool quiet = false, fail = false;
};

verify::RbeOptions lp_options(const VerifyArgs& a) {
  verify::RbeOptions o;
  o.pyramid_sides = a.sides;
  o.solver = a.lp_solver == "simplex" ? verify::LpSolver::Simplex : verify::LpSolver::InteriorPoint;
  return o;
}

// A target scene: the pipeline to blocks, then both static verdicts on the bodies `run` simulates.
int run_verify_target(const VerifyArgs& a, const std::string& text) {
  const pipeline::RunOptions ro{a.quiet, "verify"};
  if (a.load != "none" && a.load != "point")
    throw InvalidInput("--load " + a.load + ": a target scene is verified under self-weight and the point load of `run` (none or point)");
  std::vector<std::string> sim_warnings;
  const sim::SimulationSpec spec = sim::parse_simulation(text, a.scene, &sim_warnings);
  ro.warn(a.scene, sim_warnings);
  gen::Scene scene = gen::parse_scene(text, a.scene);
  ro.warn(a.scene, scene.warnings);
  if (!scene.blocks.planar_joints)
    throw InvalidInput(a.scene + ": /blocks/planar_joints: false gives twisted joints, which no static verdict can use (set it true)");
  const pipeline::FitStage fit = pipeline::run_fit(std::move(scene), {}, ro);
  if (fit.failed()) {
    pipeline::write_failed_fit(fit, a.out, "verify");
    return kExitStrict;
  }
  gen::TessellationOptions to = fit.scene.blocks;
  to.form_spacing = pipeline::form_spacing(fit);
  const pipeline::BlocksStage b = pipeline::run_blocks(fit.scene, *pipeline::fitted_surface(fit), to, fit.scene.print_scale, spec, ro);
  const pipeline::GeneratedStatic st = pipeline::run_generated_static(fit.scene, b, spec, ro, lp_options(a),
                                                                          int(std::thread::hardware_concurrency()));
  pipeline::Json r = pipeline::blocks_report(pipeline::fit_report(fit, "verify"), b);
  r["command"] = "verify";
  pipeline::add_static_summary(r, st);
  gen::AtomicOutputDir out(a.out);
  out.write("report.json", r.dump(2) + "\n");
  // the blocks judged, viewable with `masonry view` (blocks.glb, diagrams, forces, interfaces)
  pipeline::write_fit_outputs(out, fit, false);
  pipeline::write_block_outputs(out, fit.scene, b, {"glb"});
  pipeline::write_block_forces(out, fit, b);
  if (st.error.empty()) pipeline::write_interfaces(out, st.assembly.assembly, st.interfaces, st.lp, "none", &st.contact);
  out.commit();
  return a.fail && !(st.error.empty() && st.lp.feasible && st.contact.stands) ? kExitCollapsed : kExitOk;
}

int run_verify(const VerifyArgs& a) {
  gen::AtomicOutputDir::check(a.out, {a.scene});
  const pipeline::RunOptions ro{a.quiet, "verify"};
  const std::string text = pipeline::scene_text(a.scene, a.sets);
  if (!masonry::parse_json(text, a.scene).contains("assembly")) return run_verify_target(a, text);
  const sim::AssemblyScene sc = pipeline::load_assembly_scene(a.scene, a.sets, "/assembly: missing", ro);
  verify::LoadPattern pattern = verify::LoadPattern::None;
  int block = sc.load_block;
  if (a.load == "tilt") {
    pattern = verify::LoadPattern::Horizontal;
  } else if (a.load.rfind("point", 0) == 0) {
    pattern = verify::LoadPattern::PointLoad;
    if (a.load != "point") {
      // point:BLOCK with BLOCK a whole number, nothing else
      const std::string id = a.load.size() > 6 && a.load[5] == ':' ? a.load.substr(6) : "";
      if (id.empty() || id.size() > 9 || id.find_first_not_of("0123456789") != std::string::npos)
        throw InvalidInput("--load " + a.load + ": expected point or point:BLOCK (a block number)");
      block = std::stoi(id);
    }
    if (block >= static_cast<int>(sc.assembly.blocks.size())) throw InvalidInput("--load " + a.load + ": block out of range (the assembly has " +
                                                                         std::to_string(sc.assembly.blocks.size()) + " blocks)");
  } else if (a.load != "none") {
    throw InvalidInput("--load " + a.load + ": expected none, point[:BLOCK] or tilt");
  }
  const pipeline::VerifyStage v = pipeline::run_verify(sc, pattern, block, lp_options(a));
  const auto& r = v.result;
  ro.log(sc.kind + ": " + std::to_string(v.interfaces.size()) + " interfaces; LP (" + r.solver + ") " + r.status +
         (pattern != verify::LoadPattern::None ? ", load factor " + std::to_string(r.load_factor) : "") + ", " +
         std::to_string(r.solve_s * 1e3) + " ms; contact " + v.contact.status +
         (v.contact.load_status != "not_run" ? ", load factor " + std::to_string(v.contact.load_factor) : "") + ", " +
         std::to_string(v.contact.solve_s * 1e3) + " ms");
  gen::AtomicOutputDir out(a.out);
  out.write("report.json", pipeline::verify_report(sc, v, a.load).dump(2) + "\n");
  out.write("equilibrium.svg", verify::rbe_svg(sc.assembly, v.interfaces, r, sc.name));
  pipeline::write_interfaces(out, sc.assembly, v.interfaces, r, a.load, &v.contact);
  out.commit();
  return a.fail && !r.feasible ? kExitCollapsed : kExitOk;
}

}  // namespace

CLI::App* add_verify_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<VerifyArgs>();
  CLI::App* cmd = app.add_subcommand("verify", "Static verdicts: rigid-block LP of an assembly scene; LP + contact model on a target scene's generated blocks");
  cmd->add_option("scene", args->scene, "Assembly scene (`assembly` key) or target scene")->required();
  cmd->add_option("--out", args->out, "Output folder (created; written atomically)")->required();
  cmd->add_option("--load", args->load, "none | point[:BLOCK] | tilt (max load factor λ)");
  cmd->add_option("--pyramid-sides", args->sides, "Sides of the inscribed friction pyramid")->check(CLI::Range(3, 256));
  cmd->add_option("--lp-solver", args->lp_solver,
                  "interior-point (default: CHOLMOD; CLP when it stalls) | simplex (CLP's dual simplex, the cross-check)")
      ->check(CLI::IsMember({"interior-point", "simplex"}));
  cmd->add_option("--set", args->sets, "Override a scene key (repeatable)");
  cmd->add_flag("--fail-on-infeasible", args->fail, "Exit 7 when no equilibrium exists (target scenes: or the contact verdict collapses)");
  cmd->add_flag("--quiet,-q", args->quiet, "No progress on stderr");
  cmd->callback([args, &exit_code] { exit_code = guarded([&] { return run_verify(*args); }); });
  return cmd;
}

}  // namespace masonry::cli
