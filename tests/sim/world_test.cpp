// Bullet world foundation: double precision, free fall against the analytic law, rest on ground,
// determinism, contact forces against statics.
#include <gtest/gtest.h>

#include <cmath>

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

TEST(World, ContactForcesOfABlockOnASlopeBalanceItsWeight) {
  // A 0.2 m cube on a slab, gravity tilted by 20° (a slope below the friction angle of μ 0.8,
  // 38.7°): at rest the contact points carry the weight, m g cos θ normal and m g sin θ as
  // friction, every point inside its disk μ λ_n.
  const double theta = 20 * M_PI / 180, mu = 0.8;
  WorldDef def;
  def.gravity = 9.81 * Eigen::Vector3d(std::sin(theta), 0, -std::cos(theta));
  World w(def);
  const BodyId slab = w.add_block(gen::box_block({-1, -1, -0.1}, {1, 1, 0}), BodyKind::Static, 2000, mu);
  const BodyId cube = w.add_block(gen::box_block({-0.1, -0.1, 0}, {0.1, 0.1, 0.2}), BodyKind::Dynamic, 2000, mu);
  w.step(480);
  const double mg = w.mass(cube) * 9.81;
  ASSERT_NEAR(w.mass(cube), 16.0, 1e-9);
  EXPECT_LT(w.state(cube).linear_velocity.norm(), 1e-6) << "the cube sticks";
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  double normal = 0, friction_along_slope = 0;
  int points = 0;
  for (const World::Contact& c : w.contacts()) {
    const bool cube_is_a = c.a.index == cube.index;
    ASSERT_TRUE((cube_is_a && c.b.index == slab.index) || (c.a.index == slab.index && c.b.index == cube.index));
    const double sign = cube_is_a ? 1 : -1;  // the forces are on a
    total += sign * (c.normal_N * c.normal_on_b + c.friction_N);
    normal += c.normal_N;
    friction_along_slope += sign * c.friction_N.x();
    EXPECT_NEAR(c.friction_N.dot(c.normal_on_b), 0, 1e-9 * mg);
    EXPECT_LE(c.friction_N.norm(), mu * c.normal_N * (1 + 1e-9) + 1e-12);
    EXPECT_NEAR(c.friction_coefficient, mu, 1e-12);
    ++points;
  }
  EXPECT_GE(points, 3);
  EXPECT_NEAR(normal, mg * std::cos(theta), 1e-3 * mg);
  EXPECT_NEAR(friction_along_slope, -mg * std::sin(theta), 1e-3 * mg);
  EXPECT_NEAR((total + w.mass(cube) * def.gravity).norm(), 0, 1e-3 * mg) << "contact forces balance the weight";
}

TEST(World, CompliantContactsCompressLikeSpringsInSeries) {
  // WorldDef::contact_stiffness k per body: a contact point between two bodies is a spring of
  // k/2 (Bullet combines stiffnesses in series). A cube resting on a slab under gravity: the
  // points carry m g in all, and each overlaps by its force over k/2 (Hooke), for two
  // stiffnesses a decade apart. (At 2e7 N/m the ratio is 3.8 % off, the same at 200 solver
  // iterations: the residual vibration, ~3e-5 m/s, moves the cube by 2 % of its overlap per
  // step between the contact query and the solve.)
  for (const double k : {2e5, 2e6}) {
    WorldDef def;
    def.contact_stiffness = k;
    World w(def);
    const BodyId slab = w.add_block(gen::box_block({-1, -1, -0.1}, {1, 1, 0}), BodyKind::Static, 2000, 0.8);
    const BodyId cube = w.add_block(gen::box_block({-0.1, -0.1, 0}, {0.1, 0.1, 0.2}), BodyKind::Dynamic, 2000, 0.8);
    w.step(960);
    const double mg = w.mass(cube) * 9.81;
    double normal = 0, overlap = 0;
    int points = 0;
    for (const World::Contact& c : w.contacts()) {
      ASSERT_TRUE(c.a.index == cube.index || c.b.index == cube.index);
      (void)slab;
      normal += c.normal_N;
      overlap -= c.distance_m;
      ++points;
    }
    EXPECT_GE(points, 3);
    EXPECT_NEAR(normal, mg, 1e-3 * mg) << "k " << k;
    EXPECT_NEAR(normal / overlap, k / 2, 0.01 * k / 2) << "k " << k << ": Hooke, Σ forces over Σ overlaps";
    // at rest: velocity small against the spring's own scale ω δ (ω = sqrt(k_total / m))
    const double omega = std::sqrt(points * k / 2 / w.mass(cube)), delta = mg / points / (k / 2);
    EXPECT_LT(w.state(cube).linear_velocity.norm(), 0.01 * omega * delta) << "k " << k << ": the cube rests";
    // the cube sank by about the mean overlap (its initial face was on the slab's)
    EXPECT_NEAR(0.1 - w.state(cube).position.z(), mg / points / (k / 2), 0.05 * mg / points / (k / 2)) << "k " << k;
  }
  WorldDef bad;
  bad.contact_stiffness = -1.0;
  EXPECT_THROW(World{bad}, std::invalid_argument);
}

// A pair kept apart passes through each other until one has moved by the distance given, then
// collides like any other: a box dropped onto a box it ignores falls through its top face and
// is stopped (pushed back out) once it has fallen the distance; one ignored for good falls onto
// the ground beneath.
TEST(World, APairKeptApartCollidesOnceEitherBodyHasMoved) {
  for (const double keep : {0.1, double(INFINITY)}) {
    WorldDef def;
    def.time_step_s = 1.0 / 1000.0;
    World w(def);
    w.add_ground(0.0);
    const BodyId lower = w.add_box({0.5, 0.5, 0.5}, 100.0, {0, 0, 0.5});
    const BodyId upper = w.add_box({0.2, 0.2, 0.2}, 1.0, {0, 0, 1.2});  // resting on the lower one
    w.ignore_contacts_until_moved(lower, upper, keep);
    EXPECT_EQ(w.pairs_kept_apart(), 1);
    double lowest = INFINITY;
    for (int k = 0; k < 2000; ++k) {
      w.step();
      lowest = std::min(lowest, w.state(upper).position.z());
    }
    if (std::isfinite(keep)) {
      EXPECT_EQ(w.pairs_kept_apart(), 0) << "released once it had moved";
      EXPECT_LT(lowest, 1.2 - 0.9 * keep) << "it fell into the lower box first";
      EXPECT_GT(lowest, 1.2 - 2 * keep) << "and was stopped there";
      EXPECT_GT(w.state(upper).position.z(), 1.2 - keep) << "pushed back out onto its top";
    } else {
      EXPECT_EQ(w.pairs_kept_apart(), 1);
      EXPECT_NEAR(w.state(upper).position.z(), 0.2, 0.01) << "through the lower box onto the ground";
    }
  }
  World w;
  const BodyId a = w.add_box({0.1, 0.1, 0.1}, 1.0, {0, 0, 0});
  EXPECT_THROW(w.ignore_contacts_until_moved(a, a, 1.0), std::invalid_argument);
  EXPECT_THROW(w.ignore_contacts_until_moved(a, BodyId{7}, 1.0), std::out_of_range);  // as every World call on an unknown body
}

}  // namespace
}  // namespace masonry::sim
