#pragma once
// Bullet (double precision) rigid-body world. No Bullet type appears in this header.
// This is the foundation of the stability module (issue: Bullet stability module); for now it
// offers boxes and a static ground, enough to validate the integrator settings.
#include <Eigen/Core>
#include <cstdint>
#include <memory>

namespace masonry::sim {

struct WorldDef {
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};  // [m/s^2]
  double time_step_s = 1.0 / 240.0;
  int solver_iterations = 50;
  double friction = 0.7;
};

struct BodyId {
  std::uint32_t index = ~0u;
};

struct RigidState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // centre of mass [m]
  Eigen::Vector4d orientation{0, 0, 0, 1};              // quaternion (x, y, z, w)
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();
};

class World {
 public:
  explicit World(const WorldDef& def = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Dynamic box with half extents [m] and mass [kg] at `centre`.
  BodyId add_box(const Eigen::Vector3d& half_extents, double mass_kg, const Eigen::Vector3d& centre);
  /// Static ground plane z = height.
  void add_ground(double height = 0.0);
  /// Advances `steps` fixed steps.
  void step(int steps = 1);
  RigidState state(BodyId id) const;
  double time_s() const;
  /// Hash of all body states (bitwise), for determinism checks.
  std::uint64_t state_hash() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// True when Bullet was built with double-precision btScalar.
bool bullet_uses_double_precision();

}  // namespace masonry::sim
