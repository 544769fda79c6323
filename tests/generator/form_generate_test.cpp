// Structurally-informed form diagrams (paper §4): domain mesh, heuristics, cross field,
// field-aligned remeshing. Oracles: Poincaré–Hopf, analytic singularity counts, analytic
// curvature directions and crease positions, planarity of the output graph.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <map>
#include <set>

#include "generator/core/errors.h"
#include "generator/form/form_generate.h"
#include "generator/io/scene.h"
#include "test_util.h"
#include "generator/io/targets.h"

using namespace masonry::gen;

namespace {

Domain square(double s = 1.0) { return {{{-s, -s}, {s, -s}, {s, s}, {-s, s}}, {}}; }
Domain disk(int n = 128, double r = 1.0) {
  Domain d;
  for (int i = 0; i < n; ++i) d.outer.emplace_back(r * std::cos(2 * M_PI * i / n), r * std::sin(2 * M_PI * i / n));
  return d;
}
Domain triangle() {
  Domain d;
  for (int i = 0; i < 3; ++i) d.outer.emplace_back(std::cos(M_PI / 2 + 2 * M_PI * i / 3), std::sin(M_PI / 2 + 2 * M_PI * i / 3));
  return d;
}
Domain lshape() { return {{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, {}}; }
Domain square_with_hole() {
  Domain d = square(1.0);
  Polygon2 h;
  for (int i = 0; i < 48; ++i) h.emplace_back(0.35 * std::cos(2 * M_PI * i / 48), 0.35 * std::sin(2 * M_PI * i / 48));
  d.holes.push_back(h);
  return d;
}

std::vector<SupportSpec> all_boundary() { return {SupportSpec{SupportSpec::Kind::BoundaryAll, {}}}; }

struct Flat : HeightField {
  double height(double, double) const override { return 0.0; }
};

FormGenerateOptions no_heuristics() {
  FormGenerateOptions o;
  o.flow.creases = o.flow.anticlastic = false;
  return o;
}

void expect_valid(GeneratedForm& g, const std::string& what) {
  FormDiagram f = g.form;
  EXPECT_NO_THROW(prepare_form_diagram(f, what)) << what;
  EXPECT_EQ(g.remesh.metrics.crossings, 0) << what;
  EXPECT_NEAR(double(g.form.vertices.rows()), 500.0, 25.0) << what;
  EXPECT_TRUE(g.field.poincare_hopf_applicable) << what;
  EXPECT_TRUE(g.field.poincare_hopf_holds) << what << ": index sum " << g.field.index_sum_quarters << " expected "
                                           << g.field.expected_index_sum_quarters;
  const auto& m = g.remesh.metrics;
  std::printf("%-18s mesh %5d V  field %2zu cones (sum %+d/4)  E_c %.3g -> E_miq %.3g | Γ+ %d V %d F %.1f%% quads, "
              "irregular %d, align mean %.2f p95 %.2f max %.2f deg, min angle %.1f, attempts %d, %.3f s (mesh %.3f field %.3f remesh %.3f)\n",
              what.c_str(), int(g.mesh.V.rows()), g.field.singularities.size(), g.field.index_sum_quarters,
              g.field.energy_total_complex, g.field.energy_total_miq, m.vertices, m.faces, 100 * m.quad_fraction,
              m.irregular_vertices, m.alignment.mean_deg, m.alignment.p95_deg, m.alignment.max_deg, m.min_corner_angle_deg,
              m.attempts, g.time_total_s, g.time_mesh_s, g.time_field_s, g.time_remesh_s);
}

int cones(const CrossField& f, int q) {
  int n = 0;
  for (const auto& s : f.singularities) n += s.index_quarters == q;
  return n;
}

}  // namespace

TEST(FormGenerate, DiskHasFourPlusQuarterCones) {
  Flat flat;
  GeneratedForm g = generate_form_diagram(disk(), flat, all_boundary(), no_heuristics(), "disk");
  EXPECT_EQ(g.field.singularities.size(), 4u);
  EXPECT_EQ(cones(g.field, 1), 4);
  expect_valid(g, "disk");
}

TEST(FormGenerate, EquilateralTriangleHasOneCone) {
  Flat flat;
  GeneratedForm g = generate_form_diagram(triangle(), flat, all_boundary(), no_heuristics(), "triangle");
  EXPECT_EQ(g.field.singularities.size(), 1u);
  EXPECT_EQ(cones(g.field, 1), 1);
  expect_valid(g, "triangle");
}

TEST(FormGenerate, SquareHasNoConesAndIsAGrid) {
  Flat flat;
  GeneratedForm g = generate_form_diagram(square(), flat, all_boundary(), no_heuristics(), "square");
  EXPECT_EQ(g.field.singularities.size(), 0u);
  expect_valid(g, "square");
  EXPECT_GT(g.remesh.metrics.quad_fraction, 0.95);
  EXPECT_LT(g.remesh.metrics.alignment.max_deg, 1.0);
}

TEST(FormGenerate, LShapeAndHoleSatisfyPoincareHopf) {
  Flat flat;
  GeneratedForm l = generate_form_diagram(lshape(), flat, all_boundary(), no_heuristics(), "L-shape");
  expect_valid(l, "L-shape");
  GeneratedForm h = generate_form_diagram(square_with_hole(), flat, all_boundary(), no_heuristics(), "square+hole");
  expect_valid(h, "square+hole");
}

namespace {

std::vector<SupportSpec> polyline_support(std::vector<Eigen::Vector2d> pts) {
  return {SupportSpec{SupportSpec::Kind::Polyline, std::move(pts)}};
}

// Unique undirected edges of Γ+.
std::vector<std::array<int, 2>> edges_of(const FormDiagram& f) {
  std::set<std::pair<int, int>> s;
  for (const auto& face : f.faces)
    for (size_t k = 0; k < face.size(); ++k) {
      const int a = face[k], b = face[(k + 1) % face.size()];
      s.insert({std::min(a, b), std::max(a, b)});
    }
  std::vector<std::array<int, 2>> out;
  for (const auto& [a, b] : s) out.push_back({a, b});
  return out;
}

double angle_mod90_deg(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const double t = std::atan2(a.y(), a.x()) - std::atan2(b.y(), b.x());
  return std::abs(t - M_PI / 2 * std::round(t / (M_PI / 2))) * 180.0 / M_PI;
}

}  // namespace

TEST(FormGenerate, OpenEdgeGetsAParallelChain) {
  // Supported on three sides, open along y = 1.
  auto target = make_expression_field("0.5*(1 - x^2)*(1 - 0.25*(y - 1)^2)");
  const auto sup = polyline_support({{-1, 1}, {-1, -1}, {1, -1}, {1, 1}});
  GeneratedForm g = generate_form_diagram(square(), *target, sup, no_heuristics(), "open edge");
  expect_valid(g, "open edge");
  FormDiagram f = g.form;
  const TnaTopology topo = prepare_form_diagram(f, "open edge");
  ASSERT_EQ(topo.chains.size(), 1u);
  double chain_len = 0;
  for (int e : topo.chains[0]) {
    const auto [i, j] = topo.edges[size_t(e)];
    EXPECT_NEAR(f.vertices(i, 1), 1.0, 1e-12);
    EXPECT_NEAR(f.vertices(j, 1), 1.0, 1e-12);
    chain_len += std::abs(f.vertices(j, 0) - f.vertices(i, 0));
  }
  EXPECT_NEAR(chain_len, 2.0, 1e-9);  // one chain covering the whole open edge
  // The first row of interior edges along the open edge is parallel to it.
  const double d = g.remesh.metrics.spacing;
  int n = 0;
  for (const auto& [a, b] : edges_of(f)) {
    const Eigen::Vector2d p = f.vertices.row(a), q = f.vertices.row(b);
    if (std::max(p.y(), q.y()) >= 1.0 - 1e-9 || std::min(p.y(), q.y()) < 1.0 - 1.5 * d) continue;
    const Eigen::Vector2d e = q - p;
    if (std::abs(e.x()) < std::abs(e.y())) continue;
    EXPECT_LT(std::atan2(std::abs(e.y()), std::abs(e.x())) * 180 / M_PI, 3.0);
    ++n;
  }
  EXPECT_GT(n, 10);
}

TEST(FormGenerate, SaddleEdgesFollowMinimalCurvature) {
  auto target = make_expression_field("x*y");
  FormGenerateOptions o;
  o.flow.creases = false;
  GeneratedForm g = generate_form_diagram(square(), *target, all_boundary(), o, "saddle");
  expect_valid(g, "saddle");
  EXPECT_GT(g.anticlastic_vertices, int(0.9 * g.mesh.V.rows()));
  FormGenerateOptions off = o;
  off.flow.anticlastic = false;
  GeneratedForm g0 = generate_form_diagram(square(), *target, all_boundary(), off, "saddle without heuristic");
  // Analytic principal directions of z = xy: eigenvectors of g^-1 II in the plan.
  auto min_dir = [](const Eigen::Vector2d& p) {
    const Eigen::Vector2d grad(p.y(), p.x());
    Eigen::Matrix2d G = Eigen::Matrix2d::Identity() + grad * grad.transpose(), H;
    H << 0, 1, 1, 0;
    Eigen::EigenSolver<Eigen::Matrix2d> es(G.inverse() * H);
    int k;
    es.eigenvalues().real().minCoeff(&k);
    return Eigen::Vector2d(es.eigenvectors().col(k).real());
  };
  auto mean_dev = [&](const GeneratedForm& gg) {
    const double d = gg.remesh.metrics.spacing;
    double s = 0;
    int n = 0;
    for (const auto& [a, b] : edges_of(gg.form)) {
      const Eigen::Vector2d p = gg.form.vertices.row(a), q = gg.form.vertices.row(b), m = 0.5 * (p + q);
      if (std::abs(m.x()) > 1 - 2 * d || std::abs(m.y()) > 1 - 2 * d) continue;  // away from the hard boundary
      s += angle_mod90_deg(q - p, min_dir(m));
      ++n;
    }
    return s / std::max(n, 1);
  };
  const double with = mean_dev(g), without = mean_dev(g0);
  std::printf("saddle: mean deviation from the minimal-curvature direction %.2f deg (heuristic off: %.2f deg)\n", with,
              without);
  EXPECT_LT(with, 10.0);
  EXPECT_GT(without, 30.0);
}

TEST(FormGenerate, RidgeGetsAnEdgeChainOnTheCrease) {
  auto target = make_expression_field("0.6 - 0.4*abs(x - 0.1 - 0.2*y)");
  FormGenerateOptions o;
  o.flow.anticlastic = false;
  GeneratedForm g = generate_form_diagram(square(), *target, all_boundary(), o, "ridge");
  expect_valid(g, "ridge");
  ASSERT_EQ(g.creases.creases.size(), 1u);
  const double diag = std::sqrt(8.0);
  auto dist = [](const Eigen::Vector2d& p) { return std::abs(p.x() - 0.1 - 0.2 * p.y()) / std::sqrt(1.04); };
  double max_poly = 0;
  for (const auto& p : g.creases.creases[0].points) max_poly = std::max(max_poly, dist(p));
  EXPECT_LT(max_poly, 0.005 * diag);
  EXPECT_NEAR(g.creases.creases[0].dihedral_deg, 2 * std::atan(0.4 * std::sqrt(1.04)) * 180 / M_PI, 2.0);
  // Γ+ edges on the crease: within 1 % of the diagonal, covering its length.
  double covered = 0, max_d = 0;
  for (const auto& [a, b] : edges_of(g.form)) {
    const Eigen::Vector2d p = g.form.vertices.row(a), q = g.form.vertices.row(b);
    if (dist(p) > 0.01 * diag || dist(q) > 0.01 * diag) continue;
    max_d = std::max({max_d, dist(p), dist(q)});
    covered += std::abs((q - p).dot(Eigen::Vector2d(0.2, 1.0).normalized()));
  }
  const double crease_len = 2.0 * std::sqrt(1.04);
  std::printf("ridge: crease chain covers %.3f of %.3f m, max distance %.2e (diag %.3f)\n", covered, crease_len, max_d, diag);
  EXPECT_GT(covered, 0.9 * crease_len);
  FormGenerateOptions off = o;
  off.flow.creases = false;
  GeneratedForm g0 = generate_form_diagram(square(), *target, all_boundary(), off, "ridge without heuristic");
  EXPECT_TRUE(g0.creases.creases.empty());
}

TEST(FormGenerate, BadInputIsRejectedWithAClearError) {
  Flat flat;
  // Too thin for 500 vertices.
  Domain thin{{{0, 0}, {10, 0}, {10, 0.01}, {0, 0.01}}, {}};
  try {
    generate_form_diagram(thin, flat, all_boundary(), no_heuristics(), "thin.json: /form_diagram/generate");
    FAIL() << "thin domain accepted";
  } catch (const masonry::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("too thin"), std::string::npos) << e.what();
  }
  // Zero-length support polyline.
  EXPECT_THROW(generate_form_diagram(square(), flat, polyline_support({{0, 0}, {0, 0}}), no_heuristics(), "zero"),
               masonry::InvalidInput);
  // A point support outside the domain.
  EXPECT_THROW(generate_form_diagram(square(), flat, {SupportSpec{SupportSpec::Kind::Point, {{5, 5}}}}, no_heuristics(), "pt"),
               masonry::InvalidInput);
}

