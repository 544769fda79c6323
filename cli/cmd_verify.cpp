// masonry verify SCENE.json --out DIR [--load none|point[:BLOCK]|tilt]: rigid-block equilibrium (LP).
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
#include "masonry/verify/rbe_svg.h"

namespace masonry::cli {
namespace {

using Json = nlohmann::ordered_json;

struct VerifyArgs {
  std::string scene, out, load = "none";
  std::vector<std::string> sets;
  int sides = 8;
  bool quiet = false, fail = false;
};

int run_verify(const VerifyArgs& a) {
  const sim::AssemblyScene sc = load_assembly_scene(
      a.scene, a.sets, "/assembly: missing; verifying a fitted target needs its blocks (not available yet)");
  verify::LoadPattern pattern = verify::LoadPattern::None;
  int block = sc.load_block;
  if (a.load == "tilt") {
    pattern = verify::LoadPattern::Horizontal;
  } else if (a.load.rfind("point", 0) == 0) {
    pattern = verify::LoadPattern::PointLoad;
    if (a.load.size() > 6 && a.load[5] == ':') {
      try {
        block = std::stoi(a.load.substr(6));
      } catch (...) {
        throw InvalidInput("--load " + a.load + ": expected point:BLOCK");
      }
    }
    if (block >= static_cast<int>(sc.assembly.blocks.size()))
      throw InvalidInput("--load " + a.load + ": block out of range");
  } else if (a.load != "none") {
    throw InvalidInput("--load " + a.load + ": expected none, point[:BLOCK] or tilt");
  }
  std::vector<verify::Interface> ifs;
  verify::RbeResult r;
  verify::RbeOptions o;
  o.pyramid_sides = a.sides;
  try {
    ifs = verify::find_interfaces(sc.assembly);
    r = verify::solve_rbe(sc.assembly, ifs, pattern, block, o);
  } catch (const std::invalid_argument& e) {
    throw InvalidInput(a.scene + ": " + e.what());
  }
  Json j;
  j["scene"] = sc.name;
  j["command"] = "verify";
  j["assembly"] = sc.kind;
  j["blocks"] = sc.assembly.blocks.size();
  j["interfaces"] = ifs.size();
  j["load"] = a.load;
  j["status"] = r.status;
  j["static_equilibrium"] = r.feasible;
  j["static_load_factor"] = pattern == verify::LoadPattern::None ? Json(nullptr) : Json(r.load_factor);
  j["tension_needed"] = r.tension_needed;
  j["hinges"] = r.hinges;
  j["sliding"] = r.sliding;
  j["friction"] = sc.assembly.friction;
  j["pyramid_sides"] = a.sides;
  j["variables"] = r.variables;
  j["constraints"] = r.constraints;
  j["total_weight_N"] = r.total_weight_N;
  j["time_verify_s"] = r.solve_s;
  Json per = Json::array();
  for (size_t i = 0; i < ifs.size(); ++i) {
    const auto& F = r.forces[i];
    per.push_back({{"a", ifs[i].a},
                   {"b", ifs[i].b},
                   {"area", ifs[i].area},
                   {"normal_N", F.normal_N},
                   {"resultant_N", {F.resultant.x(), F.resultant.y(), F.resultant.z()}},
                   {"centre_of_pressure", {F.centre_of_pressure.x(), F.centre_of_pressure.y(), F.centre_of_pressure.z()}},
                   {"eccentricity", F.eccentricity},
                   {"hinge", F.hinge},
                   {"sliding", F.sliding}});
  }
  j["interface_forces"] = per;
  if (!a.quiet)
    std::cerr << "[masonry verify] " << sc.kind << ": " << ifs.size() << " interfaces, " << r.status
              << (pattern != verify::LoadPattern::None ? ", load factor " + std::to_string(r.load_factor) : "")
              << ", " << r.solve_s * 1e3 << " ms\n";
  gen::AtomicOutputDir out(a.out);
  out.write("report.json", j.dump(2) + "\n");
  out.write("equilibrium.svg", verify::rbe_svg(sc.assembly, ifs, r, sc.name));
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
