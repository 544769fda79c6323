// Equilibrium best fit (generator/tna/equilibrium_fit.h): gradient against finite differences,
// monotone descent, exact equilibrium on the cases the reciprocal projection could not solve
// (zero-force families, open edges), and an honest not_reachable_in_compression.
#include <gtest/gtest.h>

#include <random>

#include "generator/io/targets.h"
#include "generator/tna/best_fit.h"
#include "generator/tna/equilibrium_fit.h"
#include "generator/tna/loads.h"
#include "generator/tna/metrics.h"

namespace masonry::gen {
namespace {

struct Case {
  FormDiagram form;
  TnaTopology topo;
  std::shared_ptr<HeightField> H;
};

Case grid_case(const std::string& expr, const std::vector<SupportSpec>& sup, int n, double half = 1.0) {
  Case c;
  Domain d;
  d.outer = {{-half, -half}, {half, -half}, {half, half}, {-half, half}};
  c.form = make_grid_form_diagram(d, n, n, sup);
  c.H = make_expression_field(expr);
  for (int v = 0; v < c.form.vertices.rows(); ++v)
    if (c.form.supported[v]) c.form.support_z[v] = c.H->height(c.form.vertices(v, 0), c.form.vertices(v, 1));
  c.topo = prepare_form_diagram(c.form, "grid");
  return c;
}

std::vector<SupportSpec> long_edges(double half = 1.0) {
  return {{SupportSpec::Kind::Polyline, {{-half, -half}, {half, -half}}},
          {SupportSpec::Kind::Polyline, {{-half, half}, {half, half}}}};
}

// ∂E/∂θ (adjoint: x, y and z all depend on w; H is evaluated at the moving plan positions)
// against central differences, on a barrel with open ends (the plan moves) and random w.
TEST(EquilibriumFit, GradientMatchesCentralDifferences) {
  Case c = grid_case("0.6*cos(0.75*y) + 0.1*sin(2*x)", long_edges(), 10);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0.5, 2.0);
  Eigen::VectorXd w(Eigen::Index(c.topo.edges.size()));
  for (auto& x : w) x = U(rng);
  const Eigen::VectorXd p = vertex_loads(c.form, Eigen::VectorXd::Zero(c.form.vertices.rows()), LoadModel::Projected, 1.0);
  // (alpha, face reference scale): plan term off/on; face terms off, and on for every face
  // (reference areas 3x the input: faces below 1.5x their input area have a face term)
  for (auto [alpha, faces] : {std::pair{0.0, 0.0}, std::pair{1.0, 0.0}, std::pair{0.1, 3.0}}) {
    Eigen::VectorXd g;
    Eigen::MatrixX2d X;
    ASSERT_TRUE(std::isfinite(equilibrium_fit_energy(c.form, c.topo, *c.H, w, p, alpha, &g, &X, nullptr, faces)));
    EXPECT_GT((X - c.form.vertices).cwiseAbs().maxCoeff(), 1e-3) << "the plan must move for the test to mean anything";
    double worst = 0.0;
    for (int e = 0; e < w.size(); e += 3) {
      const double h = 1e-6;
      Eigen::VectorXd wp = w, wm = w;
      wp[e] *= std::exp(h);
      wm[e] *= std::exp(-h);
      const double fd = (equilibrium_fit_energy(c.form, c.topo, *c.H, wp, p, alpha, nullptr, nullptr, nullptr, faces) -
                         equilibrium_fit_energy(c.form, c.topo, *c.H, wm, p, alpha, nullptr, nullptr, nullptr, faces)) /
                        (2 * h);
      worst = std::max(worst, std::abs(fd - g[e]) / g.cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst, 1e-5) << "alpha " << alpha << ", faces " << faces;
  }
}

// A barrel vault with straight open ends: equilibrium needs the longitudinal edges to carry no
// force (each transverse strip is an arch). The reciprocal projection stalled here at min w ≈
// −5e-6 max w (tension_required); the equilibrium fit ends in compression with exact
// equilibrium, the longitudinal force densities driven toward zero and the open ends straight.
TEST(EquilibriumFit, BarrelWithOpenEndsNeedsZeroForceFamily) {
  Case c = grid_case("0.8*(1 - y^2)", long_edges(), 12);
  BestFitOptions o;
  o.loads = LoadModel::Projected;
  o.max_iterations = 3000;
  const ThrustNetwork net = fit_thrust_network(c.form, c.topo, *c.H, o);
  EXPECT_TRUE(gives_surface(net.status)) << to_string(net.status);
  EXPECT_TRUE(net.self_supporting);
  EXPECT_GT(net.w.minCoeff(), 0.0);
  EXPECT_LT(max_relative_residual(net.form, net.z, net.w, net.loads, c.topo), 1e-10);
  const double diag = bounding_box_diagonal(net.form, net.z);
  EXPECT_LT(net.max_height_deviation / diag, 2e-3);
  EXPECT_LT(net.max_plan_move / diag, 2e-3);
  // longitudinal (x-direction) vs transverse (y-direction) force densities
  double wx = 0, wy = 0;
  for (size_t e = 0; e < c.topo.edges.size(); ++e) {
    const Eigen::RowVector2d d = c.form.vertices.row(c.topo.edges[e][1]) - c.form.vertices.row(c.topo.edges[e][0]);
    double& m = std::abs(d.x()) > std::abs(d.y()) ? wx : wy;
    m = std::max(m, net.w[Eigen::Index(e)]);
  }
  EXPECT_LT(wx, 0.05 * wy) << "longitudinal edges must carry (almost) no force";
}

// Every accepted step lowers the objective it reports (E at fixed loads, within a load pass),
// also with surface loads on a generated-like irregular case (open edge, crease).
TEST(EquilibriumFit, DescentNeverGoesUphill) {
  Case c = grid_case("0.5*(1 - x^2) + 0.3*(1 - abs(y))", {{SupportSpec::Kind::Polyline, {{-1, -1}, {-1, 1}, {1, 1}, {1, -1}}}}, 14);
  BestFitOptions o;
  const ThrustNetwork net = fit_thrust_network(c.form, c.topo, *c.H, o);
  ASSERT_GT(net.trace.energy.size(), 5u);
  for (size_t k = 1; k < net.trace.energy.size(); ++k) {
    if (net.trace.pass[k] != net.trace.pass[k - 1]) continue;
    EXPECT_LE(net.trace.energy[k], net.trace.energy[k - 1]) << "step " << k;
  }
  EXPECT_TRUE(net.self_supporting);
  EXPECT_LT(max_relative_residual(net.form, net.z, net.w, net.loads, c.topo), 1e-10);
  EXPECT_LT(net.load_mismatch, 1e-9) << "final loads are those of the final surface";
  // the loads are the surface loads of the network's own geometry
  FormDiagram fin = c.form;
  fin.vertices = net.form;
  const Eigen::VectorXd p = vertex_loads(fin, net.z, LoadModel::Surface, o.rho_N_per_m2);
  EXPECT_LT((p - net.loads).cwiseAbs().maxCoeff() / p.maxCoeff(), 1e-9);
}

// A cantilever (a plate on one support line, drooping toward its free end) has no network in
// horizontal equilibrium at all: with supports on one line, every free vertex of Γ(w) is a
// positive weighted mean of its neighbours, so Γ(w) collapses onto the line for any w > 0.
// Reported as not_reachable_in_compression (stop rule plan_collapses), not as a solver failure.
TEST(EquilibriumFit, CantileverIsNotReachableInCompression) {
  Case c = grid_case("0.3 - 0.2*(x + 1)", {{SupportSpec::Kind::Polyline, {{-1, -1}, {-1, 1}}}}, 10);
  BestFitOptions o;
  const ThrustNetwork net = fit_thrust_network(c.form, c.topo, *c.H, o);
  EXPECT_EQ(net.status, FitStatus::NotReachableInCompression) << to_string(net.status);
  EXPECT_EQ(net.stop_rule, "plan_collapses");
  Eigen::MatrixX2d X;
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(Eigen::Index(c.topo.edges.size()));
  EXPECT_FALSE(std::isfinite(equilibrium_fit_energy(c.form, c.topo, *c.H, w, Eigen::VectorXd::Zero(c.form.vertices.rows()), 0.1,
                                                     nullptr, &X)));
}

// A trough hanging between two support lines (a chain's shape, i.e. tension): a compression
// network rises above its supports (maximum principle: z_i exceeds a weighted mean of its
// neighbours), so its heights stay at least the trough's depth (0.6 m, 0.21 of the diagonal)
// away from H. Reachable in plan, not in height.
TEST(EquilibriumFit, HangingTroughIsNotReachableInCompression) {
  Case c = grid_case("-0.6*(1 - y^2)", long_edges(), 10);
  BestFitOptions o;
  const ThrustNetwork net = fit_thrust_network(c.form, c.topo, *c.H, o);
  EXPECT_EQ(net.status, FitStatus::NotReachableInCompression) << to_string(net.status) << " " << net.stop_rule;
  const double diag = bounding_box_diagonal(net.form, net.z);
  EXPECT_GT(std::max(net.max_plan_move, net.max_height_deviation) / diag, o.reach_tolerance_rel);
}

}  // namespace
}  // namespace masonry::gen
