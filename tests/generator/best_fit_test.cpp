// Best fit (§5.2): analytic gradient vs finite differences, exact oracle, convergence.
#include <gtest/gtest.h>

#include <random>

#include "generator/tna/best_fit.h"
#include "generator/tna/loads.h"
#include "generator/tna/metrics.h"
#include "test_util.h"
#include "generator/io/targets.h"

namespace masonry::gen {
namespace {

FormDiagram square_grid(int n, double half = 1.0) {
  Domain d;
  d.outer = {{-half, -half}, {half, -half}, {half, half}, {-half, half}};
  return make_grid_form_diagram(d, n, n, {{SupportSpec::Kind::BoundaryOuter, {}}});
}

// Appendix gradient against central differences on a non-trivial case: a peer form with open
// boundary faces, random positive w, surface loads frozen, a bumpy target.
TEST(BestFitGradient, MatchesCentralDifferences) {
  auto pc = test::load_peer("examples_cross_vault_6");
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> U(0.5, 2.0);
  Eigen::VectorXd w(static_cast<Eigen::Index>(pc.topo.edges.size()));
  for (auto& x : w) x = U(rng) * pc.q.mean();
  const Eigen::VectorXd p = vertex_loads(pc.form, pc.reference_z, LoadModel::Surface, 1.0);
  Eigen::VectorXd s = pc.reference_z;
  for (int v = 0; v < s.size(); ++v)
    if (!pc.form.supported[v]) s[v] = 1.3 * s[v] + 0.2 * std::sin(pc.form.vertices(v, 0)) * std::cos(pc.form.vertices(v, 1));
  Eigen::VectorXd g;
  fit_energy(pc.form, pc.topo, w, p, s, &g);
  double worst = 0.0;
  for (int e = 0; e < w.size(); e += 7) {
    const double hstep = 1e-5 * w[e];
    Eigen::VectorXd wp = w, wm = w;
    wp[e] += hstep;
    wm[e] -= hstep;
    const double fd = (fit_energy(pc.form, pc.topo, wp, p, s) - fit_energy(pc.form, pc.topo, wm, p, s)) / (2 * hstep);
    worst = std::max(worst, std::abs(fd - g[e]) / std::max(g.cwiseAbs().maxCoeff(), 1e-300));
  }
  EXPECT_LT(worst, 1e-6);
}

// notes/tna-engine.md exact oracle: uniform grid, projected loads, paraboloid target -> round-off fit.
TEST(BestFit, ProjectedParaboloidIsExact) {
  FormDiagram f = square_grid(20);
  const auto H = make_expression_field("1 - 0.25*(x^2 + y^2)");
  for (int v = 0; v < f.vertices.rows(); ++v)
    if (f.supported[v]) f.support_z[v] = H->height(f.vertices(v, 0), f.vertices(v, 1));
  const TnaTopology t = prepare_form_diagram(f, "grid");
  BestFitOptions o;
  o.loads = LoadModel::Projected;
  const ThrustNetwork net = fit_thrust_network(f, t, *H, o);
  const double diag = bounding_box_diagonal(net.form, net.z);
  const Eigen::VectorXd h = H->heights(net.form);
  EXPECT_EQ(net.status, FitStatus::Converged) << to_string(net.status);
  EXPECT_LT((net.z - h).cwiseAbs().maxCoeff() / diag, 1e-9);
  EXPECT_LT(max_relative_residual(net.form, net.z, net.w, net.loads, t), 1e-10);
  // c = ρ/(4w) -> w = ρ/(4c) = ρ with c = 0.25
  EXPECT_NEAR(net.w.mean(), o.rho_N_per_m2, 1e-9 * o.rho_N_per_m2);
}

// notes/tna-engine.md: spherical caps are exactly self-supporting only up to ~51.8° half-angle, so a
// near-hemisphere (89°) cannot be fitted as closely as a 40° cap on the same grid: its best fit
// stays self-supporting (Err at round-off) but far from the target (measured: RMS 7.7e-4 vs
// 1.0e-5 of the diagonal, max 1.6e-3 vs 3.0e-5).
TEST(BestFit, HemisphereIsNotSelfSupporting) {
  auto fit = [](double cap_deg, double& rms, double& err) {
    Domain d;
    const double a = std::sin(cap_deg * M_PI / 180);
    for (int k = 0; k < 32; ++k) d.outer.emplace_back(a * std::cos(2 * M_PI * k / 32), a * std::sin(2 * M_PI * k / 32));
    FormDiagram f = make_grid_form_diagram(d, 20, 20, {{SupportSpec::Kind::BoundaryOuter, {}}});
    const auto H = make_expression_field("sqrt(max(0, 1 - x^2 - y^2)) - " + std::to_string(std::cos(cap_deg * M_PI / 180)));
    for (int v = 0; v < f.vertices.rows(); ++v)
      if (f.supported[v]) f.support_z[v] = H->height(f.vertices(v, 0), f.vertices(v, 1));
    const TnaTopology t = prepare_form_diagram(f, "cap");
    BestFitOptions o;
    o.max_iterations = 3000;
    const ThrustNetwork net = fit_thrust_network(f, t, *H, o);
    EXPECT_TRUE(net.self_supporting);
    const double diag = bounding_box_diagonal(net.form, net.z);
    rms = std::sqrt(net.final_energy / t.unsupported.size()) / diag;
    err = max_relative_residual(net.form, net.z, net.w, net.loads, t);
  };
  double rms40 = 0, rms89 = 0, err40 = 1, err89 = 1;
  fit(40, rms40, err40);
  fit(89, rms89, err89);
  EXPECT_LT(err40, 1e-10);
  EXPECT_LT(err89, 1e-10);
  EXPECT_LT(rms40, 2e-5);
  EXPECT_GT(rms89, 10 * rms40);
  EXPECT_GT(rms89, 2e-4);
}

struct FitCase {
  const char* name;
  const char* expr;
  const char* loads;
};

class Converges : public ::testing::TestWithParam<FitCase> {};

// A dome (spherical cap, self-supporting) and a barrel vault (supported on two opposite edges,
// straight open ends: the edges across them must carry no force) converge to self-supporting
// networks close to the target. (The barrel with projected loads is a known hard case: see
// the notes; the compression projection stalls at min w ≈ -5e-6 max w.)
TEST_P(Converges, SelfSupportingAndClose) {
  const FitCase c = GetParam();
  Domain d;
  d.outer = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  std::vector<SupportSpec> sup;
  if (std::string(c.name) == "barrel")
    sup = {{SupportSpec::Kind::Polyline, {{-1, -1}, {1, -1}}}, {SupportSpec::Kind::Polyline, {{-1, 1}, {1, 1}}}};
  else
    sup = {{SupportSpec::Kind::BoundaryOuter, {}}};
  FormDiagram f = make_grid_form_diagram(d, 16, 16, sup);
  const auto H = make_expression_field(c.expr);
  for (int v = 0; v < f.vertices.rows(); ++v)
    if (f.supported[v]) f.support_z[v] = H->height(f.vertices(v, 0), f.vertices(v, 1));
  const TnaTopology t = prepare_form_diagram(f, c.name);
  BestFitOptions o;
  o.loads = std::string(c.loads) == "surface" ? LoadModel::Surface : LoadModel::Projected;
  o.max_iterations = 3000;
  const ThrustNetwork net = fit_thrust_network(f, t, *H, o);
  EXPECT_TRUE(net.self_supporting) << to_string(net.status);
  EXPECT_NE(net.status, FitStatus::NotReachableInCompression);
  EXPECT_LT(net.final_energy, 0.05 * net.initial_energy) << "best fit must improve on the scaled initial network";
  const double diag = bounding_box_diagonal(net.form, net.z);
  EXPECT_LT((net.z - H->heights(net.form)).cwiseAbs().maxCoeff() / diag, 0.02);
  EXPECT_LT(max_relative_residual(net.form, net.z, net.w, net.loads, t), 1e-10);
  EXPECT_LT(edge_angles_deg(net.form, net.dual, t).maxCoeff(), 0.01);
}

INSTANTIATE_TEST_SUITE_P(Shapes, Converges,
                         ::testing::Values(FitCase{"dome", "sqrt(max(0, 2.2^2 - x^2 - y^2)) - 1.9", "surface"},
                                           FitCase{"dome", "sqrt(max(0, 2.2^2 - x^2 - y^2)) - 1.9", "projected"},
                                           FitCase{"barrel", "0.6*cos(0.75*y)", "surface"}),
                         [](const auto& param_info) { return std::string(param_info.param.name) + "_" + param_info.param.loads; });

}  // namespace
}  // namespace masonry::gen
