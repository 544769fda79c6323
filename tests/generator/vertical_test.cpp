// Vertical equilibrium (Eq. 14-17) against the peer cases' stored RhinoVAULT results.
#include <gtest/gtest.h>

#include <sstream>

#include "generator/tna/best_fit.h"
#include "generator/tna/loads.h"
#include "generator/tna/metrics.h"
#include "generator/tna/vertical.h"
#include "test_util.h"

namespace masonry::gen {
namespace {

class PeerVertical : public ::testing::TestWithParam<std::string> {};

TEST_P(PeerVertical, TopologyMatchesPeerEdges) {
  const auto pc = test::load_peer(GetParam());
  EXPECT_EQ(pc.topo.edges.size(), pc.peer_edge_count);
  EXPECT_TRUE(pc.q.allFinite()) << "every E_U edge has a peer force density";
  // each unloaded closing face of the peer is one open-edge chain (one extra Γ* vertex)
  EXPECT_EQ(pc.topo.chains.size(), pc.raw["unloaded_faces"].size());
  EXPECT_EQ(pc.topo.num_dual_vertices, static_cast<int>(pc.raw["faces"].size()));
}

// With the peer's q and its load rule (corner-quad tributary areas on the current surface,
// density 1, thickness t), the self-consistent heights reproduce RhinoVAULT's reference_z.
TEST_P(PeerVertical, ReproducesReferenceHeights) {
  auto pc = test::load_peer(GetParam());
  Eigen::VectorXd z = pc.form.support_z, p;
  const int it = self_consistent_heights(pc.form, pc.topo, pc.q, LoadModel::Surface, 1.0, 500, 1e-15, z, p);
  ASSERT_GT(it, 0);
  const double dz = (z - pc.reference_z).cwiseAbs().maxCoeff();
  const double zmax = pc.reference_z.cwiseAbs().maxCoeff();
  // peer README: 1.4e-6 ... 8.3e-5 on seven cases, 6.2e-3 on examples_lips_7 (stopped early)
  const double tol = GetParam() == "examples_lips_7" ? 7e-3 : 1e-4;
  EXPECT_LT(dz, tol) << "max |z - reference_z| = " << dz << " (zmax " << zmax << ", " << it << " load iterations)";
  std::ostringstream os;
  os << dz;
  RecordProperty("max_abs_dz", os.str());
}

// The exact linear part: loads frozen at the reference surface, the solve satisfies Eq. 14 to
// round-off (checked through the 3D residual with the peer's own heights' loads).
TEST_P(PeerVertical, LinearSolveIsExact) {
  auto pc = test::load_peer(GetParam());
  const Eigen::VectorXd p = vertex_loads(pc.form, pc.reference_z, LoadModel::Surface, 1.0);
  VerticalSolver solver(pc.topo);
  ASSERT_TRUE(solver.factorize(pc.q));
  const Eigen::VectorXd z = solver.solve(p, pc.form.support_z);
  double worst = 0.0;
  for (int v : pc.topo.unsupported) {
    double s = 0.0;
    for (int e : pc.topo.vertex_edges[v]) {
      const int o = pc.topo.edges[e][0] == v ? pc.topo.edges[e][1] : pc.topo.edges[e][0];
      s += pc.q[e] * (z[v] - z[o]);
    }
    worst = std::max(worst, std::abs(s - p[v]) / std::max(p.maxCoeff(), 1e-300));
  }
  EXPECT_LT(worst, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(RhinoVault, PeerVertical, ::testing::ValuesIn(test::rhinovault_cases()));

// Eq. 15-17 on an exact case: on a uniform grid (spacing h) with projected loads p = ρh² and
// w = 1, z = r·c·(2 - x² - y²) with c = ρ/4 solves L z = r p exactly (the 5-point Laplacian of a
// quadratic is exact), so the optimal scale toward 3·c·(2 - x² - y²) is r = 3.
TEST(OptimalScale, RecoversKnownScale) {
  Domain d;
  d.outer = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  FormDiagram f = make_grid_form_diagram(d, 10, 10, {{SupportSpec::Kind::BoundaryOuter, {}}});
  const TnaTopology t = prepare_form_diagram(f, "grid");
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(t.edges.size()));
  const Eigen::VectorXd p = vertex_loads(f, Eigen::VectorXd::Zero(f.vertices.rows()), LoadModel::Projected, 4.0);
  VerticalSolver solver(t);
  ASSERT_TRUE(solver.factorize(w));
  const double h = 0.2;  // grid spacing; 5-point Laplacian of c(x^2+y^2) is exact: 4c h^2 w = p
  const double c = 4.0 * h * h / (4.0 * h * h);  // ρ h² / (4 h² w) with ρ = 4, w = 1
  Eigen::VectorXd target(f.vertices.rows());
  for (int v = 0; v < target.size(); ++v)
    target[v] = 3.0 * c * (2.0 - f.vertices(v, 0) * f.vertices(v, 0) - f.vertices(v, 1) * f.vertices(v, 1));
  Eigen::VectorXd zf = Eigen::VectorXd::Zero(target.size());
  for (int v = 0; v < target.size(); ++v)
    if (f.supported[v]) zf[v] = target[v];
  const ScaleResult s = optimal_scale(solver, t, p, zf, target);
  EXPECT_TRUE(s.reachable);
  EXPECT_NEAR(s.r, 3.0, 1e-12);
  EXPECT_LT((s.z - target).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(OptimalScale, InvertedTargetIsNotReachable) {
  Domain d;
  d.outer = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  FormDiagram f = make_grid_form_diagram(d, 6, 6, {{SupportSpec::Kind::BoundaryOuter, {}}});
  const TnaTopology t = prepare_form_diagram(f, "grid");
  VerticalSolver solver(t);
  ASSERT_TRUE(solver.factorize(Eigen::VectorXd::Ones(static_cast<Eigen::Index>(t.edges.size()))));
  const Eigen::VectorXd p = vertex_loads(f, Eigen::VectorXd::Zero(f.vertices.rows()), LoadModel::Projected, 1.0);
  Eigen::VectorXd h(f.vertices.rows());
  for (int v = 0; v < h.size(); ++v) h[v] = -f.vertices(v, 0) * (1 - f.vertices(v, 0)) * f.vertices(v, 1) * (1 - f.vertices(v, 1));
  const ScaleResult s = optimal_scale(solver, t, p, Eigen::VectorXd::Zero(h.size()), h);
  EXPECT_FALSE(s.reachable);
  EXPECT_LT(s.r, 0.0);
}

}  // namespace
}  // namespace masonry::gen
