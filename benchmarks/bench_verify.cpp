// Static verifier report: cross-check table against the Bullet module (arch at several
// thicknesses: LP verdict and point-load factor next to Bullet's verdict and measured collapse
// load; stack; incline) and verdict speed against block count (barrel vaults up to ~1,000+ blocks).
// Writes OUTDIR/crosscheck.{md,json} and OUTDIR/verify_speed.json. Usage: bench_verify OUTDIR
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sim/protocols.h"
#include "verify/rbe.h"

using namespace masonry;
using Json = nlohmann::ordered_json;

namespace {
// "480 Hz, 30 iterations": the preset as it is in this build, not as it once was.
std::string label(const std::string& name) {
  const sim::SimSettings s = sim::preset(name);
  std::ostringstream o;
  o << std::lround(1.0 / s.world.time_step_s) << " Hz, " << s.world.solver_iterations << " iterations";
  return o.str();
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: bench_verify OUTDIR\n";
    return 2;
  }
  const std::filesystem::path out = argv[1];
  std::filesystem::create_directories(out);
  Json rows = Json::array();
  std::ostringstream md;
  md << "# Static verifier (LP) vs Bullet module\n\n"
     << "20-voussoir semicircular arch (R = 1 m, μ = 0.8; limit analysis t/R = 0.1075), point load at block 5,\n"
     << "Bullet preset `screening` (" << label("screening") << ") and `reference` (" << label("reference") << ").\n\n"
     << "| t/R | LP verdict | LP λ (point load) | Bullet screening: stands / λ | Bullet reference: stands / λ | agree |\n|---|---|---|---|---|---|\n";
  for (double t : {0.09, 0.105, 0.11, 0.12, 0.15, 0.2}) {
    sim::ArchParams p;
    p.thickness = t;
    const sim::Assembly a = sim::make_arch(p);
    const auto ifs = verify::find_interfaces(a);
    const auto st = verify::solve_rbe(a, ifs, verify::LoadPattern::None);
    const auto lp = verify::solve_rbe(a, ifs, verify::LoadPattern::PointLoad, 5);
    Json row = {{"case", "arch"}, {"t_over_R", t}, {"lp_feasible", st.feasible}, {"lp_load_factor", st.feasible ? lp.load_factor : 0.0},
                {"lp_ms", (st.solve_s + lp.solve_s) * 1e3}};
    md << "| " << t << " | " << (st.feasible ? "stands" : "no equilibrium") << " | " << (st.feasible ? std::to_string(lp.load_factor) : "—");
    bool agree = true;
    for (const char* pre : {"screening", "reference"}) {
      sim::SimSettings s = sim::preset(pre);
      s.load_rate = 0.1;
      const auto r = sim::run_point_load(a, s, 5);
      row[std::string("bullet_") + pre] = {{"stands", r.release.stable}, {"load_factor", r.collapse_load_factor}, {"wall_s", r.wall_s}};
      md << " | " << (r.release.stable ? "stands / " + std::to_string(r.collapse_load_factor) : "collapses");
      agree = agree && (r.release.stable == st.feasible);
      std::cerr << "[bench_verify] arch t/R " << t << " " << pre << ": stands " << r.release.stable << ", λ " << r.collapse_load_factor << "\n";
    }
    row["verdicts_agree"] = agree;
    md << " | " << (agree ? "yes" : "**no**") << " |\n";
    rows.push_back(row);
  }
  md << "\nStack (4 blocks, μ = 0.8) and incline (μ = 0.6):\n\n| case | LP | Bullet screening |\n|---|---|---|\n";
  for (double f : {0.97, 1.03}) {
    sim::StackParams p;
    p.overhang_fraction = f;
    const auto a = sim::make_stack(p);
    const auto st = verify::solve_rbe(a, verify::find_interfaces(a), verify::LoadPattern::None);
    const auto r = sim::run_formwork_removal(a, sim::preset("screening"));
    md << "| stack overhang " << f << " × limit | " << (st.feasible ? "stands" : "falls") << " | " << (r.stable ? "stands" : "falls") << " |\n";
    rows.push_back({{"case", "stack"}, {"overhang_fraction", f}, {"lp_feasible", st.feasible}, {"bullet_stands", r.stable}});
  }
  for (double th : {28.0, 33.0}) {
    sim::InclineParams p;
    p.angle_deg = th;
    const auto a = sim::make_incline(p, 0.6);
    const auto st = verify::solve_rbe(a, verify::find_interfaces(a), verify::LoadPattern::None);
    const auto r = sim::run_formwork_removal(a, sim::preset("reference"));
    md << "| incline " << th << "° (atan μ = 30.96°) | " << (st.feasible ? "holds" : "slides") << " | " << (r.stable ? "holds" : "slides")
       << " (reference preset) |\n";
    rows.push_back({{"case", "incline"}, {"angle_deg", th}, {"lp_feasible", st.feasible}, {"bullet_stands", r.stable}});
  }
  md << "\nRows where the verdicts differ are marked **no** in the `agree` column: there the dynamic\n"
     << "release (contact margins, time step) decides; compare the critical thicknesses in\n"
     << "sim_critical_thickness.json (Bullet) with the LP's 0.1070–0.1080.\n";
  // speed against block count: barrel vaults
  Json speed = Json::array();
  md << "\nVerdict speed (self-weight feasibility, barrel vaults, μ = 0.8):\n\n| blocks | interfaces | LP variables | time [s] | verdict |\n|---|---|---|---|---|\n";
  for (int rings : {1, 5, 25, 50, 90}) {
    sim::BarrelParams p;
    p.blocks = 12;
    p.rings = rings;
    const auto a = sim::make_barrel(p);
    const auto t0 = std::chrono::steady_clock::now();
    const auto ifs = verify::find_interfaces(a);
    const auto st = verify::solve_rbe(a, ifs, verify::LoadPattern::None);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    md << "| " << a.blocks.size() << " | " << ifs.size() << " | " << st.variables << " | " << secs << " | "
       << (st.feasible ? "stands" : "no equilibrium") << " |\n";
    speed.push_back({{"blocks", a.blocks.size()}, {"interfaces", ifs.size()}, {"variables", st.variables}, {"seconds", secs},
                     {"feasible", st.feasible}});
    std::cerr << "[bench_verify] barrel " << a.blocks.size() << " blocks: " << secs << " s\n";
  }
  std::ofstream(out / "crosscheck.md") << md.str();
  std::ofstream(out / "crosscheck.json") << Json{{"rows", rows}}.dump(2) << "\n";
  std::ofstream(out / "verify_speed.json") << Json{{"rows", speed}}.dump(2) << "\n";
  return 0;
}
