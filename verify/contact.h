#pragma once
// Quasi-static contact verdict: rigid blocks joined by compliant, no-tension contacts with
// non-associative Coulomb slip (no dilation), starting from zero stress, loads ramped from zero.
// Unlike the rigid-block LP (rbe.h), which asks whether *some* compressive equilibrium exists
// and so admits locked-in clamping forces that blocks placed on formwork never develop, this
// follows the one load path a built structure takes: gravity switched on in steps, then a load
// grown until the structure turns into a mechanism. In the spirit of compas_cra's penalty
// formulation (Kao et al. 2022), written as convex incremental energy minimisations:
//
//   per load step, for fixed friction bounds Y_k = μ f_n,k:
//   Π(x) = Σ_k [ ½ k_n max(−g_k, 0)² + H(δt_k − s_k; k_t, Y_k) ] − F·x,   H = Huber's function,
//
// x = (translation, rotation) of every block about its centroid (small displacements), g_k the
// opening and δt_k the tangential relative displacement of contact point k, s_k its slip so far.
// Newton with a backtracking line search (Hessian factored by CHOLMOD) minimises Π; an outer
// fixed point (inexact early passes, relaxed when it oscillates) makes the bounds Coulomb's
// (Y_k = μ f_n,k at the solution); the slips are updated when a step converges. A mechanism makes Π unbounded below: the displacements run away past
// `collapse_displacement`. Forces do not depend on the stiffness scale (linear kinematics and a
// positively homogeneous contact law), only displacements do: `compliance` sets what "small"
// means, and the verdict is the same for any stiff enough joint.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "verify/rbe.h"

