// Hard cases (issue 7): each either succeeds with figures known in advance (analytic
// solutions, scale laws) or fails with its documented error; never NaN, never a hang (every
// loop is capped), never a partial result.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include "generator/tna/best_fit.h"
#include "generator/core/errors.h"
#include "generator/form/form_generate.h"
#include "generator/tna/metrics.h"
#include "test_util.h"
#include "generator/io/targets.h"

using namespace masonry::gen;
using masonry::InvalidInput;

namespace {

Domain square(double s = 1.0) { return {{{-s, -s}, {s, -s}, {s, s}, {-s, s}}, {}}; }

struct Fit {
  FormDiagram form;
  TnaTopology topo;
  ThrustNetwork net;
};

Fit fit_on_grid(const Domain& d, const std::string& expr, const std::vector<SupportSpec>& sup, int n, BestFitOptions o) {
  Fit f;
  f.form = make_grid_form_diagram(d, n, n, sup);
  const auto H = make_expression_field(expr);
  for (int v = 0; v < f.form.vertices.rows(); ++v)
    if (f.form.supported[v]) f.form.support_z[v] = H->height(f.form.vertices(v, 0), f.form.vertices(v, 1));
  f.topo = prepare_form_diagram(f.form, "hard case");
  f.net = fit_thrust_network(f.form, f.topo, *H, o);
  return f;
}

void expect_finite(const ThrustNetwork& n, const std::string& what) {
  EXPECT_TRUE(n.z.allFinite()) << what;
  EXPECT_TRUE(n.w.allFinite()) << what;
  EXPECT_TRUE(n.form.allFinite()) << what;
  EXPECT_TRUE(std::isfinite(n.scale_r)) << what;
}

const std::set<std::string> kStatuses = {"converged", "iteration_cap", "not_reachable_in_compression", "tension_required", "diverged"};

}  // namespace

// A nearly flat vault: paraboloid z = h (1 − (x² + y²)/4) under projected loads is exactly
// funicular with uniform force density w = ρ / (4 c), c = h/4, so w·h = ρ for every rise h —
// down to a rise of 1e-4 of the span (forces 10^4 times the weight).
TEST(HardCases, NearlyFlatVaultForcesGrowAsOneOverTheRise) {
  BestFitOptions o;
  o.loads = LoadModel::Projected;
  for (double h : {1.0, 1e-2, 1e-4}) {
    char expr[96];
    std::snprintf(expr, sizeof expr, "%.17g*(1 - 0.25*(x^2 + y^2))", h);
    const Fit f = fit_on_grid(square(), expr, {{SupportSpec::Kind::BoundaryOuter, {}}}, 16, o);
    expect_finite(f.net, expr);
    EXPECT_EQ(f.net.status, FitStatus::Converged) << expr << ": " << to_string(f.net.status);
    EXPECT_LT(max_relative_residual(f.net.form, f.net.z, f.net.w, f.net.loads, f.topo), 1e-10) << expr;
    EXPECT_NEAR(f.net.w.mean() * h / o.rho_N_per_m2, 1.0, 1e-6) << expr;
  }
}

// Tiny and huge coordinates: the same vault at 1e-6 … 1e6 times the size (a micrometre model, a
// vault given in millimetres, a 1,000 km one). Relative figures (Err, height error over the
// diagonal, angle) do not change; force densities scale as s (loads ∝ s², lengths ∝ s).
TEST(HardCases, ScaleInvarianceFrom1eMinus6To1e6) {
  BestFitOptions o;
  o.max_iterations = 200;
  struct R {
    double err, height, w;
    FitStatus status;
  };
  auto run = [&](double s) {
    char expr[160];
    std::snprintf(expr, sizeof expr, "%.17g*(0.6 - 0.2*((x/%.17g)^2 + (y/%.17g)^2) + 0.05*(x/%.17g))", s, s, s, s);
    const Fit f = fit_on_grid(square(s), expr, {{SupportSpec::Kind::BoundaryOuter, {}}}, 14, o);
    expect_finite(f.net, expr);
    const auto H = make_expression_field(expr);
    const double diag = bounding_box_diagonal(f.net.form, f.net.z);
    return R{max_relative_residual(f.net.form, f.net.z, f.net.w, f.net.loads, f.topo),
             (f.net.z - H->heights(f.net.form)).cwiseAbs().maxCoeff() / diag, f.net.w.mean(), f.net.status};
  };
  const R one = run(1.0);
  for (double s : {1e-6, 1e-3, 1e3, 1e6}) {
    const R r = run(s);
    EXPECT_EQ(r.status, one.status) << s << ": " << to_string(r.status) << " vs " << to_string(one.status);
    EXPECT_LT(r.err, 1e-9) << s;
    EXPECT_NEAR(r.height, one.height, 1e-6 + 1e-3 * one.height) << s;
    EXPECT_NEAR(r.w / (s * one.w), 1.0, 1e-3) << s;
  }
}

