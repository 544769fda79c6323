// Bullet module report generator (speed against error):
//  1. critical thickness t/R of a 20-voussoir semicircular arch under self-weight after formwork
//     removal, found by bisection for each preset and a sweep of time step x iterations, next
//     to the wall time per simulated second; theory t/R = 0.1075 (Milankovitch; notes/bullet-module.md);
//  2. wall time per simulated second against block count (barrel vaults of 20 ... 2,000 blocks),
//     the hull-pair separating-axis cache (sim/sat_cache.h) off (Bullet's full test every step)
//     and on (the default), with the fitted exponents.
// Writes benchmarks/results/<machine>/sim_critical_thickness.{json,svg} and sim_scale.{json,svg}.
// Usage: bench_sim OUTDIR [--quick | --presets]   (--presets: the two presets only, full bisection)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "benchmarks/plot.h"
#include "sim/protocols.h"

using namespace masonry::sim;
using Json = nlohmann::ordered_json;

namespace {

constexpr double kTheory = 0.1075;

struct Variant {
  std::string name;
  SimSettings s;
};

bool stands(double t, const SimSettings& s, double& wall_per_sim) {
  ArchParams p;
  p.thickness = t;
  const StabilityReport r = run_formwork_removal(make_arch(p), s);
  wall_per_sim = r.wall_s / std::max(r.simulated_s, 1e-9);
  return r.stable;
}

Json bisect(const Variant& v, int steps) {
  double lo = 0.09, hi = 0.17, wall = 0, wall_sum = 0;
  int runs = 0;
  Json j;
  // lo must fail and hi must stand
  const bool lo_stands = stands(lo, v.s, wall);
  wall_sum += wall, ++runs;
  const bool hi_stands = stands(hi, v.s, wall);
  wall_sum += wall, ++runs;
  if (lo_stands || !hi_stands) {
    j["bracket_failed"] = true;
    j["critical_t_over_R"] = nullptr;
  } else {
    for (int i = 0; i < steps; ++i) {
      const double mid = 0.5 * (lo + hi);
      (stands(mid, v.s, wall) ? hi : lo) = mid;
      wall_sum += wall, ++runs;
    }
    j["critical_t_over_R"] = 0.5 * (lo + hi);
    j["bracket"] = {lo, hi};
    j["error_vs_theory"] = 0.5 * (lo + hi) / kTheory - 1.0;
  }
  j["name"] = v.name;
  j["time_step_s"] = v.s.world.time_step_s;
  j["iterations"] = v.s.world.solver_iterations;
  j["gravity_ramp_s"] = v.s.gravity_ramp_s;
  j["wall_per_simulated_s"] = wall_sum / runs;
  j["runs"] = runs;
  std::cerr << "[bench_sim] " << v.name << ": t/R = " << j["critical_t_over_R"] << ", " << j["wall_per_simulated_s"]
            << " s wall per simulated s\n";
  return j;
}

std::string svg_plot(const Json& rows) {
  // x: wall per simulated second (log), y: relative error of the critical thickness
  double xmin = 1e9, xmax = 0, ymax = 0;
  for (const auto& r : rows) {
    if (r["critical_t_over_R"].is_null()) continue;
    xmin = std::min(xmin, r["wall_per_simulated_s"].get<double>());
    xmax = std::max(xmax, r["wall_per_simulated_s"].get<double>());
    ymax = std::max(ymax, std::abs(r["error_vs_theory"].get<double>()));
  }
  xmin /= 1.5, xmax *= 1.5, ymax = std::max(0.05, ymax * 1.15);
  const double W = 640, H = 420, L = 70, B = 50, T = 30, R = 180;
  auto X = [&](double x) { return L + (std::log(x) - std::log(xmin)) / (std::log(xmax) - std::log(xmin)) * (W - L - R); };
  auto Y = [&](double y) { return H - B - y / ymax * (H - B - T); };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << L << "\" y=\"18\" font-size=\"13\">Arch critical thickness: error vs cost (20 voussoirs, theory t/R = 0.1075)</text>\n"
    << "<line x1=\"" << L << "\" y1=\"" << H - B << "\" x2=\"" << W - R << "\" y2=\"" << H - B << "\" stroke=\"black\"/>\n"
    << "<line x1=\"" << L << "\" y1=\"" << T << "\" x2=\"" << L << "\" y2=\"" << H - B << "\" stroke=\"black\"/>\n"
    << "<text x=\"" << (W - R + L) / 2 << "\" y=\"" << H - 12 << "\" text-anchor=\"middle\">wall time per simulated second [s] (log)</text>\n"
    << "<text x=\"16\" y=\"" << (H - B + T) / 2 << "\" transform=\"rotate(-90 16 " << (H - B + T) / 2
    << ")\" text-anchor=\"middle\">|t_crit / t_theory - 1|</text>\n";
  for (double y = 0; y <= ymax + 1e-12; y += (ymax > 0.2 ? 0.05 : 0.02))
    s << "<text x=\"" << L - 6 << "\" y=\"" << Y(y) + 4 << "\" text-anchor=\"end\">" << std::round(y * 1000) / 10 << "%</text>\n";
  for (double x = std::pow(10, std::floor(std::log10(xmin))); x <= xmax; x *= 10)
    if (x >= xmin) s << "<text x=\"" << X(x) << "\" y=\"" << H - B + 16 << "\" text-anchor=\"middle\">" << x << "</text>\n";
  // Pareto front (minimal error for the cost)
  std::vector<std::pair<double, double>> pts;
  for (const auto& r : rows)
    if (!r["critical_t_over_R"].is_null())
      pts.emplace_back(r["wall_per_simulated_s"].get<double>(), std::abs(r["error_vs_theory"].get<double>()));
  std::sort(pts.begin(), pts.end());
  std::ostringstream front;
  double best = 1e9;
  for (const auto& [x, y] : pts)
    if (y < best) best = y, front << X(x) << "," << Y(y) << " ";
  s << "<polyline points=\"" << front.str() << "\" fill=\"none\" stroke=\"#c33\" stroke-dasharray=\"4,3\"/>\n";
  int k = 0;
  for (const auto& r : rows) {
    if (r["critical_t_over_R"].is_null()) continue;
    const double x = X(r["wall_per_simulated_s"].get<double>()), y = Y(std::abs(r["error_vs_theory"].get<double>()));
    const bool preset = r["name"].get<std::string>().rfind("preset", 0) == 0;
    s << "<circle cx=\"" << x << "\" cy=\"" << y << "\" r=\"" << (preset ? 5 : 3.5) << "\" fill=\"" << (preset ? "#c33" : "#36a") << "\"/>\n";
    s << "<text x=\"" << W - R + 10 << "\" y=\"" << T + 14 * k << "\">" << r["name"].get<std::string>() << ": "
      << std::round(r["error_vs_theory"].get<double>() * 1000) / 10 << "%</text>\n";
    s << "<text x=\"" << x + 6 << "\" y=\"" << y - 4 << "\" font-size=\"9\">" << k << "</text>\n";
    s << "<text x=\"" << W - R << "\" y=\"" << T + 14 * k << "\" font-size=\"9\">" << k << "</text>\n";
    ++k;
  }
  s << "<text x=\"" << L + 8 << "\" y=\"" << T + 12 << "\" fill=\"#c33\">dashed: Pareto front; red: presets</text>\n</svg>\n";
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: bench_sim OUTDIR [--quick | --presets]\n";
    return 2;
  }
  const std::filesystem::path out = argv[1];
  const bool quick = argc > 2 && std::string(argv[2]) == "--quick";
  const bool presets_only = quick || (argc > 2 && std::string(argv[2]) == "--presets");
  std::filesystem::create_directories(out);
  std::vector<Variant> variants = {{"preset screening", preset("screening")}, {"preset reference", preset("reference")}};
  if (!presets_only)
    for (double hz : {240.0, 500.0, 1000.0})
      for (int it : {10, 20, 50}) {
        SimSettings s = preset("reference");
        s.world.time_step_s = 1.0 / hz;
        s.world.solver_iterations = it;
        char name[64];
        std::snprintf(name, sizeof name, "%g Hz x %d it", hz, it);
        variants.push_back({name, s});
      }
  Json rows = Json::array();
  for (const auto& v : variants) rows.push_back(bisect(v, quick ? 4 : 6));
  Json report = {{"theory_t_over_R", kTheory}, {"blocks", 20}, {"rows", rows}};
  std::ofstream(out / "sim_critical_thickness.json") << report.dump(2) << "\n";
  std::ofstream(out / "sim_critical_thickness.svg") << svg_plot(rows);

