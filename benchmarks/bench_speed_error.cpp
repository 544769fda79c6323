// Speed against error, one sweep per stage's accuracy knob, each on a fixed scene:
//   form   domain samples (form_diagram.generate.domain_vertices) → T_Γ+ vs d_H of the best fit
//   form   form vertex count (form_diagram.generate.vertices)     → T_Γ+ + T_fit vs d_H
//   fit    angle tolerance (fit.max_angle_deg)                     → T_fit vs max angle of (Γ, Γ*)
//   fit    best-fit iterations (fit.max_iterations)                → T_fit vs d_H
//   blocks block count (blocks.count)                              → T_tess vs |Σ V_b / (A t) − 1|
//   sim    time step × solver iterations (arch, 20 voussoirs)      → T_sim vs |λ_Bullet − λ_LP| / λ_LP
// Writes OUT/speed_vs_error.{json,md} and OUT/speed_vs_error/<sweep>.svg (log-log, Pareto front
// drawn, the default setting ringed).  Usage: bench_speed_error OUT SCENES_DIR [--quick]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "pipeline/pipeline.h"
#include "sim/assemblies.h"
#include "sim/protocols.h"
#include "verify/rbe.h"

using namespace masonry;
using Json = nlohmann::ordered_json;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {


struct Point {
  std::string knob;
  double time_s = 0, error = 0;
  bool is_default = false;
  bool pareto = false;
};

struct Sweep {
  std::string name, stage, knob, time_label, error_label, scene;
  std::vector<Point> points;
  std::vector<std::string> failures;  // settings that gave no result, with the error
};

// Runs one setting; a setting that fails (e.g. a support lost at a coarse resolution) is
// recorded, not fatal.
template <class F>
void attempt(Sweep& s, const std::string& setting, F f) {
  try {
    f();
  } catch (const std::exception& e) {
    std::cerr << "[speed_vs_error]   failed: " << e.what() << "\n";
    s.failures.push_back(setting + ": " + e.what());
  }
}

// One fit through the pipeline (pipeline::run_fit, as `masonry fit`), with the figures the sweeps plot.
struct FitRun {
  double t_form = 0, t_fit = 0, hausdorff = 0, max_angle = 0, err = 0;
  pipeline::FitStage stage;
};

FitRun fit(const fs::path& scene, const std::vector<std::string>& sets) {
  FitRun r;
  r.stage = pipeline::run_fit(gen::load_scene(scene.string(), sets), {}, {true, "speed_vs_error"});
  const auto& f = r.stage;
  r.t_form = f.time_form_s;
  r.t_fit = f.net.time_reciprocal_s + f.net.time_best_fit_s + f.net.time_finish_s;
  r.hausdorff = f.hausdorff.distance / f.diagonal;
  r.max_angle = f.max_angle_deg;
  r.err = f.max_relative_residual;
  return r;
}

void mark_pareto(Sweep& s) {
  for (auto& p : s.points) {
    p.pareto = true;
    for (const auto& q : s.points)
      if (&q != &p && q.time_s <= p.time_s && q.error <= p.error && (q.time_s < p.time_s || q.error < p.error)) p.pareto = false;
  }
}

std::string fmt(double x, int prec = 3) {
  std::ostringstream o;
  o.precision(prec);
  o << x;
  return o.str();
}

std::string svg(const Sweep& s) {
  const double W = 560, H = 380, L = 70, R = 20, T = 40, B = 50;
  double tmin = INFINITY, tmax = 0, emin = INFINITY, emax = 0;
  for (const auto& p : s.points) {
    tmin = std::min(tmin, p.time_s), tmax = std::max(tmax, p.time_s);
    const double e = std::max(p.error, 1e-16);
    emin = std::min(emin, e), emax = std::max(emax, e);
  }
  const double lt0 = std::floor(std::log10(tmin)), lt1 = std::max(lt0 + 1, std::ceil(std::log10(tmax)));
  const double le0 = std::floor(std::log10(emin)), le1 = std::max(le0 + 1, std::ceil(std::log10(emax)));
  auto X = [&](double t) { return L + (std::log10(t) - lt0) / (lt1 - lt0) * (W - L - R); };
  auto Y = [&](double e) { return H - B - (std::log10(std::max(e, 1e-16)) - le0) / (le1 - le0) * (H - T - B); };
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << L << "\" y=\"20\" font-size=\"14\">" << s.name << " (" << s.scene << ")</text>\n";
  for (double k = lt0; k <= lt1; ++k)
    o << "<line x1=\"" << X(std::pow(10, k)) << "\" y1=\"" << T << "\" x2=\"" << X(std::pow(10, k)) << "\" y2=\"" << H - B
      << "\" stroke=\"#ddd\"/><text x=\"" << X(std::pow(10, k)) - 10 << "\" y=\"" << H - B + 15 << "\">1e" << k << "</text>\n";
  for (double k = le0; k <= le1; ++k)
    o << "<line x1=\"" << L << "\" y1=\"" << Y(std::pow(10, k)) << "\" x2=\"" << W - R << "\" y2=\"" << Y(std::pow(10, k))
      << "\" stroke=\"#ddd\"/><text x=\"" << 15 << "\" y=\"" << Y(std::pow(10, k)) + 4 << "\">1e" << k << "</text>\n";
  o << "<text x=\"" << (L + W - R) / 2 - 60 << "\" y=\"" << H - 12 << "\">" << s.time_label << "</text>\n"
    << "<text x=\"14\" y=\"" << T - 8 << "\">" << s.error_label << "</text>\n";
  std::vector<Point> front;
  for (const auto& p : s.points)
    if (p.pareto) front.push_back(p);
  std::sort(front.begin(), front.end(), [](const Point& a, const Point& b) { return a.time_s < b.time_s; });
  o << "<polyline fill=\"none\" stroke=\"#c33\" stroke-width=\"1.5\" points=\"";
  for (const auto& p : front) o << X(p.time_s) << "," << Y(p.error) << " ";
  o << "\"/>\n";
  for (const auto& p : s.points) {
    o << "<circle cx=\"" << X(p.time_s) << "\" cy=\"" << Y(p.error) << "\" r=\"4\" fill=\"" << (p.pareto ? "#c33" : "#888") << "\"/>\n";
    if (p.is_default)
      o << "<circle cx=\"" << X(p.time_s) << "\" cy=\"" << Y(p.error) << "\" r=\"8\" fill=\"none\" stroke=\"#06c\" stroke-width=\"2\"/>\n";
    o << "<text x=\"" << X(p.time_s) + 7 << "\" y=\"" << Y(p.error) - 6 << "\">" << p.knob << "</text>\n";
  }
  o << "<text x=\"" << W - R - 190 << "\" y=\"" << T + 12 << "\" fill=\"#c33\">red: Pareto front</text>"
    << "<text x=\"" << W - R - 190 << "\" y=\"" << T + 26 << "\" fill=\"#06c\">ringed: default</text>\n</svg>\n";
  return o.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: bench_speed_error OUT SCENES_DIR [--quick]\n";
    return 2;
  }
  const fs::path out = argv[1], scenes = argv[2];
  const bool quick = argc > 3 && std::string(argv[3]) == "--quick";
  const fs::path teaser = scenes / "teaser.json";
  std::vector<Sweep> sweeps;
  auto log = [](const std::string& s) { std::cerr << "[speed_vs_error] " << s << "\n"; };

  {  // 1. domain samples
    Sweep s{"domain samples", "form", "form_diagram.generate.domain_vertices", "T_Γ+ [s]", "d_H of the best fit / diagonal", "teaser", {}, {}};
    for (int n : quick ? std::vector<int>{2500, 10000} : std::vector<int>{2500, 5000, 10000, 20000, 40000}) {
      log("domain samples " + std::to_string(n));
      attempt(s, std::to_string(n), [&] {
        const FitRun r = fit(teaser, {"form_diagram.generate.domain_vertices=" + std::to_string(n)});
      s.points.push_back({std::to_string(n), r.t_form, r.hausdorff, n == 10000});
      });
    }
    sweeps.push_back(s);
  }
  {  // 2. form vertex count
    Sweep s{"form vertex count", "form+fit", "form_diagram.generate.vertices", "T_Γ+ + T_bestfit [s]", "d_H / diagonal", "teaser", {}, {}};
    for (int n : quick ? std::vector<int>{250, 860} : std::vector<int>{150, 250, 500, 860, 1500, 2500}) {
      log("form vertices " + std::to_string(n));
      attempt(s, std::to_string(n), [&] {
        const FitRun r = fit(teaser, {"form_diagram.generate.vertices=" + std::to_string(n)});
      s.points.push_back({std::to_string(n), r.t_form + r.t_fit, r.hausdorff, n == 860});
      });
    }
    sweeps.push_back(s);
  }
  {  // 3. angle tolerance
    Sweep s{"angle tolerance", "fit", "fit.max_angle_deg", "T_bestfit [s]", "max angle between Γ and Γ* [deg]", "teaser", {}, {}};
    for (double a : quick ? std::vector<double>{1.0, 0.01} : std::vector<double>{1.0, 0.1, 0.01, 1e-3, 1e-4}) {
      log("angle tolerance " + fmt(a));
      attempt(s, fmt(a), [&] {
        const FitRun r = fit(teaser, {"fit.max_angle_deg=" + fmt(a, 6)});
      s.points.push_back({fmt(a) + "°", r.t_fit, std::max(r.max_angle, 1e-14), a == 0.01});
      });
    }
    sweeps.push_back(s);
  }
  {  // 4. best-fit iterations
    Sweep s{"best-fit iterations", "fit", "fit.max_iterations", "T_bestfit [s]", "d_H / diagonal", "teaser", {}, {}};
    for (int n : quick ? std::vector<int>{10, 3000} : std::vector<int>{1, 10, 30, 100, 300, 1000, 3000}) {
      log("best-fit iterations " + std::to_string(n));
      attempt(s, std::to_string(n), [&] {
        const FitRun r = fit(teaser, {"fit.max_iterations=" + std::to_string(n)});
      s.points.push_back({std::to_string(n), r.t_fit, r.hausdorff, n == 3000});
      });
    }
    sweeps.push_back(s);
  }
  {  // 5. block count
    Sweep s{"block count", "blocks", "blocks.count", "T_tess [s]", "|Σ block volumes / (area(S) t) − 1|", "teaser", {}, {}};
    log("blocks: fit");
    const FitRun r = fit(teaser, {});
    const auto S = pipeline::fitted_surface(r.stage);
    for (int n : quick ? std::vector<int>{120, 240} : std::vector<int>{60, 120, 240, 500, 1000}) {
      log("block count " + std::to_string(n));
      attempt(s, std::to_string(n), [&] {
      gen::TessellationOptions o = r.stage.scene.blocks;
      o.count = n;
      o.form_spacing = pipeline::form_spacing(r.stage);
      const pipeline::BlocksStage b = pipeline::run_blocks(r.stage.scene, *S, o, 1.0, sim::SimulationSpec{}, {true, "speed_vs_error"});
      const gen::ShellBlocks& t = b.shell;
      const double dt = t.metrics.time_total_s;
      s.points.push_back({std::to_string(t.metrics.blocks), dt, std::abs(t.metrics.volume_sum / t.metrics.shell_volume - 1.0), n == 240});
      });
    }
    sweeps.push_back(s);
  }
  {  // 6. time step x solver iterations: Bullet's point-load collapse vs the LP limit load
    Sweep s{"time step × iterations", "sim", "simulation.time_step, simulation.iterations", "T_sim [s]",
            "|λ_Bullet − λ_LP| / λ_LP", "arch 20 voussoirs, t/R 0.15", {}, {}};
    sim::ArchParams ap;
    ap.thickness = 0.15;
    const sim::Assembly arch = sim::make_arch(ap, 0.8);
    const auto ifs = verify::find_interfaces(arch);
    const verify::RbeResult lp = verify::solve_rbe(arch, ifs, verify::LoadPattern::PointLoad, arch.load_block);
    struct Setting {
      double hz;
      int it;
    };
    for (const Setting& st : quick ? std::vector<Setting>{{120, 20}, {240, 50}}
                                   : std::vector<Setting>{{120, 20}, {240, 20}, {240, 50}, {480, 50}, {1000, 20}, {1000, 100}}) {
      log("sim " + fmt(st.hz) + " Hz x " + std::to_string(st.it));
      attempt(s, fmt(st.hz) + " Hz x " + std::to_string(st.it), [&] {
      sim::SimSettings ss = sim::preset("screening");
      ss.world.time_step_s = 1.0 / st.hz;
      ss.world.solver_iterations = st.it;
      ss.load_rate = 0.3;
      const sim::LoadReport lr = sim::run_point_load(arch, ss);
      s.points.push_back({fmt(st.hz) + " Hz×" + std::to_string(st.it), lr.wall_s,
                          std::abs(lr.collapse_load_factor - lp.load_factor) / lp.load_factor, st.hz == 240 && st.it == 50});
      });
    }
    sweeps.push_back(s);
  }

  fs::create_directories(out / "speed_vs_error");
  Json all = Json::array();
  std::ostringstream md;
  md << "# Speed against error\n\n"
     << "One sweep per stage's accuracy knob (single runs on a 2-core machine; wall times). Pictures:\n"
     << "`speed_vs_error/*.svg` (log-log; red = Pareto front, ringed = default).\n\n";
  for (auto& s : sweeps) {
    mark_pareto(s);
    std::string file = s.name;
    for (auto& c : file)
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    std::ofstream(out / "speed_vs_error" / (file + ".svg")) << svg(s);
    md << "## " << s.name << " (" << s.stage << ", `" << s.knob << "`, " << s.scene << ")\n\n![](speed_vs_error/" << file
       << ".svg)\n\n| setting | " << s.time_label << " | " << s.error_label << " | Pareto | default |\n|---|---|---|---|---|\n";
    Json js = {{"sweep", s.name}, {"stage", s.stage}, {"knob", s.knob}, {"scene", s.scene}, {"time", s.time_label}, {"error", s.error_label}};
    Json pts = Json::array();
    for (const auto& p : s.points) {
      md << "| " << p.knob << " | " << fmt(p.time_s) << " | " << fmt(p.error) << " | " << (p.pareto ? "yes" : "") << " | "
         << (p.is_default ? "**default**" : "") << " |\n";
      pts.push_back({{"setting", p.knob}, {"time_s", p.time_s}, {"error", p.error}, {"pareto", p.pareto}, {"default", p.is_default}});
    }
    for (const auto& f : s.failures) md << "\nNo result for " << f << "\n";
    md << "\n";
    js["points"] = pts;
    js["failures"] = s.failures;
    all.push_back(js);
  }
  std::ofstream(out / "speed_vs_error.json") << all.dump(2) << "\n";
  std::ofstream(out / "speed_vs_error.md") << md.str();
  log("wrote " + (out / "speed_vs_error.md").string());
  return 0;
}
