// The static verdict at scale (issue 13): the rigid-block LP by the interior-point method
// (verify/rbe_ipm.h, CHOLMOD) against CLP's dual simplex, on barrel vaults of 12 … 2,000 blocks
// and the 20-voussoir arch: self-weight feasibility and the point-load factor, wall time (median
// of `repeats` runs; CLP once, and only up to `clp_max` blocks), iterations, and the relative
// difference of the load factors. Writes OUT/lp_scale.{json,md,svg} (log-log time vs blocks with
// the fitted exponents). Usage: bench_lp OUT [repeats=3] [clp_max=2000] [max_blocks=2000] [clp_load_max=clp_max]
// (CLP's point-load LP takes 37 s at 312 blocks and more than 7 min at 625: clp_load_max bounds it).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "sim/assemblies.h"
#include "benchmarks/plot.h"
#include "verify/rbe.h"

using namespace masonry;
using Json = nlohmann::ordered_json;

namespace {

struct Timed {
  verify::RbeResult r;
  double seconds = 0;  // median wall
};

Timed timed(const gen::BlockAssembly& a, const std::vector<verify::Interface>& ifs, verify::LoadPattern p, verify::LpSolver s,
            int repeats) {
  verify::RbeOptions o;
  o.solver = s;
  std::vector<double> t;
  Timed out;
  for (int k = 0; k < repeats; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    out.r = verify::solve_rbe(a, ifs, p, -1, o);
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  out.seconds = t[t.size() / 2];
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: bench_lp OUT [repeats=3] [clp_max=2000] [max_blocks=2000] [clp_load_max=clp_max]\n";
    return 2;
  }
  const std::filesystem::path out = argv[1];
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  const int clp_max = argc > 3 ? std::atoi(argv[3]) : 2000;
  const int max_blocks = argc > 4 ? std::atoi(argv[4]) : 2000;
  const int clp_load_max = argc > 5 ? std::atoi(argv[5]) : clp_max;
  std::filesystem::create_directories(out);
  Json rows = Json::array();
  std::ostringstream md;
  md << "# The static verdict at scale: interior point (CHOLMOD) vs CLP dual simplex\n\n"
     << "Barrel vaults of 12-voussoir rings (μ = 0.8), self-weight feasibility and the point-load factor\n"
     << "(load at the middle block). Interior point: median of " << repeats << " runs; CLP: one run (feasibility up to " << clp_max
     << " blocks, point load up to " << clp_load_max << "). Δλ: |λ_ipm − λ_clp| / λ_clp.\n\n"
     << "| blocks | LP columns | IPM feasibility [s] | IPM point load [s] | IPM iterations | CLP feasibility [s] | CLP point load [s] | "
        "λ (IPM) | Δλ | speed-up (point load) |\n|---|---|---|---|---|---|---|---|---|---|\n";
  std::vector<std::pair<double, double>> ipm_f, ipm_p, clp_f, clp_p;
  for (int rings : {1, 5, 25, 50, 90, 160}) {
    sim::BarrelParams p;
    p.blocks = 12;
    p.rings = rings;
    const auto a = sim::make_barrel(p);
    if (static_cast<int>(a.blocks.size()) > max_blocks) break;
    const auto ifs = verify::find_interfaces(a);
    const double n = static_cast<double>(a.blocks.size());
    const Timed f = timed(a, ifs, verify::LoadPattern::None, verify::LpSolver::InteriorPoint, repeats);
    const Timed l = timed(a, ifs, verify::LoadPattern::PointLoad, verify::LpSolver::InteriorPoint, repeats);
    Json row = {{"blocks", a.blocks.size()}, {"interfaces", ifs.size()}, {"columns", f.r.variables},
                {"ipm", {{"feasibility_s", f.seconds}, {"point_load_s", l.seconds}, {"feasible", f.r.feasible},
                         {"load_factor", l.r.load_factor}, {"status", l.r.status}, {"solver", l.r.solver},
                         {"iterations_feasibility", f.r.iterations}, {"iterations_point_load", l.r.iterations}}}};
    ipm_f.push_back({n, f.seconds}), ipm_p.push_back({n, l.seconds});
    std::cerr << "[bench_lp] " << n << " blocks: IPM " << f.seconds << " s + " << l.seconds << " s (λ " << l.r.load_factor << ", "
              << l.r.solver << ")\n";
    md << "| " << a.blocks.size() << " | " << f.r.variables << " | " << f.seconds << " | " << l.seconds << " | " << f.r.iterations
       << " + " << l.r.iterations;
    if (static_cast<int>(n) <= clp_max) {
      const Timed cf = timed(a, ifs, verify::LoadPattern::None, verify::LpSolver::Simplex, 1);
      row["clp"] = {{"feasibility_s", cf.seconds}, {"feasible", cf.r.feasible}};
      row["same_verdict"] = cf.r.feasible == f.r.feasible;
      clp_f.push_back({n, cf.seconds});
      md << " | " << cf.seconds;
      std::cerr << "[bench_lp]   CLP feasibility " << cf.seconds << " s\n";
      if (static_cast<int>(n) <= clp_load_max) {
        const Timed cl = timed(a, ifs, verify::LoadPattern::PointLoad, verify::LpSolver::Simplex, 1);
        const double d = std::abs(l.r.load_factor - cl.r.load_factor) / std::max(1e-300, std::abs(cl.r.load_factor));
        row["clp"]["point_load_s"] = cl.seconds, row["clp"]["load_factor"] = cl.r.load_factor, row["clp"]["status"] = cl.r.status;
        row["relative_load_factor_difference"] = d;
        row["same_verdict"] = row["same_verdict"].get<bool>() && cl.r.status == l.r.status;
        clp_p.push_back({n, cl.seconds});
        std::cerr << "[bench_lp]   CLP point load " << cl.seconds << " s (λ " << cl.r.load_factor << "), Δλ " << d << "\n";
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.2e", d);
        md << " | " << cl.seconds << " | " << l.r.load_factor << " | " << buf << " | " << cl.seconds / l.seconds << "× |\n";
      } else {
        md << " | — | " << l.r.load_factor << " | — | — |\n";
      }
    } else {
      md << " | — | — | " << l.r.load_factor << " | — | — |\n";
    }
    rows.push_back(row);
  }
  md << "\nFitted exponents (t ~ n^k): IPM feasibility " << bench::exponent(ipm_f) << ", IPM point load " << bench::exponent(ipm_p);
  if (clp_f.size() > 1) md << ", CLP feasibility " << bench::exponent(clp_f);
  if (clp_p.size() > 1) md << ", CLP point load " << bench::exponent(clp_p);
  md << ".\n\n![time vs blocks](lp_scale.svg)\n";
  bench::Series series = {{"IPM feasibility", ipm_f}, {"IPM point load", ipm_p}};
  if (clp_f.size() > 1) series.push_back({"CLP feasibility", clp_f});
  if (clp_p.size() > 1) series.push_back({"CLP point load", clp_p});
  std::ofstream(out / "lp_scale.svg") << bench::loglog_svg(series, "blocks (barrel vaults)", "s");
  std::ofstream(out / "lp_scale.md") << md.str();
  std::ofstream(out / "lp_scale.json") << Json{{"repeats", repeats}, {"rows", rows}}.dump(2) << "\n";
  return 0;
}
