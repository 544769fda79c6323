// The quasi-static contact verdict against analytic truth and laws: the incline slides at exactly
// tan θ = μ (the exact Coulomb cone, not a pyramid), tipping under a horizontal body force at
// λ = b/h and sliding at λ = μ, the harmonic stack limit, the 20-voussoir arch's minimum
// thickness (t/R = 0.1075), gravity reversed never stands, forces independent of the contact
// stiffness (displacements inversely proportional to it), and with friction out of play the
// point-load factor of the arch agrees with the rigid-block LP (both are the no-tension limit
// load, Heyman's theorems); joint gaps settle the blocks without changing those laws.
#include <gtest/gtest.h>

#include <cmath>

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