  // scale: barrel vaults, screening settings, 1 s after a 0.5 s ramp
  Json scale = Json::array();
  masonry::bench::Series series = {{"full separating-axis test every step", {}}, {"separating-axis cache (default)", {}}};
  for (int rings : quick ? std::vector<int>{1, 5} : std::vector<int>{1, 5, 25, 100})
    for (bool cached : {false, true}) {
      BarrelParams p;
      p.blocks = 20;
      p.rings = rings;
      p.ring_depth = 0.25;
      p.thickness = 0.2;
      SimSettings s = preset("screening");
      s.gravity_ramp_s = 0.5;
      s.settle_s = 1.0;
      s.settle_rest_window_s = 0.0;  // the same simulated time at every size
      if (!cached) s.world.sat_cache_tolerance = 0.0;
      const Assembly a = make_barrel(p);
      const StabilityReport r = run_formwork_removal(a, s);
      series[cached ? 1 : 0].second.push_back({double(a.blocks.size()), r.wall_s / r.simulated_s});
      scale.push_back({{"blocks", a.blocks.size()},
                       {"sat_cache", cached},
                       {"sat_tests", {{"full", r.sat_tests.full}, {"reused", r.sat_tests.reused}, {"apart", r.sat_tests.apart}}},
                       {"stable", r.stable},
                       {"simulated_s", r.simulated_s},
                       {"wall_s", r.wall_s},
                       {"wall_per_simulated_s", r.wall_s / r.simulated_s}});
      std::cerr << "[bench_sim] barrel " << a.blocks.size() << " blocks, SAT cache " << cached << ": "
                << r.wall_s / r.simulated_s << " s wall per simulated s\n";
    }
  std::ofstream(out / "sim_scale.json") << Json{{"preset", "screening"},
                                                 {"exponent_full_sat", masonry::bench::exponent(series[0].second)},
                                                 {"exponent_sat_cache", masonry::bench::exponent(series[1].second)},
                                                 {"rows", scale}}.dump(2)
                                         << "\n";
  std::ofstream(out / "sim_scale.svg") << masonry::bench::loglog_svg(series, "blocks (barrel vaults), screening preset", "s wall / s");
  return 0;
}
