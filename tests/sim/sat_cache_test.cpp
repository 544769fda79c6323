// The hull-pair separating-axis cache (sim/sat_cache.h) against Bullet's own narrow phase:
// with a vanishing tolerance it must be Bullet's SAT + face clipping bit for bit (same state
// hash as the world without the cache), and with the default tolerance it must skip most
// tests while the physics tests (protocols_test.cpp, with the default) keep their verdicts.
// The point-load factor of either against the limit-analysis LP: tests/verify/bullet_lp_test.cpp.
#include <gtest/gtest.h>

#include <btBulletCollisionCommon.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "sim/assemblies.h"
#include "sim/protocols.h"
#include "sim/sat_cache.h"

namespace masonry::sim {
namespace {

SimSettings short_screening(double tolerance) {
  SimSettings s = preset("screening");
  s.settle_s = 2.0;
  s.world.sat_cache_tolerance = tolerance;
  return s;
}

TEST(SatCache, RotationBoundIsAnUpperBoundTightAtMicroRadians) {
  // truth: the angle a rotation was built from (axis-angle), from 1e-9 rad to 3 rad, applied to
  // random orientations; the bound must never be below it and stay within 1e-11 rad + 1e-11
  // relative of it. The quaternion's acos misses tiny angles by up to ~6e-8 rad: the control.
  std::mt19937 rng(7);
  std::normal_distribution<double> n;
  double worst_over = 0, worst_acos = 0;
  for (int i = 0; i < 2000; ++i) {
    btQuaternion q(n(rng), n(rng), n(rng), n(rng));
    q.normalize();
    btVector3 axis(n(rng), n(rng), n(rng));
    axis.normalize();
    const double angle = std::pow(10.0, -9.0 + 9.47 * (i % 101) / 100.0);
    const btTransform from(q), to(btQuaternion(axis, angle) * q);
    const double b = rotation_bound(to, from);
    ASSERT_GE(b, angle) << "angle " << angle;
    worst_over = std::max(worst_over, (b - angle) / (1.0 + angle));
    const btQuaternion dq = to.getRotation() * from.getRotation().inverse();
    worst_acos = std::max(worst_acos, std::abs(2.0 * std::acos(std::min(1.0, std::abs(double(dq.getW())))) - angle));
  }
  std::printf("rotation bound: at most %.3g above the angle; acos of w off by up to %.3g rad\n", worst_over, worst_acos);
  EXPECT_LT(worst_over, 1e-11);
  EXPECT_GT(worst_acos, 1e-9);  // the control: the conditioning the bound avoids
}

TEST(SatCache, VanishingToleranceIsBulletsOwnNarrowPhase) {
  // a barrel: staggered voussoirs, face contacts along rings and between rings, separated
  // diagonal neighbours whose boxes overlap (the exact separated-axis path)
  BarrelParams p;
  p.rings = 3;
  const Assembly a = make_barrel(p);
  const StabilityReport off = run_formwork_removal(a, short_screening(0.0));
  const StabilityReport exact = run_formwork_removal(a, short_screening(1e-300));
  EXPECT_TRUE(off.stable);
  EXPECT_EQ(off.state_hash, exact.state_hash) << "the cached path differs from Bullet's SAT + clipping";
}

TEST(SatCache, DefaultToleranceSkipsMostTestsOfAStandingVault) {
  BarrelParams p;
  p.rings = 3;
  const Assembly a = make_barrel(p);
  const StabilityReport r = run_formwork_removal(a, short_screening(WorldDef{}.sat_cache_tolerance));
  ASSERT_TRUE(r.stable);
  const auto& st = r.sat_tests;
  const double total = double(st.full + st.reused + st.apart);
  std::printf("hull-pair tests: %lld full, %lld axis reused, %lld still apart\n", st.full, st.reused, st.apart);
  ASSERT_GT(total, 0.0);
  EXPECT_LT(st.full / total, 0.25);
  EXPECT_GT(st.reused, 0);
  EXPECT_GT(st.apart, 0);
  const StabilityReport off = run_formwork_removal(a, short_screening(0.0));
  EXPECT_EQ(off.sat_tests.full + off.sat_tests.reused + off.sat_tests.apart, 0) << "without the cache Bullet's own algorithm runs";
}

TEST(SatCache, MotionBoundOnSeparatedPairsIsTheProjectionsAnswer) {
  // A separated pair is confirmed apart without projecting while B has moved (relative to A)
  // by less than the gap along their separating axis. It must give the answer the projections
  // give, so the same simulation to the last bit: on a standing barrel (micrometre motion, the
  // bound holds for most checks) and on an arch collapsing under a point load (blocks flying
  // apart and into each other, the bound failing and the gap re-measured), with the recorded
  // aftermath.
  BarrelParams p;
  p.rings = 3;
  const Assembly barrel = make_barrel(p);
  SimSettings on = short_screening(WorldDef{}.sat_cache_tolerance), off = on;
  off.world.sat_bound_apart = false;
  const StabilityReport a = run_formwork_removal(barrel, on), b = run_formwork_removal(barrel, off);
  EXPECT_EQ(a.state_hash, b.state_hash);
  EXPECT_EQ(a.sat_tests.apart, b.sat_tests.apart);
  EXPECT_EQ(a.sat_tests.full, b.sat_tests.full);
  EXPECT_EQ(b.sat_tests.apart_bounded, 0);
  EXPECT_GT(a.sat_tests.apart_bounded, a.sat_tests.apart / 2) << "the bound should spare most projections of a standing vault";
  std::printf("barrel: %lld of %lld apart checks by the bound\n", a.sat_tests.apart_bounded, a.sat_tests.apart);

  ArchParams ap;
  ap.thickness = 0.15;
  const Assembly arch = make_arch(ap);
  on.settle_s = off.settle_s = 1.0;
  on.load_rate = off.load_rate = 0.5;
  Recording ra, rb;
  const LoadReport la = run_point_load(arch, on, -1, &ra), lb = run_point_load(arch, off, -1, &rb);
  ASSERT_TRUE(la.collapsed);
  EXPECT_EQ(la.collapse_load_factor, lb.collapse_load_factor);
  ASSERT_EQ(ra.frames.size(), rb.frames.size());
  ASSERT_GT(ra.collapse_frame, 0);
  for (size_t f = 0; f < ra.frames.size(); ++f)
    for (size_t k = 0; k < ra.frames[f].position.size(); ++k)
      ASSERT_EQ(ra.frames[f].position[k], rb.frames[f].position[k]) << "frame " << f << ", block " << k;
}

TEST(SatCache, ArchStandsThickAndCollapsesThinWithEitherNarrowPhase) {
  // the 20-voussoir arch (theory t/R 0.1075) stands at 0.13 and collapses at 0.09 with the full
  // test every step and with the cache (the point load against the LP: verify/bullet_lp_test.cpp)
  for (double tol : {0.0, WorldDef{}.sat_cache_tolerance}) {
    SimSettings s = preset("screening");
    s.world.sat_cache_tolerance = tol;
    ArchParams thick, thin;
    thick.thickness = 0.13;
    thin.thickness = 0.09;
    EXPECT_TRUE(run_formwork_removal(make_arch(thick), s).stable) << "tolerance " << tol;
    EXPECT_FALSE(run_formwork_removal(make_arch(thin), s).stable) << "tolerance " << tol;
  }
}

}  // namespace
}  // namespace masonry::sim