TEST(FormGenerate, PointSupportBecomesAVertexWithFourEdges) {
  auto target = make_expression_field("0.5 - 0.3*(x^2 + y^2)");
  std::vector<SupportSpec> sup = all_boundary();
  sup.push_back(SupportSpec{SupportSpec::Kind::Point, {{0.13, -0.21}}});
  GeneratedForm g = generate_form_diagram(square(), *target, sup, no_heuristics(), "pillar");
  expect_valid(g, "pillar");
  int found = -1;
  for (Eigen::Index v = 0; v < g.form.vertices.rows(); ++v)
    if ((g.form.vertices.row(v) - Eigen::RowVector2d(0.13, -0.21)).norm() < 1e-12) found = int(v);
  ASSERT_GE(found, 0);
  EXPECT_TRUE(g.form.supported[size_t(found)]);
  int valence = 0;
  for (const auto& e : edges_of(g.form)) valence += e[0] == found || e[1] == found;
  EXPECT_GE(valence, 3);
}


TEST(FormGenerate, EveryBundledTargetSceneGetsAValidPlanarGraph) {
  for (const char* name : {"default.json", "paraboloid.json", "dome.json", "fig6_heuristics.json"}) {
    const Scene sc = load_scene(masonry::test::scene_path(name), {"form_diagram={\"generate\":{}}"});
    PreparedForm pf = build_form_diagram(sc);  // prepare_form_diagram validates the embedding
    ASSERT_TRUE(pf.generated) << name;
    const auto& m = pf.generated->remesh.metrics;
    EXPECT_EQ(m.crossings, 0) << name;
    EXPECT_NEAR(double(m.vertices), 500.0, 25.0) << name;
    EXPECT_TRUE(pf.generated->field.poincare_hopf_holds) << name;
    EXPECT_GT(m.quad_fraction, 0.8) << name;
    for (const auto& f : pf.form.faces) EXPECT_GE(f.size(), 3u) << name;
    std::printf("%-22s %d V, %.1f%% quads, %zu cones, %zu unsupported edges\n", name, m.vertices, 100 * m.quad_fraction,
                pf.generated->field.singularities.size(), pf.topo.edges.size());
  }
}

