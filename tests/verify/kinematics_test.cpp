// Blocks that can drop out of their joints (verify/kinematics.h) against geometry one can check
// by hand: a keystone wider at the top between two abutments is wedged; the same one wider at
// the bottom drops straight out; a block between two vertical walls slides down between them; a
// block on the ground cannot move down; on an incline it can once the slope is steeper than the
// angle allowed from the vertical; the voussoirs of an arch and of a barrel vault, whose radial
// joints converge below them, are all wedged.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/assemblies.h"
#include "verify/kinematics.h"

namespace masonry::verify {
namespace {

// A block between two abutments in the (x, z) plane: bottom half-width w0, top half-width w1.
gen::BlockAssembly keystone(double w0, double w1) {
  gen::BlockAssembly a;
  a.blocks.push_back(gen::prism_xz({{-w0, 0}, {w0, 0}, {w1, 1}, {-w1, 1}}, 0, 1));
  a.supports.push_back(gen::prism_xz({{-3, 0}, {-w0, 0}, {-w1, 1}, {-3, 1}}, 0, 1));
  a.supports.push_back(gen::prism_xz({{w0, 0}, {3, 0}, {3, 1}, {w1, 1}}, 0, 1));
  return a;
}

std::vector<DropOut> drops(const gen::BlockAssembly& a, double max_angle = 60.0) {
  const auto I = find_interfaces(a);
  return drop_out_blocks(a, I, max_angle);
}

TEST(DropOut, AKeystoneIsWedgedOnlyWhenWiderAtTheTop) {
  ASSERT_EQ(find_interfaces(keystone(0.5, 0.7)).size(), 2u);
  EXPECT_TRUE(drops(keystone(0.5, 0.7)).empty()) << "wider at the top: wedged";
  const auto inverted = drops(keystone(0.7, 0.5));
  ASSERT_EQ(inverted.size(), 1u);
  EXPECT_EQ(inverted[0].block, 0);
  EXPECT_EQ(inverted[0].joints, 2);
  EXPECT_LT(inverted[0].direction.z(), -0.5);
  // the direction found opens or slides both joints
  for (const auto& f : find_interfaces(keystone(0.7, 0.5))) EXPECT_GE(f.normal.dot(inverted[0].direction), -1e-12);
  const auto walls = drops(keystone(0.5, 0.5));
  ASSERT_EQ(walls.size(), 1u) << "vertical joints: it slides down between them";
  EXPECT_NEAR(walls[0].direction.z(), -1.0, 1e-9);
}

TEST(DropOut, GroundAndInclines) {
  sim::InclineParams p;
  p.angle_deg = 0;
  EXPECT_TRUE(drops(sim::make_incline(p, 0.8)).empty()) << "on the ground";
  // sliding down a slope of θ is a direction 90° − θ from the vertical
  p.angle_deg = 35;
  EXPECT_EQ(drops(sim::make_incline(p, 0.8), 60.0).size(), 1u);
  EXPECT_TRUE(drops(sim::make_incline(p, 0.8), 50.0).empty());
  p.angle_deg = 25;
  EXPECT_TRUE(drops(sim::make_incline(p, 0.8), 60.0).empty());
}

TEST(DropOut, VoussoirsOfArchesAndBarrelsAreWedged) {
  sim::ArchParams arch;
  EXPECT_TRUE(drops(sim::make_arch(arch)).empty());
  arch.thickness = 0.108;
  EXPECT_TRUE(drops(sim::make_arch(arch)).empty());
  EXPECT_TRUE(drops(sim::make_barrel(sim::BarrelParams{})).empty());
  // a block with no interface at all falls
  gen::BlockAssembly lone;
  lone.blocks.push_back(gen::box_block({0, 0, 1}, {1, 1, 2}));
  lone.supports.push_back(gen::box_block({5, 5, 0}, {6, 6, 1}));
  const auto l = drop_out_blocks(lone, {}, 60.0);
  ASSERT_EQ(l.size(), 1u);
  EXPECT_EQ(l[0].joints, 0);
}

}  // namespace
}  // namespace masonry::verify
