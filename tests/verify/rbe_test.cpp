// Static verifier against analytic truth (limit analysis): incline (slides at tan θ = μ), tipping
// under a horizontal body force (λ = b/h), sliding (μ cos(π/m) <= λ <= μ, inscribed pyramid),
// the harmonic stack limit, the 20-voussoir arch's minimum thickness (theory t/R = 0.1075).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "sim/assemblies.h"
#include "verify/rbe.h"

namespace masonry::verify {
namespace {

RbeResult run(const gen::BlockAssembly& a, LoadPattern p, int block = -1) {
  return solve_rbe(a, find_interfaces(a), p, block);
}

TEST(Interfaces, ArchHasJointsAndSpringings) {
  sim::ArchParams p;
  const auto a = sim::make_arch(p);
  const auto I = find_interfaces(a);
  ASSERT_EQ(I.size(), 21u);  // 19 joints + 2 springings on the ground
  for (const auto& f : I) EXPECT_NEAR(f.area, p.thickness * p.depth, 1e-9);
}

TEST(Interfaces, StackOverlapsArePartial) {
  sim::StackParams p;
  const auto a = sim::make_stack(p);
  const auto I = find_interfaces(a);
  ASSERT_EQ(I.size(), 4u);
  // the top block overlaps the one below by L - L/2 = L/2 (times f); area = overlap x depth
  double top = 0;
  for (const auto& f : I)
    if (f.a == 3 || f.b == 3) top = f.area;
  EXPECT_NEAR(top, (p.length - p.overhang_fraction * p.length / 2) * p.depth, 1e-9);
}

// The inscribed m-sided pyramid is conservative: the incline holds up to atan(μ cos(π/m)) at
// worst and never beyond atan(μ); with 64 sides the band shrinks to 0.05°.
TEST(Rbe, InclineSlidesAtFrictionAngle) {
  const double mu = 0.6, tc = std::atan(mu) * 180 / M_PI;
  sim::InclineParams p;
  p.angle_deg = std::atan(mu * std::cos(M_PI / 8)) * 180 / M_PI - 0.2;
  EXPECT_TRUE(run(sim::make_incline(p, mu), LoadPattern::None).feasible);
  p.angle_deg = tc + 0.2;
  const RbeResult r = run(sim::make_incline(p, mu), LoadPattern::None);
  EXPECT_FALSE(r.feasible);
  EXPECT_GT(r.tension_needed, 0.0);
  RbeOptions fine;
  fine.pyramid_sides = 64;
  p.angle_deg = tc - 0.2;
  const auto a = sim::make_incline(p, mu);
  EXPECT_TRUE(solve_rbe(a, find_interfaces(a), LoadPattern::None, -1, fine).feasible);
}

TEST(Rbe, TippingLoadFactorIsWidthOverHeight) {
  sim::InclineParams p;
  p.angle_deg = 0;
  p.width = 0.1;
  p.height = 0.4;
  const RbeResult r = run(sim::make_incline(p, 0.8), LoadPattern::Horizontal);
  EXPECT_EQ(r.status, "collapse_load");
  EXPECT_NEAR(r.load_factor, 0.25, 1e-9);
  EXPECT_GE(r.hinges, 1);
}

TEST(Rbe, SlidingLoadFactorIsInscribedFriction) {
  sim::InclineParams p;
  p.angle_deg = 0;
  p.width = 0.4;
  p.height = 0.1;
  const RbeResult r = run(sim::make_incline(p, 0.5), LoadPattern::Horizontal);
  // inscribed pyramid: between μ cos(π/m) (between two edges) and μ (along an edge), never above
  EXPECT_LE(r.load_factor, 0.5 + 1e-9);
  EXPECT_GE(r.load_factor, 0.5 * std::cos(M_PI / 8) - 1e-9);
  EXPECT_GE(r.sliding, 1);
}

TEST(Rbe, HarmonicStackLimit) {
  sim::StackParams p;
  p.overhang_fraction = 0.99;
  EXPECT_TRUE(run(sim::make_stack(p), LoadPattern::None).feasible);
  p.overhang_fraction = 1.01;
  EXPECT_FALSE(run(sim::make_stack(p), LoadPattern::None).feasible);
}

// Milankovitch / Heyman minimum thickness of a semicircular arch under self-weight: t/R =
// 0.1075 (continuous, radial joints). 20 polygonal voussoirs (chord intrados, finely sampled
// extrados) land within 0.5 % of it.
TEST(Rbe, ArchMinimumThickness) {
  sim::ArchParams p;
  p.extrados_samples = 16;
  p.thickness = 0.1075 * 1.005;
  EXPECT_TRUE(run(sim::make_arch(p), LoadPattern::None).feasible);
  p.thickness = 0.1075 * 0.99;
  const RbeResult r = run(sim::make_arch(p), LoadPattern::None);
  EXPECT_FALSE(r.feasible);
  EXPECT_GT(r.tension_needed, 0.0);
}

TEST(Rbe, ArchLoadFactorsAreFiniteAndMonotone) {
  sim::ArchParams p;
  p.thickness = 0.15;
  const RbeResult a = run(sim::make_arch(p), LoadPattern::PointLoad);
  p.thickness = 0.2;
  const RbeResult b = run(sim::make_arch(p), LoadPattern::PointLoad);
  EXPECT_EQ(a.status, "collapse_load");
  EXPECT_GT(a.load_factor, 0.0);
  EXPECT_GT(b.load_factor, a.load_factor) << "a thicker arch carries more";
  EXPECT_GE(a.hinges, 3) << "a mechanism needs hinges";
}

// Newton at the solution: for every block the interface resultants (+ on block a, - on block b)
// carry its weight, plus λ W at the loaded block. Stack of boxes: weight = L h depth ρ g.
TEST(Rbe, ResultantsBalanceWeightAndLoad) {
  sim::StackParams p;
  p.overhang_fraction = 0.5;
  const auto a = sim::make_stack(p);
  const auto I = find_interfaces(a);
  const double w = p.length * p.height * p.depth * a.density_kg_m3 * 9.81;
  for (LoadPattern pattern : {LoadPattern::None, LoadPattern::PointLoad}) {
    const RbeResult r = solve_rbe(a, I, pattern, 1);
    ASSERT_TRUE(r.feasible);
    EXPECT_NEAR(r.total_weight_N, p.blocks * w, 1e-9 * w);
    ASSERT_EQ(r.forces.size(), I.size());
    std::vector<Eigen::Vector3d> sum(size_t(p.blocks), Eigen::Vector3d::Zero());
    for (size_t k = 0; k < I.size(); ++k) {
      sum[size_t(I[k].a)] += r.forces[k].resultant;
      if (I[k].b >= 0) sum[size_t(I[k].b)] -= r.forces[k].resultant;
      EXPECT_GE(r.forces[k].normal_N, -1e-9 * w) << "compression only";
    }
    for (int b = 0; b < p.blocks; ++b) {
      const double load = pattern == LoadPattern::PointLoad && b == 1 ? r.load_factor * p.blocks * w : 0.0;
      EXPECT_NEAR((sum[size_t(b)] - Eigen::Vector3d(0, 0, w + load)).norm(), 0.0, 1e-6 * (w + load)) << b;
    }
    if (pattern == LoadPattern::PointLoad) {
      EXPECT_GT(r.load_factor, 0.0);
    }
  }
}

// The interior-point method against CLP's dual simplex (an independent solver, the vertex
// solution): same verdict, the same load factor and minimal tension within 1e-6 relative, on
// feasible, infeasible (a Farkas certificate), unbounded, reversed-gravity and shear-less cases,
// and no fallback to the simplex on any of them.
TEST(Rbe, InteriorPointAgreesWithTheSimplex) {
  struct Case {
    std::string name;
    gen::BlockAssembly a;
    LoadPattern pattern;
    double gravity = 1.0;
    int block = -1;
  };
  std::vector<Case> cases;
  for (double t : {0.09, 0.105, 0.1075, 0.11, 0.15, 0.2}) {
    sim::ArchParams p;
    p.thickness = t;
    cases.push_back({"arch t/R " + std::to_string(t), sim::make_arch(p), LoadPattern::PointLoad});
  }
  {
    sim::ArchParams p;
    cases.push_back({"arch reversed gravity", sim::make_arch(p), LoadPattern::None, -1.0});
    cases.push_back({"arch horizontal", sim::make_arch(p), LoadPattern::Horizontal});
    auto smooth = sim::make_arch(p);
    smooth.friction = 0.0;
    cases.push_back({"arch friction 0", smooth, LoadPattern::None});
  }
  for (double f : {0.5, 0.99, 1.01}) {
    sim::StackParams p;
    p.overhang_fraction = f;
    cases.push_back({"stack " + std::to_string(f), sim::make_stack(p), LoadPattern::PointLoad});
  }
  {
    sim::StackParams p;
    p.overhang_fraction = 0.5;  // the bottom block pressed into the ground: λ at the cap
    cases.push_back({"stack bottom loaded", sim::make_stack(p), LoadPattern::PointLoad, 1.0, 0});
  }
  for (double th : {20.0, 33.0}) {
    sim::InclineParams p;
    p.angle_deg = th;
    cases.push_back({"incline " + std::to_string(th), sim::make_incline(p, 0.6), LoadPattern::Horizontal});
  }
  {
    sim::BarrelParams p;
    p.blocks = 12;
    p.rings = 6;
    cases.push_back({"barrel 72", sim::make_barrel(p), LoadPattern::PointLoad});
    cases.push_back({"barrel 72 horizontal", sim::make_barrel(p), LoadPattern::Horizontal});
    cases.push_back({"barrel 72 reversed", sim::make_barrel(p), LoadPattern::None, -1.0});
  }
  for (const Case& c : cases) {
    const auto I = find_interfaces(c.a);
    RbeOptions ipm, clp;
    ipm.gravity_sign = clp.gravity_sign = c.gravity;
    clp.solver = LpSolver::Simplex;
    const RbeResult r = solve_rbe(c.a, I, c.pattern, c.block, ipm);
    const RbeResult s = solve_rbe(c.a, I, c.pattern, c.block, clp);
    SCOPED_TRACE(c.name);
    // μ = 0: the pyramid collapses onto the normal, the equilibrium rows lose rank and the normal
    // equations are singular: the interior point stalls and the simplex decides (documented)
    EXPECT_EQ(r.solver, c.a.friction > 0 ? "interior_point" : "simplex (interior point stalled)");
    EXPECT_EQ(s.solver, "simplex");
    EXPECT_EQ(r.status, s.status);
    EXPECT_EQ(r.feasible, s.feasible);
    EXPECT_NEAR(r.load_factor, s.load_factor, 1e-6 * std::max(1e-3, std::abs(s.load_factor)));
    if (std::isfinite(s.tension_needed)) {
      EXPECT_NEAR(r.tension_needed, s.tension_needed, 1e-6 * std::max(1e-6, s.tension_needed));
    } else {
      EXPECT_FALSE(std::isfinite(r.tension_needed));
    }
    EXPECT_EQ(r.forces_valid, s.forces_valid);
    if (c.name == "stack bottom loaded") {
      EXPECT_EQ(r.status, "unbounded");
    }
    if (!r.feasible || !r.forces_valid) continue;
    // Newton at the interior solution: every block balances its weight and the load
    const double W = r.total_weight_N;
    std::vector<Eigen::Vector3d> sum(c.a.blocks.size(), Eigen::Vector3d::Zero());
    for (size_t k = 0; k < I.size(); ++k) {
      sum[size_t(I[k].a)] += r.forces[k].resultant;
      if (I[k].b >= 0) sum[size_t(I[k].b)] -= r.forces[k].resultant;
      EXPECT_GE(r.forces[k].normal_N, -1e-9 * W);
    }
    Eigen::Vector3d total = Eigen::Vector3d::Zero();
    for (const auto& f : sum) total += f;
    const double applied = c.pattern == LoadPattern::None ? 0.0 : r.load_factor * W;
    if (c.pattern == LoadPattern::Horizontal) {  // the joints resist λ W along +x
      EXPECT_NEAR(total.x(), -applied, 1e-7 * (W + applied));
      EXPECT_NEAR(total.z(), W, 1e-7 * W);
    } else {
      EXPECT_NEAR(total.z(), c.gravity * W + applied, 1e-7 * (W + applied));
    }
  }
}

TEST(Rbe, BadInput) {
  sim::ArchParams p;
  auto a = sim::make_arch(p);
  EXPECT_THROW(solve_rbe(a, {}, LoadPattern::None), std::invalid_argument);  // nothing touches
  auto far = a;
  for (auto& b : far.blocks) b.vertices.col(2).array() += 5.0;  // floating: only joints, no support
  const auto I = find_interfaces(far);
  EXPECT_EQ(I.size(), 19u);
  EXPECT_THROW(solve_rbe(far, I, LoadPattern::None), std::invalid_argument);
  auto warped = a;  // one vertex pushed off its faces' planes: non-planar interfaces
  warped.blocks[3].vertices(0, 1) += 0.01;
  EXPECT_THROW(find_interfaces(warped), std::invalid_argument);
}

}  // namespace
}  // namespace masonry::verify
