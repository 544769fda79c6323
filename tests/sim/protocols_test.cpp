// Bullet stability module against physical laws (notes/bullet-module.md anchors). Tolerances:
// - incline: Coulomb sliding at tan θ = μ; tested 2° on either side (the band);
// - tipping: a b/h = 0.25 block under a horizontal acceleration ramp tips at λ = b/h; 10 %
//   (contact margins and the displacement-based detection delay it slightly);
// - harmonic stack: (L/2) H_n limit; 0.97 stands, 1.03 falls;
// - 20-voussoir arch: limit analysis t/R = 0.1075; 0.15 stands and 0.08 collapses;
// - barrel vault (t/R = 0.25, staggered rings): max displacement < 0.1 % of the span.
#include <gtest/gtest.h>

#include <cmath>

#include "generator/core/block.h"
#include "sim/protocols.h"

namespace masonry::sim {
namespace {

TEST(MassProperties, BoxIsExact) {
  const gen::Block b = gen::box_block({0, 0, 0}, {2, 3, 4});
  const gen::MassProperties mp = gen::mass_properties(b);
  EXPECT_NEAR(mp.volume, 24.0, 1e-12);
  EXPECT_LT((mp.centroid - Eigen::Vector3d(1, 1.5, 2)).norm(), 1e-12);
  EXPECT_NEAR(mp.inertia(0, 0), 24.0 * (9 + 16) / 12.0, 1e-10);
  EXPECT_NEAR(mp.inertia(1, 1), 24.0 * (4 + 16) / 12.0, 1e-10);
  EXPECT_NEAR(mp.inertia(2, 2), 24.0 * (4 + 9) / 12.0, 1e-10);
  EXPECT_NEAR(mp.inertia(0, 1), 0.0, 1e-10);
  EXPECT_TRUE(gen::is_convex(b));
}

// Line contacts: in an n × n grid of unit boxes, face neighbours share four vertices (a face),
// diagonal neighbours two (the vertical edge where four boxes meet): (n − 1)² such vertices, two
// diagonal pairs each. A box on one corner of another (one shared point) is a pair; one 1e-3
// apart is none. (A test on shared vertices: two blocks meeting along a face without sharing
// its corners, a T-junction, would count as a line; a pattern's joints share both ends.)
TEST(LineContacts, DiagonalNeighboursOfAGridTouchAlongALine) {
  for (const int n : {2, 3, 4}) {
    gen::BlockAssembly a;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) a.blocks.push_back(gen::box_block({double(i), double(j), 0}, {i + 1.0, j + 1.0, 0.5}));
    const auto pairs = line_contact_pairs(a);
    EXPECT_EQ(pairs.size(), size_t(2 * (n - 1) * (n - 1))) << n;
    for (const auto& [p, q] : pairs) {
      const int di = std::abs(p / n - q / n), dj = std::abs(p % n - q % n);
      EXPECT_TRUE(di == 1 && dj == 1) << "diagonal: " << p << " " << q;
      EXPECT_LT(p, q);
    }
  }
  gen::BlockAssembly c;
  c.blocks.push_back(gen::box_block({0, 0, 0}, {1, 1, 1}));
  c.blocks.push_back(gen::box_block({1, 1, 1}, {2, 2, 2}));        // corner to corner
  c.blocks.push_back(gen::box_block({1.001, -1, 0}, {2, 0, 1}));   // 1e-3 away from block 0
  const auto pairs = line_contact_pairs(c);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0], std::make_pair(0, 1));
}

TEST(MassProperties, ArchVoussoirsSumToRingVolume) {
  ArchParams p;
  p.extrados_samples = 64;
  const Assembly a = make_arch(p);
  double v = 0;
  for (const auto& b : a.blocks) {
    const auto mp = gen::mass_properties(b);
    EXPECT_GT(mp.volume, 0.0);
    EXPECT_TRUE(gen::is_convex(b, 1e-9));
    v += mp.volume;
  }
  // half annulus π/2 (Re² - Ri²) depth, with chord intrados adding a sliver per voussoir
  const double ri = p.radius - p.thickness / 2, re = p.radius + p.thickness / 2;
  const double ring = M_PI / 2 * (re * re - ri * ri) * p.depth;
  const double sliver = p.blocks * 0.5 * ri * ri * (M_PI / p.blocks - std::sin(M_PI / p.blocks)) * p.depth;
  EXPECT_NEAR(v, ring + sliver, 1e-4 * ring);
}