// The generated form diagram at 1e-3 and 1e3: the same graph size, no crossings.
TEST(HardCases, GeneratedFormDiagramAtTinyAndHugeScales) {
  FormGenerateOptions o;
  o.target_vertices = 200;
  o.domain_vertices = 3000;
  int reference = 0;
  for (double s : {1.0, 1e-3, 1e3}) {
    char expr[128];
    std::snprintf(expr, sizeof expr, "%.17g*(0.8 - 0.3*((x/%.17g)^2 + (y/%.17g)^2))", s, s, s);
    const auto H = make_expression_field(expr);
    const GeneratedForm g = generate_form_diagram(square(s), *H, {{SupportSpec::Kind::BoundaryOuter, {}}}, o, "scale");
    EXPECT_EQ(g.remesh.metrics.crossings, 0) << s;
    EXPECT_TRUE(g.form.vertices.allFinite()) << s;
    const int nv = int(g.form.vertices.rows());
    if (s == 1.0) reference = nv;
    EXPECT_NEAR(nv, reference, 0.05 * reference) << s;
    FormDiagram copy = g.form;
    EXPECT_NO_THROW(prepare_form_diagram(copy, "scale")) << s;
  }
}

// Anticlastic saddle z = 0.5 + 0.3 (x² − y²) supported only on the edges y = ±1: every strip
// x = const is a parabolic arch spanning between the supports, exactly funicular under
// projected loads; the x-direction "valley" needs no force. So the best fit is (nearly) exact,
// with the x edges carrying almost nothing.
TEST(HardCases, SaddleOnTwoEdgesIsCarriedByArchesAlone) {
  BestFitOptions o;
  o.loads = LoadModel::Projected;
  o.max_iterations = 3000;
  const std::vector<SupportSpec> sup = {{SupportSpec::Kind::Polyline, {{-1, -1}, {1, -1}}}, {SupportSpec::Kind::Polyline, {{-1, 1}, {1, 1}}}};
  const Fit f = fit_on_grid(square(), "0.5 + 0.3*(x^2 - y^2)", sup, 12, o);
  expect_finite(f.net, "saddle");
  ASSERT_TRUE(kStatuses.count(to_string(f.net.status))) << to_string(f.net.status);
  EXPECT_TRUE(f.net.self_supporting);
  const auto H = make_expression_field("0.5 + 0.3*(x^2 - y^2)");
  const double diag = bounding_box_diagonal(f.net.form, f.net.z);
  const double herr = (f.net.z - H->heights(f.net.form)).cwiseAbs().maxCoeff() / diag;
  double wx = 0, wy = 0;
  for (size_t e = 0; e < f.topo.edges.size(); ++e) {
    const auto [a, b] = f.topo.edges[e];
    const Eigen::Vector2d d = f.net.form.row(b) - f.net.form.row(a);
    (std::abs(d.x()) > std::abs(d.y()) ? wx : wy) = std::max(std::abs(d.x()) > std::abs(d.y()) ? wx : wy, f.net.w[Eigen::Index(e)]);
  }
  std::printf("saddle on two edges: status %s, height error %.2e of the diagonal, max w along x / along y = %.2e\n",
              to_string(f.net.status), herr, wx / wy);
  EXPECT_LT(herr, 5e-3);
  EXPECT_LT(wx / wy, 0.05);
}

// An unsupported cantilever: a slab held on one edge only cannot stand in compression (the far
// edge's vertices have all their neighbours on one side). Reported as a status with finite
// numbers — never a converged, self-supporting result.
TEST(HardCases, CantileverIsReportedNotSelfSupporting) {
  BestFitOptions o;
  o.max_iterations = 300;
  const std::vector<SupportSpec> sup = {{SupportSpec::Kind::Polyline, {{-1, -1}, {-1, 1}}}};
  try {
    const Fit f = fit_on_grid(square(), "0.4 - 0.1*x", sup, 10, o);
    expect_finite(f.net, "cantilever");
    ASSERT_TRUE(kStatuses.count(to_string(f.net.status))) << to_string(f.net.status);
    std::printf("cantilever: status %s, self-supporting %d\n", to_string(f.net.status), int(f.net.self_supporting));
    const auto H = make_expression_field("0.4 - 0.1*x");
    const double diag = bounding_box_diagonal(f.net.form, f.net.z);
    EXPECT_FALSE(f.net.status == FitStatus::Converged && f.net.self_supporting &&
                 (f.net.z - H->heights(f.net.form)).cwiseAbs().maxCoeff() / diag < 1e-2)
        << "a cantilever cannot be fitted closely in compression";
  } catch (const InvalidInput& e) {  // documented alternative: rejected as unsupportable
    std::printf("cantilever rejected: %s\n", e.what());
    SUCCEED();
  }
}

