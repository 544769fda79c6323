#pragma once
// Static stability verifier: rigid-block equilibrium as a linear programme (Livesley 1978;
// Whiting et al. 2009): compression-only contact forces at interface vertices, Coulomb friction
// (inscribed pyramid), equilibrium of every block under self-weight plus λ times a load
// pattern. Solved by an interior-point method on CHOLMOD (verify/rbe_ipm.h; 19–23x faster than
// CLP's dual simplex at 312–1,125 blocks), with CLP as the fallback when it stalls and as the
// cross-check of the tests. Independent of Bullet.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "generator/core/block.h"

namespace masonry::verify {

/// Contact polygon between block `a` and block `b` (b < 0: support -1-b), in the plane of
/// their coplanar, opposite faces.
struct Interface {
  int a = -1, b = -1;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, from b into a
  Eigen::Vector3d u = Eigen::Vector3d::UnitX(), v = Eigen::Vector3d::UnitY();  // tangent frame
  std::vector<Eigen::Vector3d> polygon;                // convex, counter-clockwise about normal
  double area = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
};

/// Interfaces from the block solids: pairs of coplanar faces with opposite normals (within
/// `tol` x the assembly's characteristic length) whose polygons overlap (convex clipping).
/// Blocks need not be convex (generated blocks have curved caps); their faces must be planar
/// convex polygons, and edge-adjacent faces in one plane are merged first (a generated block's
/// planar side quad, stored as two triangles, is one contact polygon).
/// \throws std::invalid_argument for degenerate, non-planar or non-convex faces.
std::vector<Interface> find_interfaces(const gen::BlockAssembly& a, double tol = 1e-6);

enum class LoadPattern {
  None,        // self-weight only: feasibility
  PointLoad,   // vertical point load at the centroid of `block`, λ x total weight
  Horizontal,  // horizontal body force along +x, λ x each block's weight (quasi-static earthquake)
};

enum class LpSolver {
  InteriorPoint,  // homogeneous self-dual IPM, normal equations by CHOLMOD; CLP when it stalls
  Simplex,        // CLP's dual simplex (a vertex solution: the cross-check)
};

struct RbeOptions {
  LpSolver solver = LpSolver::InteriorPoint;
  int pyramid_sides = 8;            // edges of the friction pyramid, on the Coulomb cone (inscribed)
  double max_load_factor = 1e3;     // bound on λ (reported as "unbounded" when reached)
  double limit_tolerance = 1e-7;    // relative: vertex force ~ 0 (hinge) / friction at its limit
  double gravity_sign = 1.0;        // -1: gravity reversed (a sanity check; see contact.h)
  bool self_weight_feasible = false; // the caller has shown self-weight feasible (LoadPattern::None
                                     // result): the interior point skips that solve for a load factor
};

struct InterfaceForce {
  Eigen::Vector3d resultant = Eigen::Vector3d::Zero();  // on block a [N]
  Eigen::Vector3d centre_of_pressure = Eigen::Vector3d::Zero();
  double normal_N = 0.0;
  double eccentricity = 0.0;        // |centre of pressure - polygon centroid| / sqrt(area)
  bool hinge = false;               // centre of pressure on the interface boundary (opening)
  bool sliding = false;             // resultant shear at the friction limit of the interface
};

struct RbeResult {
  std::string status;               // "feasible", "infeasible", "collapse_load", "unbounded"
  bool feasible = false;            // an equilibrium exists under self-weight
  double load_factor = 0.0;         // max λ (PointLoad / Horizontal)
  double tension_needed = 0.0;      // min Σ tension slack / total weight (0 when feasible; +inf,
                                    // null in reports, when tension alone cannot help: see note)
  std::string note;                 // why there is no figure (e.g. friction 0: shear needed)
  bool forces_valid = true;         // `forces` hold a solution (false: none exists, forces are zero)
  std::vector<InterfaceForce> forces;  // per interface, at the solution
  int hinges = 0, sliding = 0;
  int variables = 0, constraints = 0;
  std::string solver;               // "interior_point", "simplex", or "simplex (interior point stalled)"
  int iterations = 0;               // interior-point iterations over all solves (0: simplex)
  double total_weight_N = 0.0;
  double solve_s = 0.0;
};

/// Max λ for the pattern (None: feasibility, λ = 0). When self-weight alone is infeasible,
/// the result carries the minimal tension (slack form) and status "infeasible".
RbeResult solve_rbe(const gen::BlockAssembly& a, const std::vector<Interface>& interfaces, LoadPattern pattern,
                    int load_block = -1, const RbeOptions& options = {});

}  // namespace masonry::verify