class InclineTest : public ::testing::TestWithParam<double> {};

TEST_P(InclineTest, SlidesAboveFrictionAngleOnly) {
  const double mu = 0.6, theta_c = std::atan(mu) * 180 / M_PI;  // 30.96°
  const double offset = GetParam();
  InclineParams p;
  p.angle_deg = theta_c + offset;
  // reference preset: at 240 Hz with two friction rows a block at θc + 2° (μ = 0.6) stayed
  // stuck (measured; notes/bullet-module.md), at 1000 Hz it slides as it should
  const StabilityReport r = run_formwork_removal(make_incline(p, mu), preset("reference"));
  if (offset < 0) EXPECT_TRUE(r.stable) << "θ = " << p.angle_deg << ": moved " << r.max_displacement;
  else EXPECT_FALSE(r.stable) << "θ = " << p.angle_deg;
}
INSTANTIATE_TEST_SUITE_P(TwoDegrees, InclineTest, ::testing::Values(-2.0, 2.0));

// Coulomb's law does not know the direction of the slope: with the disk friction model the block
// slides 2° above atan μ and stays 2° below it whatever the slope's azimuth. Bullet's square
// (the box model) carries up to √2 μ λ_n off its axes: at an azimuth of 45° the slope direction
// lies 40° off its first friction axis (btPlaneSpace1 of the normal), where the square holds
// μ / cos 40° = 1.31 μ, so the block stays put at θc + 2° — the control.
TEST(InclineFriction, DiskFrictionSlidesAtTheFrictionAngleInEveryDirection) {
  const double mu = 0.6, theta_c = std::atan(mu) * 180 / M_PI;
  for (double azimuth : {0.0, 20.0, 45.0, 70.0, 135.0}) {
    for (double offset : {-2.0, 2.0}) {
      InclineParams p;
      p.angle_deg = theta_c + offset;
      p.azimuth_deg = azimuth;
      SimSettings s = preset("reference");
      s.world.disk_friction = true;  // the default
      const StabilityReport r = run_formwork_removal(make_incline(p, mu), s);
      EXPECT_EQ(r.stable, offset < 0) << "disk, azimuth " << azimuth << "°, θ = " << p.angle_deg << "°: moved " << r.max_displacement;
    }
  }
  InclineParams p;
  p.angle_deg = theta_c + 2.0;
  p.azimuth_deg = 45.0;
  SimSettings box_settings = preset("reference");
  box_settings.world.disk_friction = false;
  const StabilityReport box = run_formwork_removal(make_incline(p, mu), box_settings);
  EXPECT_TRUE(box.stable) << "box friction at 45°: moved " << box.max_displacement;
}

TEST(Tilt, TallBlockTipsAtWidthOverHeight) {
  InclineParams p;
  p.angle_deg = 0;
  p.width = 0.1;
  p.height = 0.4;
  const TiltReport r = run_tilt(make_incline(p, 0.8), preset("screening"));
  ASSERT_TRUE(r.release.stable);
  EXPECT_TRUE(r.collapsed);
  EXPECT_NEAR(r.critical_tilt_factor, 0.25, 0.025);
}

TEST(Stack, HarmonicLimit) {
  StackParams p;
  p.overhang_fraction = 0.97;
  EXPECT_TRUE(run_formwork_removal(make_stack(p), preset("screening")).stable);
  p.overhang_fraction = 1.03;
  EXPECT_FALSE(run_formwork_removal(make_stack(p), preset("screening")).stable);
}

TEST(Arch, StandsThickCollapsesThin) {
  ArchParams p;
  p.thickness = 0.15;
  const StabilityReport thick = run_formwork_removal(make_arch(p), preset("screening"));
  EXPECT_TRUE(thick.stable) << thick.max_displacement;
  EXPECT_LT(thick.max_displacement, 0.005);
  p.thickness = 0.08;
  const StabilityReport thin = run_formwork_removal(make_arch(p), preset("screening"));
  EXPECT_FALSE(thin.stable);
  EXPECT_GT(thin.time_to_failure_s, 0.0);
}