// A sharp crease (ridge along x = 0) running into a hole: the crease is found and kept inside
// the domain, the generated graph is planar (no crossings) and valid.
TEST(HardCases, CreaseMeetingAHole) {
  Domain d = square();
  for (int i = 0; i < 48; ++i)
    d.holes.resize(1), d.holes[0].emplace_back(0.0 + 0.25 * std::cos(2 * M_PI * i / 48), 0.45 + 0.25 * std::sin(2 * M_PI * i / 48));
  const auto H = make_expression_field("0.9 - 0.45*abs(x) - 0.15*y^2");
  FormGenerateOptions o;
  o.target_vertices = 300;
  o.domain_vertices = 5000;
  const GeneratedForm g = generate_form_diagram(d, *H, {{SupportSpec::Kind::BoundaryOuter, {}}}, o, "crease-hole");
  EXPECT_GE(g.creases.creases.size(), 1u);
  EXPECT_EQ(g.remesh.metrics.crossings, 0);
  EXPECT_TRUE(g.form.vertices.allFinite());
  FormDiagram copy = g.form;
  EXPECT_NO_THROW(prepare_form_diagram(copy, "crease-hole"));
  for (const auto& c : g.creases.creases)
    for (const auto& p : c.points) EXPECT_GT((p - Eigen::Vector2d(0.0, 0.45)).norm(), 0.25 - 1e-9) << "crease points stay out of the hole";
}

// Duplicated and jittered vertices: a triangle soup (every triangle with its own three
// vertices) jittered by 1e-9 is welded by load_mesh and gives the same height field as the
// clean mesh.
TEST(HardCases, DuplicatedAndJitteredMeshVerticesAreWelded) {
  namespace fs = std::filesystem;
  const int n = 12;
  auto z = [](double x, double y) { return 0.7 - 0.2 * (x * x + y * y); };
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> J(-1e-9, 1e-9);
  const fs::path p = fs::temp_directory_path() / "masonry-soup.obj";
  {
    std::ofstream out(p);
    out.precision(17);
    int next = 1;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double x0 = -1 + 2.0 * i / n, x1 = -1 + 2.0 * (i + 1) / n, y0 = -1 + 2.0 * j / n, y1 = -1 + 2.0 * (j + 1) / n;
        const double tri[2][3][2] = {{{x0, y0}, {x1, y0}, {x1, y1}}, {{x0, y0}, {x1, y1}, {x0, y1}}};
        for (const auto& t : tri) {
          for (const auto& q : t) out << "v " << q[0] + J(rng) << " " << q[1] + J(rng) << " " << z(q[0], q[1]) << "\n";
          out << "f " << next << " " << next + 1 << " " << next + 2 << "\n";
          next += 3;
        }
      }
  }
  const LoadedMesh m = load_mesh(p.string(), "soup");
  fs::remove(p);
  EXPECT_EQ(m.V.rows(), (n + 1) * (n + 1)) << "coincident vertices welded";
  EXPECT_EQ(m.F.rows(), 2 * n * n);
  const auto H = make_mesh_field(m.V, m.F);
  double worst = 0;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const double x = -1 + 2.0 * i / n, y = -1 + 2.0 * j / n;
      worst = std::max(worst, std::abs(H->height(x, y) - z(x, y)));
    }
  EXPECT_LT(worst, 2e-7);  // assimp reads OBJ coordinates in single precision (ulp ~6e-8 at 0.7)
  const Domain dom = mesh_xy_domain(m.V, m.F);
  EXPECT_NEAR(std::abs(signed_area(dom.outer)), 4.0, 1e-6);
  EXPECT_TRUE(dom.holes.empty());
}

// Not a height field: a closed box (its top and bottom overlap in plan) is rejected with an
// error naming the problem.
TEST(HardCases, ClosedSurfaceIsNotAHeightField) {
  Eigen::MatrixX3d V(8, 3);
  for (int i = 0; i < 8; ++i) V.row(i) << double(i & 1), double((i >> 1) & 1), double((i >> 2) & 1);
  Eigen::MatrixX3i F(12, 3);
  F << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
  try {
    make_mesh_field(V, F);
    FAIL() << "a closed box is not a height field";
  } catch (const InvalidInput& e) {
    const std::string w = e.what();
    EXPECT_TRUE(w.find("vertical") != std::string::npos || w.find("overlap") != std::string::npos || w.find("fold") != std::string::npos) << w;
  }
}
