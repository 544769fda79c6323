#pragma once
// Bullet (double precision) rigid-body world tuned for dry-joint masonry (notes/bullet-module.md).
// No Bullet type appears in this header.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "generator/core/block.h"

namespace masonry::sim {

struct WorldDef {
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};  // [m/s^2]
  double time_step_s = 1.0 / 480.0;          // fixed step (the screening preset's)
  int solver_iterations = 30;                // sequential impulse iterations
  double margin_m = 1e-3;                    // collision margin of hulls (true vertices kept)
  bool friction_anchors = true;              // CF_HAS_FRICTION_ANCHOR: no slow creep
  bool two_friction_directions = true;       // + no velocity-dependent friction direction
  /// With two friction directions: a contact's friction impulse is kept inside the disk μ λ_n
  /// (isotropic Coulomb, as the static verdicts) instead of Bullet's square of half-width μ λ_n,
  /// whose corners carry √2 μ λ_n (sim/world.cpp DiskFrictionSolver). Scene key
  /// simulation.friction_model ("box" | "disk").
  bool disk_friction = true;
  /// Compliant contacts (Bullet's CF_HAS_CONTACT_STIFFNESS_DAMPING): every body gets this
  /// stiffness [N/m] per contact point, so a point between two bodies acts as a spring of k/2
  /// (Bullet combines 1/(1/k0 + 1/k1)) with a viscous damper of 2 ζ sqrt(k m) per dynamic body
  /// (m its mass; static bodies add none). 0: Bullet's rigid contacts (ERP/split impulse), the
  /// default. The spring turns the sequential-impulse problem into a regularised one whose
  /// solution is unique: the load path of an elastic shell instead of the solver's choice among
  /// the many of a rigid, indeterminate one (notes/bullet-module.md).
  double contact_stiffness = 0.0;
  double contact_damping_ratio = 1.0;
  bool sleeping = false;                     // off for verification runs
  double split_impulse_threshold_m = -1e-3;  // penetration depth that triggers split impulse
  double erp2 = 0.2;
  double warmstarting = 0.85;
  double residual_threshold = 1e-7;          // least-squares early exit
  /// Hull-hull pairs reuse their last separating axis while no point of one hull has moved
  /// relative to the other by more than this [m] since the last full separating-axis test
  /// (relative translation + rotation × radius; contacts are still clipped every step;
  /// sim/sat_cache.h). 0: the full test every step.
  double sat_cache_tolerance = 1e-4;
  /// With the cache: a separated pair is confirmed apart by a motion bound instead of projecting
  /// both hulls while the bound is below the gap (sim/sat_cache.h; the same simulation bit for
  /// bit, so a switch for the tests and benchmarks that show it, not a setting; scene key
  /// simulation.sat_bound_apart).
  bool sat_bound_apart = true;
  double sleep_linear = 0.01, sleep_angular = 0.01;  // [m/s], [rad/s] when sleeping is on
};

struct BodyId {
  std::uint32_t index = ~0u;
  bool valid() const { return index != ~0u; }
};

enum class BodyKind { Dynamic, Static, Kinematic };

struct RigidState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // centre of mass [m]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body frame -> world
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
};

class World {
 public:
  explicit World(const WorldDef& def = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// A convex block (its hull with polyhedral features) with exact mass properties of the
  /// polyhedron (origin at the centroid, principal axes). Static and kinematic bodies ignore
  /// the density. \throws std::invalid_argument for a block with volume <= 0.
  BodyId add_block(const gen::Block& block, BodyKind kind, double density_kg_m3, double friction);
  /// The same body (mass properties of `block`) colliding as the union of the convex hulls
  /// of `pieces` (a convex decomposition of a non-convex block; Bullet compound shape).
  BodyId add_block(const gen::Block& block, const std::vector<gen::Block>& pieces, BodyKind kind, double density_kg_m3,
                   double friction);
  /// Dynamic box with half extents [m] and mass [kg] at `centre` (Bullet's own inertia).
  BodyId add_box(const Eigen::Vector3d& half_extents, double mass_kg, const Eigen::Vector3d& centre);
  /// Static ground plane z = height; `friction` is the Coulomb μ against a block of the same μ
  /// (Bullet multiplies the bodies' coefficients: √μ is stored, as for blocks).
  void add_ground(double height = 0.0, double friction = 0.49);
  /// Moves a kinematic body to its initial pose translated by `offset`.
  void set_kinematic_offset(BodyId id, const Eigen::Vector3d& offset);
  /// Takes a body out of the world (formwork removal).
  void remove(BodyId id);
  /// The pair a, b does not collide while both bodies are within `distance_m` of their initial
  /// poses (any point: translation + rotation × bounding radius; INFINITY: never); once either
  /// moves farther, it collides as any other from then on. For blocks that touch in the designed
  /// geometry only along an edge or at a corner (SimSettings::line_contacts).
  void ignore_contacts_until_moved(BodyId a, BodyId b, double distance_m);
  /// Pairs still kept apart by ignore_contacts_until_moved.
  int pairs_kept_apart() const;
  void set_gravity(const Eigen::Vector3d& g);
  /// Linear and angular damping [1/s] of every dynamic body.
  void set_damping(double linear, double angular);
  /// Central force [N] applied during the next step only.
  void apply_force(BodyId id, const Eigen::Vector3d& force);
  /// Sets a dynamic body's mass [kg], its inertia scaled by the same factor (a dead load
  /// spread like the block's own mass). \throws InvalidInput for a static body or mass <= 0.
  void set_mass(BodyId id, double mass_kg);
  /// Advances `steps` fixed steps.
  void step(int steps = 1);
  RigidState state(BodyId id) const;
  double mass(BodyId id) const;
  double kinetic_energy() const;
  double time_s() const;
  int num_bodies() const;
  /// Hull-pair tests of this world so far (sim/sat_cache.h): full separating-axis tests, reuses
  /// of a touching pair's axis, separated pairs confirmed apart along their last separating axis.
  struct SatCacheStats {
    long long full = 0, reused = 0, apart = 0, apart_bounded = 0;  ///< apart_bounded: of `apart`, by the motion bound
  };
  SatCacheStats sat_cache_stats() const;
  /// Hash of all dynamic body states (bitwise), for determinism checks.
  std::uint64_t state_hash() const;

  /// One contact point of the last step, as Bullet's solver left it (diagnosis: which joints
  /// slide, how the normal force spreads). Forces are the step's impulses over the time step.
  struct Contact {
    BodyId a, b;                            ///< invalid: a body not added by add_block (the ground)
    Eigen::Vector3d point_on_b = Eigen::Vector3d::Zero();  ///< [m], world
    Eigen::Vector3d normal_on_b = Eigen::Vector3d::Zero(); ///< unit, from b toward a
    double distance_m = 0.0;                ///< < 0: penetration
    double normal_N = 0.0;                  ///< on a along normal_on_b
    Eigen::Vector3d friction_N = Eigen::Vector3d::Zero();  ///< on a, tangential (both rows)
    double friction_coefficient = 0.0;      ///< the pair's combined μ
  };
  /// Every contact point of every manifold (pairs whose bodies touch or nearly touch).
  std::vector<Contact> contacts() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// True when Bullet was built with double-precision btScalar.
bool bullet_uses_double_precision();

}  // namespace masonry::sim
