// masonry verify SCENE.json --out DIR [--load none|point[:BLOCK]|tilt]: rigid-block equilibrium (LP).
#include "cli/commands.h"
#include "pipeline/outputs.h"
#include "pipeline/report.h"
#include "verify/rbe_svg.h"

namespace masonry::cli {
namespace {

struct VerifyArgs {
  std::string scene, out, load = "none";
  std::vector<std::string> sets;
  int sides = 8;
  bool quiet = false, fail = false;
};

int run_verify(const VerifyArgs& a) {
  const pipeline::RunOptions ro{a.quiet, "verify"};
  const sim::AssemblyScene sc = pipeline::load_assembly_scene(
      a.scene, a.sets, "/assembly: missing; `verify` runs validation assemblies (generated blocks: not yet)", ro);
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
  verify::RbeOptions o;
  o.pyramid_sides = a.sides;
  const pipeline::VerifyStage v = pipeline::run_verify(sc, pattern, block, o);
  const auto& r = v.result;
  ro.log(sc.kind + ": " + std::to_string(v.interfaces.size()) + " interfaces, " + r.status +
         (pattern != verify::LoadPattern::None ? ", load factor " + std::to_string(r.load_factor) : "") + ", " +
         std::to_string(r.solve_s * 1e3) + " ms");
  gen::AtomicOutputDir out(a.out);
  out.write("report.json", pipeline::verify_report(sc, v, a.load).dump(2) + "\n");
  out.write("equilibrium.svg", verify::rbe_svg(sc.assembly, v.interfaces, r, sc.name));
  out.commit();
  return a.fail && !r.feasible ? kExitCollapsed : kExitOk;
}

}  // namespace

CLI::App* add_verify_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<VerifyArgs>();
  CLI::App* cmd = app.add_subcommand("verify", "Static rigid-block equilibrium (LP, CLP) of an assembly scene");
  cmd->add_option("scene", args->scene, "Scene file with an `assembly` key")->required();
  cmd->add_option("--out", args->out, "Output folder (created; written atomically)")->required();
  cmd->add_option("--load", args->load, "none | point[:BLOCK] | tilt (max load factor λ)");
  cmd->add_option("--pyramid-sides", args->sides, "Sides of the inscribed friction pyramid")->check(CLI::Range(3, 256));
  cmd->add_option("--set", args->sets, "Override a scene key (repeatable)");
  cmd->add_flag("--fail-on-infeasible", args->fail, "Exit 7 when no equilibrium exists");
  cmd->add_flag("--quiet,-q", args->quiet, "No progress on stderr");
  cmd->callback([args, &exit_code] { exit_code = guarded([&] { return run_verify(*args); }); });
  return cmd;
}

}  // namespace masonry::cli
