// The quasi-static contact verdict against analytic truth and laws: the incline slides at exactly
// tan θ = μ (the exact Coulomb cone, not a pyramid), tipping under a horizontal body force at
// λ = b/h and sliding at λ = μ, the harmonic stack limit, the 20-voussoir arch's minimum
// thickness (t/R = 0.1075), gravity reversed never stands, forces independent of the contact
// stiffness (displacements inversely proportional to it), and with friction out of play the
// point-load factor of the arch agrees with the rigid-block LP (both are the no-tension limit
// load, Heyman's theorems); joint gaps settle the blocks without changing those laws; the
// interface forces it reports balance every block's weight (Newton), match the incline's
// W cos θ / W sin θ with the centre of pressure under the centroid, and put the near-critical
// arch's thrust line at the five hinges of its mechanism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "generator/core/block.h"
#include "sim/assemblies.h"
#include "verify/contact.h"

namespace masonry::verify {
namespace {

ContactResult run(const gen::BlockAssembly& a, LoadPattern p = LoadPattern::None, int block = -1,
                  const ContactOptions& o = {}) {
  return solve_contact(a, find_interfaces(a), p, block, o);
}

TEST(Contact, InclineSlidesAtTheExactFrictionAngle) {
  const double mu = 0.6, tc = std::atan(mu) * 180 / M_PI;
  sim::InclineParams p;
  p.angle_deg = tc - 0.3;
  const ContactResult s = run(sim::make_incline(p, mu));
  EXPECT_EQ(s.status, "stands");
  EXPECT_LT(s.max_displacement_rel, 1e-4);
  p.angle_deg = tc + 0.3;
  const ContactResult f = run(sim::make_incline(p, mu));
  EXPECT_EQ(f.status, "collapses");
  EXPECT_FALSE(f.stands);
  ASSERT_FALSE(f.first_moving.empty());
  EXPECT_EQ(f.first_moving[0], 0);
}

TEST(Contact, TippingAndSlidingLoadFactors) {
  sim::InclineParams p;
  p.angle_deg = 0;
  p.width = 0.1;
  p.height = 0.4;
  const ContactResult tip = run(sim::make_incline(p, 0.8), LoadPattern::Horizontal);
  EXPECT_EQ(tip.load_status, "collapse_load");
  EXPECT_NEAR(tip.load_factor, 0.25, 1e-3 * 0.25);
  p.width = 0.4;
  p.height = 0.1;
  const ContactResult slide = run(sim::make_incline(p, 0.5), LoadPattern::Horizontal);
  EXPECT_EQ(slide.load_status, "collapse_load");
  EXPECT_NEAR(slide.load_factor, 0.5, 1e-3 * 0.5);
}

TEST(Contact, HarmonicStackLimit) {
  sim::StackParams p;
  p.overhang_fraction = 0.99;
  EXPECT_TRUE(run(sim::make_stack(p)).stands);
  p.overhang_fraction = 1.01;
  EXPECT_EQ(run(sim::make_stack(p)).status, "collapses");
}

TEST(Contact, ArchMinimumThickness) {
  sim::ArchParams p;
  p.extrados_samples = 16;
  p.thickness = 0.1075 * 1.01;
  const ContactResult s = run(sim::make_arch(p));
  EXPECT_TRUE(s.stands) << s.status;
  EXPECT_GT(s.open_contacts, 0) << "a near-critical arch stands on hinges";
  p.thickness = 0.1075 * 0.99;
  const ContactResult f = run(sim::make_arch(p));
  EXPECT_EQ(f.status, "collapses");
  EXPECT_LT(f.gravity_reached, 1.0);
}

TEST(Contact, GravityReversedNeverStands) {
  ContactOptions up;
  up.gravity_sign = -1;
  sim::ArchParams a;
  EXPECT_EQ(run(sim::make_arch(a), LoadPattern::None, -1, up).status, "collapses");
  sim::StackParams s;
  s.overhang_fraction = 0.5;
  EXPECT_EQ(run(sim::make_stack(s), LoadPattern::None, -1, up).status, "collapses");
  sim::BarrelParams b;
  EXPECT_EQ(run(sim::make_barrel(b), LoadPattern::None, -1, up).status, "collapses");
}

TEST(Contact, ForcesDoNotDependOnTheStiffnessScale) {
  sim::ArchParams p;
  p.thickness = 0.15;
  const auto a = sim::make_arch(p);
  ContactOptions soft, stiff;
  soft.compliance = 1e-5;
  stiff.compliance = 1e-7;
  const ContactResult s = run(a, LoadPattern::PointLoad, -1, soft), t = run(a, LoadPattern::PointLoad, -1, stiff);
  ASSERT_EQ(s.load_status, "collapse_load");
  ASSERT_EQ(t.load_status, "collapse_load");
  EXPECT_NEAR(s.load_factor, t.load_factor, 2e-4 * t.load_factor);
  EXPECT_NEAR(s.max_displacement_rel / t.max_displacement_rel, 100.0, 1e-3 * 100.0);
}

TEST(Contact, ArchPointLoadAgreesWithTheLimitAnalysisLp) {
  sim::ArchParams p;
  p.thickness = 0.15;
  const auto a = sim::make_arch(p);
  const auto I = find_interfaces(a);
  RbeOptions fine;
  fine.pyramid_sides = 64;  // friction does not govern; a fine pyramid removes its inscribed margin
  const RbeResult lp = solve_rbe(a, I, LoadPattern::PointLoad, -1, fine);
  const ContactResult c = solve_contact(a, I, LoadPattern::PointLoad);
  ASSERT_EQ(lp.status, "collapse_load");
  ASSERT_EQ(c.load_status, "collapse_load");
  EXPECT_NEAR(c.load_factor, lp.load_factor, 1e-3 * lp.load_factor);
  EXPECT_FALSE(c.collapse_blocks.empty());
}

// Imperfect fit: joints that start open by up to a seeded random gap. The blocks settle by at
// most the gap before their joints bear, the friction angle stays Coulomb's, the same seed gives
// the same state, and gravity reversed still cannot stand.
TEST(Contact, JointGapsSettleTheBlocksWithoutChangingTheLaws) {
  const double mu = 0.6, tc = std::atan(mu) * 180 / M_PI;
  sim::InclineParams p;
  p.angle_deg = tc - 0.3;
  const auto incline = sim::make_incline(p, mu);
  ContactOptions gap;
  gap.joint_gap = 1e-3 * incline.characteristic_length_m;
  const ContactResult exact = run(incline), loose = run(incline, LoadPattern::None, -1, gap);
  ASSERT_TRUE(exact.stands);
  ASSERT_TRUE(loose.stands) << loose.status << " " << loose.diagnostic;
  EXPECT_GT(loose.max_displacement_m, 10 * exact.max_displacement_m) << "the block settles onto its joints";
  EXPECT_LT(loose.max_displacement_m, gap.joint_gap + 10 * exact.max_displacement_m);
  EXPECT_EQ(run(incline, LoadPattern::None, -1, gap).max_displacement_m, loose.max_displacement_m) << "seeded";
  ContactOptions other = gap;
  other.gap_seed = 2;
  EXPECT_NE(run(incline, LoadPattern::None, -1, other).max_displacement_m, loose.max_displacement_m);
  p.angle_deg = tc + 0.3;
  EXPECT_EQ(run(sim::make_incline(p, mu), LoadPattern::None, -1, gap).status, "collapses");
  // the arch well above its minimum thickness stands on imperfect joints, and never upside down
  sim::ArchParams a;
  a.thickness = 0.15;
  const auto arch = sim::make_arch(a);
  ContactOptions agap;
  agap.joint_gap = 1e-4 * arch.characteristic_length_m;
  const ContactResult g = run(arch, LoadPattern::None, -1, agap);
  EXPECT_TRUE(g.stands) << g.status << " " << g.diagnostic;
  EXPECT_LT(g.max_displacement_rel, 1e-2);
  agap.gravity_sign = -1;
  EXPECT_EQ(run(arch, LoadPattern::None, -1, agap).status, "collapses");
}

// Resultant on the block of each interface the block is side a of, minus those it is side b of,
// plus its weight: zero (per block, in units of the mean weight).
double worst_force_balance(const gen::BlockAssembly& a, const std::vector<Interface>& I, const ContactResult& c) {
  std::vector<Eigen::Vector3d> sum(a.blocks.size(), Eigen::Vector3d::Zero());
  double total = 0;
  for (size_t b = 0; b < a.blocks.size(); ++b) {
    const double w = gen::mass_properties(a.blocks[b]).volume * a.density_kg_m3 * 9.81;
    sum[b].z() -= w, total += w;
  }
  for (size_t i = 0; i < I.size(); ++i) {
    sum[size_t(I[i].a)] += c.forces[i].resultant;
    if (I[i].b >= 0) sum[size_t(I[i].b)] -= c.forces[i].resultant;
  }
  double worst = 0;
  for (const auto& s : sum) worst = std::max(worst, s.norm());
  return worst / (total / double(a.blocks.size()));
}

TEST(Contact, InterfaceForcesBalanceTheBlocksAndMatchTheIncline) {
  // incline 2° below the friction angle: one joint carrying W cos θ and W sin θ, its centre of
  // pressure on the plane straight below the block's centroid (moment balance)
  const double mu = 0.6, theta = std::atan(mu) - 2 * M_PI / 180;
  sim::InclineParams p;
  p.angle_deg = theta * 180 / M_PI;
  const auto incline = sim::make_incline(p, mu);
  const auto I = find_interfaces(incline);
  const ContactResult s = solve_contact(incline, I, LoadPattern::None);
  ASSERT_TRUE(s.stands);
  ASSERT_EQ(s.forces.size(), I.size());
  ASSERT_EQ(I.size(), 1u);
  const gen::MassProperties mp = gen::mass_properties(incline.blocks[0]);
  const double W = mp.volume * incline.density_kg_m3 * 9.81;
  const ContactInterfaceForce& F = s.forces[0];
  EXPECT_NEAR(F.normal_N, W * std::cos(theta), 1e-6 * W);
  EXPECT_NEAR(F.shear_N, W * std::sin(theta), 1e-6 * W);
  EXPECT_NEAR((F.resultant + Eigen::Vector3d(0, 0, -W)).norm(), 0.0, 1e-6 * W);
  const Eigen::Vector3d below = mp.centroid - (mp.centroid - I[0].centroid).dot(I[0].normal) / I[0].normal.z() * Eigen::Vector3d::UnitZ();
  EXPECT_LT((F.centre_of_pressure - below).norm(), 1e-6 * incline.characteristic_length_m);
  EXPECT_FALSE(F.hinge);
  EXPECT_FALSE(F.sliding);
  EXPECT_EQ(F.open_points, 0);
  // a barrel of staggered rings: every block in equilibrium with its joints, the supports carry it all
  const auto barrel = sim::make_barrel(sim::BarrelParams{});
  const auto J = find_interfaces(barrel);
  const ContactResult b = solve_contact(barrel, J, LoadPattern::None);
  ASSERT_TRUE(b.stands);
  ASSERT_EQ(b.forces.size(), J.size());
  EXPECT_LT(worst_force_balance(barrel, J, b), 1e-6);
  double up = 0, total = 0;
  for (size_t i = 0; i < J.size(); ++i)
    if (J[i].b < 0) up += b.forces[i].resultant.z();
  for (const auto& blk : barrel.blocks) total += gen::mass_properties(blk).volume * barrel.density_kg_m3 * 9.81;
  EXPECT_NEAR(up, total, 1e-6 * total);
}

TEST(Contact, TheNearCriticalArchsThrustLineTouchesTheFiveHingesOfItsMechanism) {
  // 1 % above the minimum thickness every admissible thrust line is close to the limit one,
  // which touches the extrados at the crown and the springings and the intrados at the haunches
  // (Heyman), 54.5° from the crown (Milankovitch; Ochsendorf 2002): the joint at 54° of the 20
  // voussoirs' 9° joints. The centres of pressure, as a position across the ring
  // e = (r − R) / (t / 2) (joint centroids on the centre line), say where the thrust line passes.
  sim::ArchParams p;
  p.extrados_samples = 16;
  p.thickness = 0.1075 * 1.01;
  const auto a = sim::make_arch(p);
  const auto I = find_interfaces(a);
  const ContactResult c = solve_contact(a, I, LoadPattern::None);
  ASSERT_TRUE(c.stands);
  ASSERT_EQ(c.forces.size(), I.size());
  // equilibrium to the friction fixed point's tolerance (1e-6 of the largest bound, a few weights)
  EXPECT_LT(worst_force_balance(a, I, c), 1e-5);
  std::vector<std::pair<double, double>> line;  // (x of the joint, e)
  for (size_t i = 0; i < I.size(); ++i) {
    const Eigen::Vector3d q = c.forces[i].centre_of_pressure;
    line.emplace_back(I[i].centroid.x(), (std::hypot(q.x(), q.z()) - p.radius) / (0.5 * p.thickness));
  }
  std::sort(line.begin(), line.end());
  ASSERT_EQ(line.size(), 21u) << "19 joints and two springings";
  for (const auto& [x, e] : line) EXPECT_LE(std::abs(e), 1 + 1e-9) << "inside the ring at x " << x;
  for (size_t k = 0; k < line.size(); ++k) EXPECT_NEAR(line[k].second, line[20 - k].second, 1e-6) << "symmetric";
  EXPECT_NEAR(line[10].first, 0.0, 1e-9);
  EXPECT_GE(line[10].second, 0.99) << "extrados at the crown";
  EXPECT_GE(line[0].second, 0.95) << "extrados at the springing";
  const auto haunch = std::min_element(line.begin() + 11, line.end(), [](auto& u, auto& v) { return u.second < v.second; });
  EXPECT_LE(haunch->second, -0.99) << "intrados at the haunch";
  EXPECT_NEAR(std::asin(haunch->first / p.radius) * 180 / M_PI, 54.5, 4.5);
}

TEST(Contact, BadInput) {
  sim::ArchParams p;
  const auto a = sim::make_arch(p);
  EXPECT_THROW(solve_contact(a, {}, LoadPattern::None), std::invalid_argument);
  ContactOptions bad;
  bad.compliance = 0;
  EXPECT_THROW(solve_contact(a, find_interfaces(a), LoadPattern::None, -1, bad), std::invalid_argument);
  ContactOptions negative;
  negative.joint_gap = -1e-3;
  EXPECT_THROW(solve_contact(a, find_interfaces(a), LoadPattern::None, -1, negative), std::invalid_argument);
}

}  // namespace
}  // namespace masonry::verify