TEST(Barrel, ThickVaultStands) {
  const StabilityReport r = run_formwork_removal(make_barrel({}), preset("screening"));
  EXPECT_TRUE(r.stable);
  EXPECT_LT(r.max_displacement, 1e-3);
}

TEST(PointLoad, ArchCollapsesUnderAFiniteLoad) {
  ArchParams p;
  p.thickness = 0.15;
  SimSettings s = preset("screening");
  s.load_rate = 0.2;
  const LoadReport r = run_point_load(make_arch(p), s);
  ASSERT_TRUE(r.release.stable);
  EXPECT_TRUE(r.collapsed);
  EXPECT_GT(r.collapse_load_factor, 0.0);
  EXPECT_LT(r.collapse_load_factor, s.max_load_factor);
}

TEST(Determinism, SameInputSameHash) {
  ArchParams p;
  p.blocks = 8;
  const Assembly a = make_arch(p);
  EXPECT_EQ(run_formwork_removal(a, preset("screening")).state_hash,
            run_formwork_removal(a, preset("screening")).state_hash);
}

// The start-overlap check sweeps bounding boxes instead of testing all n² pairs: on a 2,050-block
// barrel a copy of any block moved by a fifth of its size into its neighbours is found and named,
// whichever block it is (first, middle, last, next to an abutment), and the barrel itself passes.
TEST(BadInput, StartOverlapFoundAnywhereInALargeAssembly) {
  BarrelParams p;
  p.blocks = 20;
  p.rings = 100;
  p.ring_depth = 0.25;
  p.thickness = 0.2;
  const Assembly a = make_barrel(p);
  ASSERT_EQ(a.blocks.size(), 2050u);
  SimSettings s = preset("screening");
  s.gravity_ramp_s = 0.01;  // a few steps: the check runs before the first
  s.settle_s = 0.0;
  s.settle_rest_window_s = 0.0;
  EXPECT_NO_THROW(run_formwork_removal(a, s));
  for (size_t k : {size_t(0), size_t(19), size_t(1024), size_t(2049)}) {
    Assembly bad = a;
    gen::Block copy = a.blocks[k];
    const Eigen::RowVector3d size = copy.vertices.colwise().maxCoeff() - copy.vertices.colwise().minCoeff();
    copy.vertices.rowwise() += 0.2 * size;
    bad.blocks.push_back(copy);
    try {
      run_formwork_removal(bad, s);
      ADD_FAILURE() << "copy of block " << k << " not found";
    } catch (const std::invalid_argument& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("overlaps"), std::string::npos) << m;
      EXPECT_NE(m.find("block 2050"), std::string::npos) << "the copy is named: " << m;
    }
  }
}

TEST(BadInput, Rejected) {
  ArchParams p;
  Assembly a = make_arch(p);
  SimSettings s = preset("screening");
  s.world.time_step_s = 0;
  EXPECT_THROW(run_formwork_removal(a, s), std::invalid_argument);
  s = preset("screening");
  Assembly no_support = a;
  no_support.supports.clear();
  EXPECT_THROW(run_formwork_removal(no_support, s), std::invalid_argument);
  Assembly overlap = a;
  overlap.blocks.push_back(overlap.blocks[3]);
  overlap.blocks.back().vertices.col(0).array() += 0.05;
  overlap.blocks.back().vertices.col(2).array() -= 0.05;
  EXPECT_THROW(run_formwork_removal(overlap, s), std::invalid_argument);
  Assembly inverted = a;
  for (auto& f : inverted.blocks[0].faces) std::reverse(f.begin(), f.end());
  EXPECT_THROW(run_formwork_removal(inverted, s), std::invalid_argument);
  Assembly sticky = a;
  sticky.friction = -0.1;
  EXPECT_THROW(run_formwork_removal(sticky, s), std::invalid_argument);
  EXPECT_THROW(preset("fast"), std::invalid_argument);
}

}  // namespace
}  // namespace masonry::sim