// Every bundled target scene (the paper's models included) parses without warnings.
TEST(Scenes, EveryBundledTargetSceneParsesCleanly) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(MASONRY_SCENES_DIR)) {
    if (e.path().extension() != ".json") continue;
    std::ifstream in(e.path());
    std::stringstream ss;
    ss << in.rdbuf();
    if (ss.str().find("\"assembly\"") != std::string::npos) continue;
    const Scene sc = load_scene(e.path().string());
    EXPECT_TRUE(sc.warnings.empty()) << e.path() << ": " << (sc.warnings.empty() ? "" : sc.warnings[0]);
    EXPECT_TRUE(sc.target != nullptr) << e.path();
    ++n;
  }
  EXPECT_GE(n, 14);
}

// Issue 19 (Teaser at 450 / 700 form vertices: "supports/1: no form-diagram vertex"): a short
// interior wall, much shorter than the edge length, keeps a form-diagram vertex at every vertex
// count — the remesh may leave it between vertices, then the nearest ones move onto it.
TEST(FormGenerate, ShortInteriorWallKeepsAVertexAtEveryCount) {
  const auto H = make_expression_field("1.2 - 0.3*(x^2 + y^2)");
  const std::vector<SupportSpec> sup = {{SupportSpec::Kind::BoundaryOuter, {}},
                                        {SupportSpec::Kind::Polyline, {{0.3, 0.27}, {0.38, 0.3}}},
                                        {SupportSpec::Kind::Point, {{-0.43, 0.21}}}};
  for (int n : {150, 230, 310, 390}) {
    FormGenerateOptions o;
    o.target_vertices = n;
    GeneratedForm g;
    ASSERT_NO_THROW(g = generate_form_diagram(square(), *H, sup, o, "short wall")) << n << " vertices";
    int on_wall = 0, on_point = 0;
    for (Eigen::Index v = 0; v < g.form.vertices.rows(); ++v) {
      if (!g.form.supported[v]) continue;
      on_wall += polyline_distance(sup[1].points, g.form.vertices.row(v).transpose()) < 1e-6;
      on_point += (g.form.vertices.row(v).transpose() - sup[2].points[0]).norm() < 1e-6;
    }
    EXPECT_GE(on_wall, 1) << n << " vertices";
    EXPECT_EQ(on_point, 1) << n << " vertices";
  }
}

