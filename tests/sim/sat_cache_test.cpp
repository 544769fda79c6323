// The hull-pair separating-axis cache (sim/sat_cache.h) against Bullet's own narrow phase:
// with a vanishing tolerance it must be Bullet's SAT + face clipping bit for bit (same state
// hash as the world without the cache), and with the default tolerance it must skip most
// tests while the physics tests (protocols_test.cpp, with the default) keep their verdicts.
// The point-load factor of either against the limit-analysis LP: tests/verify/bullet_lp_test.cpp.
#include <gtest/gtest.h>

#include <cstdio>

#include "sim/assemblies.h"
#include "sim/protocols.h"

namespace masonry::sim {
namespace {

SimSettings short_screening(double tolerance) {
  SimSettings s = preset("screening");
  s.settle_s = 2.0;
  s.world.sat_cache_tolerance = tolerance;
  return s;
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