namespace masonry::verify {

struct ContactOptions {
  /// Joint closure under a stress of ρ g L, over L: the normal stiffness per unit area is
  /// ρ g / compliance (≈ 2e10 Pa/m for stone at the default), so elastic displacements are
  /// about compliance × L.
  double compliance = 1e-6;
  double shear_ratio = 0.5;             ///< k_t / k_n
  /// Imperfect fit: every interface gets a gap drawn uniformly in [0, joint_gap) [m] (seeded by
  /// gap_seed; 0: joints that fit exactly), the same at all its points (a planar joint short of
  /// contact, as between parts printed undersize). Once the exact fit stands under full gravity,
  /// the gaps open in steps and the blocks settle until their joints bear again;
  /// ContactResult::gap_reached is the fraction of joint_gap at which it still stands. (Gaps open
  /// from the start left every contact frictionless in the first passes, with no normal force
  /// yet.) Settlements are proportional to the gap once it dominates the elastic closure (the
  /// 20-voussoir arch at t/R = 0.15: 7.5 × the gap), so one beyond gap_settlement_limit × L
  /// counts as a collapse — where small-displacement kinematics stop meaning anything. On
  /// generated shells the gap that stands scales with `compliance` (a few joint closures at most:
  /// notes/static-verdicts.md, "Joint gaps"), so it needs a compliance measured for the material.
  double joint_gap = 0.0;
  unsigned gap_seed = 1;
  double gap_settlement_limit = 0.05;
  int gravity_steps = 8;                ///< gravity ramp in steps of 1/N (halved down to 1/(32 N) before a failure counts)
  double gravity_sign = 1.0;            ///< −1: gravity reversed (a sanity check: must not stand)
  /// Collapse when a block's displacement exceeds this × compliance × L (a mechanism runs away by
  /// ~1e12 × the elastic scale; an elastic state stays at ~1).
  double collapse_displacement = 1e4;
  double tolerance = 1e-8;              ///< residual force / mean block weight (moments / that × L)
  int max_newton = 100;                 ///< Newton steps per friction-bound pass
  int max_fixed_point = 200;            ///< friction-bound passes per load step
  double friction_tolerance = 1e-6;     ///< bound change / largest bound at which the passes stop
  /// The first passes of a load step use friction bounds this many times Coulomb's (halved per
  /// pass down to 1): bounds taken from the stick pass, where contacts that the consistent state
  /// closes are still open (f_n = 0), made those passes frictionless there and a mechanism of an
  /// intermediate pass read as a collapse (Stairs (b) "fell" at μ = 0.8 and stood at 1.5; with
  /// the continuation it stands down to μ 0.42). Only bounds equal to Coulomb's end a step.
  double friction_continuation = 8.0;
  double max_load_factor = 1e3;         ///< λ search bound ("unbounded" when reached)
  /// Called after each load step: phase ("gravity" / "load"), load parameter tried (fraction of
  /// gravity or λ), outcome ("holds", "runs away", "not converged"), Newton steps so far.
  std::function<void(const char*, double, const char*, int)> progress;
  int max_load_steps = 40;              ///< load steps of the λ search (then λ is a lower bound: "step_budget")
  int bisections = 14;                  ///< collapse load to 2^-bisections relative (increments halved until then)
};

/// One interface's share of the contact state: the forces of its contact points on block a (the
/// interface's `a`; b, or the support, gets the opposite), summed.
struct ContactInterfaceForce {
  Eigen::Vector3d resultant = Eigen::Vector3d::Zero();  ///< on block a [N]
  Eigen::Vector3d centre_of_pressure = Eigen::Vector3d::Zero();  ///< normal-force weighted mean of its points
  double normal_N = 0.0, shear_N = 0.0;  ///< along the interface normal / |in-plane part| of the resultant
  double eccentricity = 0.0;            ///< |centre of pressure − polygon centroid| / sqrt(area)
  int points = 0, open_points = 0, sliding_points = 0;
  bool hinge = false;                   ///< loaded, with some of its points open (the joint opens about a line)
  bool sliding = false;                 ///< loaded, and every loaded point slips at μ f_n (the joint slides as a whole)
};

struct ContactResult {
  /// "stands" (full gravity, converged, small displacements), "collapses" (a mechanism under
  /// self-weight), "not_converged" (the friction fixed point or Newton did not settle)
  std::string status;
  std::string diagnostic;               ///< not_converged: which iteration stopped, with its figures
  bool stands = false;
  double gravity_reached = 0.0;         ///< fraction of gravity at the last converged step
  double gap_reached = 0.0;             ///< fraction of ContactOptions::joint_gap open at the last converged step
  double max_displacement_m = 0.0;      ///< at the last converged state
  double max_displacement_rel = 0.0;    ///< over the characteristic length
  /// Blocks moving most in the failing (or last) step, largest first (up to 8).
  std::vector<int> first_moving;
  // load factor (PointLoad / Horizontal only, when it stands)
  /// "collapse_load" (the smallest failing λ is a mechanism), "not_converged" (it did not
  /// converge: load_factor is a lower bound, see diagnostic), "step_budget" (max_load_steps
  /// spent while λ still grew: a lower bound), "unbounded", "not_run"
  std::string load_status;
  double load_factor = 0.0;             ///< largest λ with a converged equilibrium
  std::vector<int> collapse_blocks;     ///< moving most at the first failing λ
  int contact_points = 0, open_contacts = 0, sliding_contacts = 0;  ///< at the last converged state
  /// Per interface (the order of `interfaces`), at the last converged state under self-weight
  /// (before any load; gravity_reached of it when it collapses; with joint gaps, at the gap
  /// reached): what Bullet's contact forces and the LP's interface forces can be compared with.
  /// Empty when no gravity step converged.
  std::vector<ContactInterfaceForce> forces;
  int newton_iterations = 0, factorizations = 0;
  double solve_s = 0.0;
};

/// The verdict under self-weight (ramped), then (PointLoad / Horizontal) the largest load factor
/// λ reached by growing the load from the settled state: path following with increments that
/// double after a converged step and halve after a failed one, so that the failure that decides
/// is a small increment from an equilibrium.
/// \throws InvalidInput for an assembly the LP would refuse (no blocks, no support contact).
ContactResult solve_contact(const gen::BlockAssembly& a, const std::vector<Interface>& interfaces, LoadPattern pattern,
                            int load_block = -1, const ContactOptions& options = {});

}  // namespace masonry::verify