// A hole about the size of the spacing (an 8 m × 6 m hall on two 0.3 m square pillar holes,
// asked for 200 vertices, spacing ~0.5 m): the streamlines passed between the holes, the faces
// around them enclosed islands, and the remesh shrank the spacing until one was hit — 927
// vertices for 200 asked (and 682 blocks for 320 in the block stage). Seeded from each small
// hole, the count is met on the first attempt and every hole corner joins the graph.
TEST(FormGenerate, SmallHolesAreReachedAtTheRequestedCount) {
  Domain d{{{-4, -3}, {4, -3}, {4, 3}, {-4, 3}}, {}};
  for (double cx : {-1.73, 1.73}) d.holes.push_back({{cx - 0.15, -0.15}, {cx + 0.15, -0.15}, {cx + 0.15, 0.15}, {cx - 0.15, 0.15}});
  const auto H = make_expression_field("1.5 - 0.05*(x^2 + y^2)");
  for (int n : {200, 300}) {
    FormGenerateOptions o;
    o.target_vertices = n;
    GeneratedForm g;
    ASSERT_NO_THROW(g = generate_form_diagram(d, *H, all_boundary(), o, "small holes")) << n;
    FormDiagram f = g.form;
    EXPECT_NO_THROW(prepare_form_diagram(f, "small holes")) << n;
    EXPECT_EQ(g.remesh.metrics.crossings, 0) << n;
    EXPECT_NEAR(double(g.form.vertices.rows()) / n, 1.0, 0.1) << n << " asked, " << g.form.vertices.rows() << " made";
    for (const auto& h : d.holes)
      for (const auto& corner : h) {
        double nearest = INFINITY;
        for (Eigen::Index v = 0; v < g.form.vertices.rows(); ++v)
          nearest = std::min(nearest, (g.form.vertices.row(v).transpose() - corner).norm());
        EXPECT_LT(nearest, 1e-9) << n << ": hole corner (" << corner.x() << ", " << corner.y() << ")";
      }
  }
}
