// Bullet world foundation: double precision, free fall against the analytic law, rest on ground,
// determinism.
#include <gtest/gtest.h>

#include "sim/world.h"

namespace masonry::sim {
namespace {

TEST(World, DoublePrecision) { EXPECT_TRUE(bullet_uses_double_precision()); }

TEST(World, FreeFallFollowsHalfGTSquared) {
  WorldDef def;
  def.time_step_s = 1.0 / 1000.0;
  World w(def);
  const BodyId b = w.add_box({0.1, 0.1, 0.1}, 1.0, {0, 0, 10});
  w.step(500);
  const double t = w.time_s();
  // semi-implicit Euler: z = z0 - g dt^2 n(n+1)/2, i.e. 0.5 g t^2 plus O(dt) g t / 2
  const double exact = 10.0 - 0.5 * 9.81 * t * t;
  EXPECT_NEAR(w.state(b).position.z(), exact, 9.81 * t * def.time_step_s);
  EXPECT_NEAR(w.state(b).linear_velocity.z(), -9.81 * t, 1e-9);
}

TEST(World, BoxRestsOnGround) {
  World w;
  w.add_ground(0.0);
  const BodyId b = w.add_box({0.5, 0.5, 0.25}, 10.0, {0, 0, 0.25});
  w.step(480);
  EXPECT_NEAR(w.state(b).position.z(), 0.25, 5e-3);
  EXPECT_LT(w.state(b).linear_velocity.norm(), 1e-2);
}

TEST(World, Deterministic) {
  auto run = [] {
    World w;
    w.add_ground();
    for (int i = 0; i < 5; ++i) w.add_box({0.2, 0.2, 0.2}, 1.0, {0.05 * i, 0.0, 0.2 + 0.41 * i});
    w.step(300);
    return w.state_hash();
  };
  EXPECT_EQ(run(), run());
}

}  // namespace
}  // namespace masonry::sim
