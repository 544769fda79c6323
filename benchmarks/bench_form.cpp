// Form-diagram generator report (paper §4): mesh, field and graph metrics with stage times on
// analytic domains and the bundled scenes, and the Figure 6 reproduction (best-fit Hausdorff
// with no heuristics, open edges only, open edges + creases, all three).
// Writes OUTDIR/form.{md,json}, OUTDIR/fig6.{md,json} and OUTDIR/fig6/*.svg.
// Usage: bench_form OUTDIR SCENES_DIR [--quick]
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "generator/form/form_generate.h"
#include "generator/tna/metrics.h"
#include "generator/io/output.h"
#include "generator/io/scene.h"
#include "generator/io/form_svg.h"
#include "pipeline/pipeline.h"
#include "generator/io/targets.h"

using namespace masonry::gen;
using Json = nlohmann::ordered_json;
namespace fs = std::filesystem;

namespace {

struct Flat : HeightField {
  double height(double, double) const override { return 0.0; }
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::string fmt(double v, int digits = 3) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

struct Case {
  std::string name;
  Domain domain;
  std::shared_ptr<HeightField> target;
  std::vector<SupportSpec> supports;
  FormGenerateOptions options;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: bench_form OUTDIR SCENES_DIR [--quick]\n";
    return 2;
  }
  const fs::path out = argv[1], scenes = argv[2];
  const bool quick = argc > 3 && std::string(argv[3]) == "--quick";
  const int reps = quick ? 1 : 3;
  fs::create_directories(out / "fig6");
  std::vector<Case> cases;
  auto flat = std::make_shared<Flat>();
  const std::vector<SupportSpec> all{{SupportSpec::Kind::BoundaryAll, {}}};
  FormGenerateOptions plain;
  {
    Domain disk, tri, sq{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}, {}}, ell{{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, {}};
    for (int i = 0; i < 128; ++i) disk.outer.emplace_back(std::cos(2 * M_PI * i / 128), std::sin(2 * M_PI * i / 128));
    for (int i = 0; i < 3; ++i) tri.outer.emplace_back(std::cos(M_PI / 2 + 2 * M_PI * i / 3), std::sin(M_PI / 2 + 2 * M_PI * i / 3));
    Domain hole = sq;
    hole.holes.emplace_back();
    for (int i = 0; i < 48; ++i) hole.holes[0].emplace_back(0.35 * std::cos(2 * M_PI * i / 48), 0.35 * std::sin(2 * M_PI * i / 48));
    cases.push_back({"disk", disk, flat, all, plain});
    cases.push_back({"equilateral triangle", tri, flat, all, plain});
    cases.push_back({"square", sq, flat, all, plain});
    cases.push_back({"L-shape", ell, flat, all, plain});
    cases.push_back({"square with hole", hole, flat, all, plain});
    cases.push_back({"saddle z = xy", sq, make_expression_field("x*y"), all, plain});
    cases.push_back({"ridge crease", sq, make_expression_field("0.6 - 0.4*abs(x - 0.1 - 0.2*y)"), all, plain});
  }
  for (const char* f : {"default.json", "fig6_heuristics.json"}) {
    Scene sc = load_scene((scenes / f).string(), {"form_diagram={\"generate\":{}}"});
    cases.push_back({"scene " + std::string(f), sc.domain, sc.target, sc.supports, *sc.generate()});
  }
  Json rows = Json::array();
  std::ostringstream md;
  md << "# Form-diagram generator (paper §4): metrics and stage times\n\n"
     << "Target 500 vertices (±5 %), domain mesh ≥ 10,000 vertices, all heuristics on; times are medians of " << reps
     << " runs on this 2-core machine (paper: Γ+ in 2.6–6.8 s).\n\n"
     << "| case | mesh V | cones (field) | Γ+ V | faces | quads | degrees | irregular V | align mean / p95 / max (°) | min corner (°) | "
        "T relaxed | mesh s | heuristics s | field s | remesh s | total s |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : cases) {
    std::cerr << "[bench_form] " << c.name << "\n";
    std::vector<double> tt, tm, th, tf, tr;
    GeneratedForm g;
    for (int r = 0; r < reps; ++r) {
      g = generate_form_diagram(c.domain, *c.target, c.supports, c.options, c.name);
      tt.push_back(g.time_total_s), tm.push_back(g.time_mesh_s), th.push_back(g.time_flow_s), tf.push_back(g.time_field_s),
          tr.push_back(g.time_remesh_s);
    }
    FormDiagram f = g.form;
    prepare_form_diagram(f, c.name);  // throws if the graph is invalid
    const auto& m = g.remesh.metrics;
    std::string degrees;
    Json hist = Json::object();
    for (const auto& [k, n] : m.face_degree_histogram) {
      if (!degrees.empty()) degrees.push_back(' ');
      degrees.append(std::to_string(k)).push_back(':');
      degrees.append(std::to_string(n));
      hist[std::to_string(k)] = n;
    }
    int pos = 0, neg = 0;
    for (const auto& s : g.field.singularities) (s.index_quarters > 0 ? pos : neg) += 1;
    md << "| " << c.name << " | " << g.mesh.V.rows() << " | " << pos << "×(+¼) " << neg << "×(−¼) | " << m.vertices << " | "
       << m.faces << " | " << fmt(100 * m.quad_fraction, 1) << " % | " << degrees << " | " << m.irregular_vertices << " | "
       << fmt(m.alignment.mean_deg, 2) << " / " << fmt(m.alignment.p95_deg, 2) << " / " << fmt(m.alignment.max_deg, 1) << " | "
       << fmt(m.min_corner_angle_deg, 1) << " | " << m.t_junctions_relaxed << " | " << fmt(median(tm)) << " | " << fmt(median(th))
       << " | " << fmt(median(tf)) << " | " << fmt(median(tr)) << " | " << fmt(median(tt)) << " |\n";
    rows.push_back({{"case", c.name}, {"mesh_vertices", g.mesh.V.rows()}, {"mesh_min_angle_deg", g.mesh.min_angle_deg},
                    {"cones_plus", pos}, {"cones_minus", neg}, {"poincare_hopf_holds", g.field.poincare_hopf_holds},
                    {"energy_complex_init", g.field.energy_total_complex}, {"energy_miq", g.field.energy_total_miq},
                    {"vertices", m.vertices}, {"faces", m.faces}, {"quad_fraction", m.quad_fraction},
                    {"face_degree_histogram", hist}, {"irregular_vertices", m.irregular_vertices},
                    {"alignment_mean_deg", m.alignment.mean_deg}, {"alignment_p95_deg", m.alignment.p95_deg},
                    {"alignment_max_deg", m.alignment.max_deg}, {"min_corner_angle_deg", m.min_corner_angle_deg},
                    {"crossings", m.crossings}, {"t_junctions_relaxed", m.t_junctions_relaxed},
                    {"time_mesh_s", median(tm)}, {"time_heuristics_s", median(th)}, {"time_field_s", median(tf)},
                    {"time_remesh_s", median(tr)}, {"time_total_s", median(tt)}});
  }
  md << "\nFields: cones are the singularities of the cross field (index sum checked against Poincaré–Hopf in every "
        "case); irregular V counts interior vertices of valence ≠ 4 and boundary vertices of valence ≠ 3 (domain corners "
        "excluded); alignment is the angle of interior edges to the nearest field direction at their midpoint.\n";
  std::ofstream(out / "form.md") << md.str();
  std::ofstream(out / "form.json") << rows.dump(2) << "\n";

