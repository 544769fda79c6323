// Bullet's point-load collapse factor of the 20-voussoir arch (t/R = 0.15, load near the
// haunch) against the rigid-block LP (limit analysis, exact for a hinging arch with μ = 0.8).
// One Bullet run is no measurement: over load rates 0.02 ... 0.07 W/s the screening preset
// scatters from -33 % to +4 % of the LP (creep: slower ramps collapse earlier; notes/bullet-module.md).
// So the test compares the median over the rates, for both narrow phases (the full separating-axis
// test every step, and the cached axis of sim/sat_cache.h, the default).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "sim/assemblies.h"
#include "sim/protocols.h"
#include "verify/rbe.h"

namespace masonry::verify {
namespace {

TEST(BulletAgainstLp, ArchPointLoadMedianOverLoadRatesWithEitherNarrowPhase) {
  sim::ArchParams p;
  p.thickness = 0.15;
  const auto a = sim::make_arch(p);
  RbeOptions fine;
  fine.pyramid_sides = 64;
  const RbeResult lp = solve_rbe(a, find_interfaces(a), LoadPattern::PointLoad, -1, fine);
  ASSERT_EQ(lp.status, "collapse_load");
  std::vector<double> medians;
  for (double tol : {0.0, sim::WorldDef{}.sat_cache_tolerance}) {
    std::vector<double> rel;
    for (double rate : {0.02, 0.03, 0.04, 0.05, 0.06, 0.07}) {
      sim::SimSettings s = sim::preset("screening");
      s.load_rate = rate;
      s.world.sat_cache_tolerance = tol;
      const sim::LoadReport r = sim::run_point_load(a, s);
      ASSERT_TRUE(r.release.stable);
      ASSERT_TRUE(r.collapsed);
      rel.push_back(r.collapse_load_factor / lp.load_factor - 1.0);
    }
    std::sort(rel.begin(), rel.end());
    const double median = 0.5 * (rel[2] + rel[3]);
    std::printf("SAT cache tolerance %g: Bullet / LP - 1 from %.3f to %.3f, median %.3f (LP %.4f)\n", tol, rel.front(),
                rel.back(), median, lp.load_factor);
    EXPECT_GT(rel.front(), -0.4);
    EXPECT_LT(rel.back(), 0.1) << "Bullet carries more than the limit analysis allows";
    EXPECT_GT(median, -0.25);
    medians.push_back(median);
  }
  EXPECT_NEAR(medians[0], medians[1], 0.1) << "the cache moves the collapse load beyond the scatter";
}

}  // namespace
}  // namespace masonry::verify
