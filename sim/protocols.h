#pragma once
// Stability protocols (pure functions of assembly and settings): formwork removal, point-load
// ramp, tilt (horizontal acceleration) ramp, with an optional recorded sequence.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sim/assemblies.h"
#include "sim/world.h"

namespace masonry::sim {

struct SimSettings {
  std::string preset = "screening";
  WorldDef world;                          // time step, iterations, margins, friction rows, ...
  double gravity_ramp_s = 2.0;             // gravity 0 -> g (smoothstep) with blocks on formwork
  double ramp_damping = 5.0;               // Bullet's linear and angular damping d during the ramp only:
                                           // velocities × (1 − d)^dt per step, d clamped to [0, 1] by
                                           // Bullet, so 5 zeroes every velocity at every step (a
                                           // sequence of velocity solves from rest; notes/bullet-module.md)
  double formwork_strike = 0.02;           // formwork moved away by this x L ...
  double formwork_lower_s = 0.0;           // ... over this time (0: removed instantly, the default:
                                           // a slow strike let arches follow the wedges, see notes)
  double settle_s = 6.0;                   // after removal (>= 30 sqrt(L/g) for verification), at most:
  double settle_rest_window_s = 1.0;       // the settle ends early once the envelope of the largest
                                           // displacement over this window grew by less than 2 % of the
                                           // collapse displacement over the window before (at rest or
                                           // rocking in place; 0: always settle_s). Creep below that rate
                                           // adds at most 2 % x settle_s / window of the threshold.
  bool quasi_static_release = true;        // default: formwork taken away before the gravity ramp,
                                           // the slow damped ramp is the release (an infinitely slow
                                           // strike; notes/bullet-module.md recipe). false: blocks settle on
                                           // the formwork wedges, which are then struck (a dynamic
                                           // release: +6 ... +10 % on the arch's critical thickness)
  double collapse_displacement = 0.01;     // a block moving more than this x L = collapse
  bool verdict_after_ramp = false;         // true: displacements of the verdict measured from the
                                           // loaded state (end of the gravity ramp), so the
                                           // settlement of a many-joint shell under its weight is
                                           // reported (ramp_settlement) but not taken for motion;
                                           // a settlement above max_ramp_settlement x L is a collapse
  double max_ramp_settlement = 0.05;
  double load_rate = 0.05;                 // point load: fraction of the weight per second
  double max_load_factor = 3.0;
  double tilt_rate = 0.02;                 // tilt: λ = a/g per second
  double max_tilt = 2.0;
  double sample_rate_hz = 30.0;            // recorded sequence
  double aftermath_s = 2.0;                // recorded runs only: after the collapse criterion the
                                           // sequence goes on (loads held) until every block rests
                                           // or is 3 L away, or this time is up, so the recording
                                           // shows the collapse; every verdict is taken before it
  /// Compliant contacts: per-body contact stiffness k = contact_stiffness × ρ g L² [N/m]
  /// (dimensionless; 0: rigid contacts, the default), damping ratio contact_damping_ratio
  /// (WorldDef::contact_stiffness). Scene keys simulation.contact_stiffness, .contact_damping.
  double contact_stiffness = 0.0;
  double contact_damping_ratio = 1.0;
  /// false: blocks that touch in the designed geometry only along an edge or at a corner
  /// (line_contact_pairs: diagonal neighbours at a vertex of four blocks, whose joint axes meet)
  /// do not push on each other until one of them has moved by collapse_displacement × L; the
  /// static verdicts have no interface there (zero area), Bullet's hulls meet along that line
  /// and can carry thrust through it. true (default): Bullet's own contacts. Scene key
  /// simulation.line_contacts.
  bool line_contacts = true;
  double convex_tolerance = 0.5;           // blocks are simulated as their convex hulls; blocks whose
                                           // concavity (max depth of a vertex outside a face plane
                                           // over the block size) exceeds this are rejected. Shell
                                           // blocks are concave only on the intrados/extrados
                                           // (curvature); their planar joints keep the hulls of
                                           // neighbours apart, so the hull changes no contact
  /// Called about once per simulated second with the protocol's stage ("gravity ramp",
  /// "settle", "point load", "tilt", "aftermath"), the simulated time [s] of the normalised world
  /// (characteristic length 1 m: the units of the durations and rates above, not model time), the
  /// load or tilt factor applied now and the largest block displacement over the characteristic
  /// length (progress lines on stderr); may be empty.
  std::function<void(const char* stage, double simulated_s, double factor, double max_displacement)> progress;
  /// Called at the sample rate (recorded or not) after the step, for diagnosis: the world (in
  /// the simulation's scale: lengths × scale, forces × scale³), the bodies of the assembly's
  /// blocks and supports (same order as the assembly), the stage and the model time [s].
  struct Observation {
    const World& world;
    const std::vector<BodyId>& blocks;
    const std::vector<BodyId>& supports;
    double scale;
    const char* stage;
    double model_time_s;
  };
  std::function<void(const Observation&)> observer;
};

/// "screening" (480 Hz, 30 iterations, 2 s ramp; the cheapest setting inside both arch goals,
/// benchmarks/results/2core-x86_64/arch_solver_study) or "reference" (1000 Hz, 20 iterations,
/// 6 s ramp with damping, 10 s settle; notes/bullet-module.md's +1.1 % recipe).
/// \throws std::invalid_argument for another name.
SimSettings preset(const std::string& name);
/// Checks settings (time step > 0, iterations >= 1, friction >= 0, ...). \throws std::invalid_argument.
void validate(const SimSettings& s);

struct Frame {
  double time_s = 0.0;                      // model time [s]
  std::vector<Eigen::Vector3d> position;    // per block: centroid
  std::vector<Eigen::Quaterniond> rotation; // per block: rotation from the initial pose
  double load_N = 0.0;                      // point load on the recording's load block [N]
};

struct Recording {
  std::vector<Frame> frames;
  std::vector<Eigen::Vector3d> initial_centroid;
  int load_block = -1;                      // block (of the assembly) under the point load, -1: none
  int collapse_frame = -1;                  // first frame of the aftermath (after the collapse criterion), -1: none
  double weight_N = 0.0;                    // total weight of the dynamic blocks
};

struct StabilityReport {
  bool stable = false;
  double max_displacement = 0.0;     // max centroid displacement over the span
  double ramp_settlement = 0.0;      // max displacement during the gravity ramp, over the span
  double mean_displacement = 0.0;    // mean over blocks, over the span
  double max_rotation_deg = 0.0;
  double residual_kinetic_energy_J = 0.0;
  int blocks_fallen = 0;             // displaced by more than the characteristic length
  double time_to_failure_s = -1.0;   // model time after the release when collapse was detected
  double simulated_s = 0.0;          // model time simulated
  double wall_s = 0.0;
  double scale = 1.0;                // simulation scale s (lengths x s); times reported unscaled
  std::uint64_t state_hash = 0;
  World::SatCacheStats sat_tests;    // hull-pair narrow phase of the run (sim/sat_cache.h)
  int blocks = 0;
  double total_weight_N = 0.0;
};

struct LoadReport {
  StabilityReport release;           // the formwork removal before loading
  int block = -1;
  double collapse_load_factor = 0.0; // load at collapse / total weight (0 when it did not stand)
  bool collapsed = false;            // false: the cap max_load_factor was reached
  double collapse_load_N = 0.0;
  double wall_s = 0.0;
};

struct TiltReport {
  StabilityReport release;
  double critical_tilt_factor = 0.0; // λ = a/g at collapse
  bool collapsed = false;
  double wall_s = 0.0;
};

/// Block pairs that touch in the designed geometry only along an edge or at a corner: they share
/// one or two vertices (within `tolerance` × the characteristic length) and no face (three
/// vertices or more, not on one line). Pairs (i, j), i < j, sorted.
std::vector<std::pair<int, int>> line_contact_pairs(const gen::BlockAssembly& a, double tolerance = 1e-7);

/// Clean start (issue 18): the blocks placed on supports and formwork as every protocol places
/// them (the formwork removed first under the quasi-static release, as release() does), gravity
/// off, `steps` steps of the world: the largest block displacement [m]. Any motion is the
/// collision shapes' own doing (overlapping hulls or pieces pushing apart).
double startup_push(const Assembly& a, const SimSettings& s, int steps = 1);

/// Blocks placed exactly on supports and formwork, gravity ramped, formwork struck and removed,
/// settle; verdict by displacement. \throws std::invalid_argument for bad input (no supports,
/// degenerate or overlapping blocks).
StabilityReport run_formwork_removal(const Assembly& a, const SimSettings& s, Recording* rec = nullptr);
/// After the release, a vertical point load at the centroid of `block` (-1: the assembly's
/// load block) grows at load_rate x weight per second until a block moves by
/// collapse_displacement x L.
LoadReport run_point_load(const Assembly& a, const SimSettings& s, int block = -1, Recording* rec = nullptr);
/// After the release, a horizontal acceleration λ g along +x grows at tilt_rate per second.
TiltReport run_tilt(const Assembly& a, const SimSettings& s, Recording* rec = nullptr);

}  // namespace masonry::sim