  // Figure 6: best fit with the heuristics switched on one by one.
  std::ostringstream f6;
  Json f6rows = Json::array();
  f6 << "# Figure 6 reproduction: force-flow heuristics and the best fit\n\n"
     << "Scene `scenes/fig6_heuristics.json`: three supported sides, a slanted open edge, a ridge crease along x = 0, "
        "anticlastic everywhere. Γ+ generated with 500 target vertices, then the paper's best fit (surface loads). "
        "d_H is the symmetric Hausdorff distance between S and the target over the bounding-box diagonal.\n\n"
     << "| heuristics | Γ+ V | quads | \\|E_U\\| | status | iterations | Err | d_H | fit s |\n|---|---|---|---|---|---|---|---|---|\n";
  struct Variant {
    std::string name, json;
  };
  const std::vector<Variant> variants = {
      {"none", R"({"open_edges":false,"creases":false,"anticlastic":false})"},
      {"open edges", R"({"open_edges":true,"creases":false,"anticlastic":false})"},
      {"open edges + creases", R"({"open_edges":true,"creases":true,"anticlastic":false})"},
      {"all three", R"({"open_edges":true,"creases":true,"anticlastic":true})"}};
  for (size_t k = 0; k < variants.size(); ++k) {
    const auto& v = variants[k];
    std::cerr << "[bench_form] fig6: " << v.name << "\n";
    const masonry::pipeline::FitStage fit = masonry::pipeline::run_fit(
        load_scene((scenes / "fig6_heuristics.json").string(), {"form_diagram.generate.heuristics=" + v.json}), {8},
        {true, "bench_form"});
    const Scene& sc = fit.scene;
    const PreparedForm& pf = fit.pf;
    const ThrustNetwork& net = fit.net;
    const FormDiagram& ff = fit.final_form;
    const double diag = fit.diagonal;
    const double err = fit.max_relative_residual;
    const HausdorffResult& hd = fit.hausdorff;
    const auto& m = pf.generated->remesh.metrics;
    const std::string tag = std::to_string(k) + "_" + v.name.substr(0, v.name.find(' '));
    std::ofstream(out / "fig6" / (tag + "_form.svg")) << form_plan_svg(sc.domain, pf.form, pf.generated->remesh.streamlines);
    std::ofstream(out / "fig6" / (tag + "_field.svg")) << field_svg(sc.domain, *pf.generated);
    std::ofstream(out / "fig6" / (tag + "_forces.svg")) << form_svg(ff, pf.topo, net);
    const double fit_s = net.time_reciprocal_s + net.time_best_fit_s + net.time_finish_s;
    f6 << "| " << v.name << " | " << m.vertices << " | " << fmt(100 * m.quad_fraction, 1) << " % | " << pf.topo.edges.size()
       << " | " << to_string(net.status) << (net.self_supporting ? "" : " (not self-supporting)") << " | " << net.iterations << " | "
       << err << " | " << fmt(hd.distance / diag, 4) << " | " << fmt(fit_s, 2) << " |\n";
    f6rows.push_back({{"heuristics", v.name}, {"vertices", m.vertices}, {"quad_fraction", m.quad_fraction},
                      {"unsupported_edges", pf.topo.edges.size()}, {"status", to_string(net.status)},
                      {"self_supporting", net.self_supporting}, {"scale_r", net.scale_r}, {"iterations", net.iterations},
                      {"max_relative_residual", err}, {"hausdorff", hd.distance / diag},
                      {"max_height_error", (net.z - sc.target->heights(net.form)).cwiseAbs().maxCoeff() / diag},
                      {"time_fit_s", fit_s}});
  }
  f6 << "\nPictures: `fig6/<n>_<variant>_{form,field,forces}.svg` (Γ+ with streamlines, the cross field, and the fitted "
        "form diagram coloured by horizontal force).\n";
  std::ofstream(out / "fig6.md") << f6.str();
  std::ofstream(out / "fig6.json") << f6rows.dump(2) << "\n";
  std::cout << md.str() << "\n" << f6.str();
  return 0;
}
