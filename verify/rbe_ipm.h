#pragma once
// Private to verify/ (used by rbe.cpp and the tests): a homogeneous self-dual interior-point
// method (Xu, Hung & Ye 1996; Mehrotra's predictor-corrector; the form of Andersen & Andersen's
// MOSEK LP optimiser) for the rigid-block LP, with the normal equations A Θ Aᵀ factored by CHOLMOD.
//
// Why not CLP alone: the pyramid LP is highly degenerate (8 generators per interface vertex,
// ~195,000 columns for 1,125 blocks) and CLP's dual simplex spends 25 s on its self-weight LP
// and 36 s on the 312-block point-load LP; CLP's barrier was no faster here. The IPM's cost is its normal equations, which the LP's structure makes
// small: every column is a force along a direction g at one contact point shared by block a and
// block b, so A's column is J_p g with J_p = [I; [r_a]×] on a's six rows and −[I; [r_b]×] on b's,
// and A Θ Aᵀ = Σ_p J_p S_p J_pᵀ with S_p = Σ_j θ_j g_j g_jᵀ (3 × 3) per point. CHOLMOD factors
// C Cᵀ with C = [J_p S_p^½] (three columns per point instead of nine) — its factorisation of
// A Aᵀ for LP, pattern analysed once. Dense explicit columns (the horizontal load pattern's λ,
// which touches every block) stay out of the factor and enter by Sherman–Morrison–Woodbury.
//
// Infeasibility is a result, not a failure: the self-dual embedding returns a Farkas certificate
// (a virtual displacement y with Aᵀy ≤ 0, bᵀy > 0: a mechanism on which gravity does work)
// when no equilibrium exists, and a ray when the load factor is unbounded.
#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

namespace masonry::verify::ipm {

/// min cᵀx  s.t.  A x = b, x ≥ 0, with A in the contact-point structure described above.
struct StructuredLp {
  int rows = 0;
  struct Point {
    int a = -1, b = -1;                      // block ids (b < 0: a support, no rows)
    Eigen::Vector3d ra = Eigen::Vector3d::Zero(), rb = Eigen::Vector3d::Zero();  // arms / L
    int first = 0, count = 0;                // its columns: first .. first + count − 1
  };
  std::vector<Point> points;
  std::vector<Eigen::Vector3d> direction;    // per point column
  std::vector<std::vector<std::pair<int, double>>> extra;  // explicit columns after the point columns
  Eigen::VectorXd b, c;                      // c over all columns (point columns, then extra)
  Eigen::VectorXd upper;                     // optional upper bounds (empty or +inf: none); only
                                             // with Options::known_feasible

  int point_columns() const { return static_cast<int>(direction.size()); }
  int columns() const { return point_columns() + static_cast<int>(extra.size()); }
  void multiply(const Eigen::VectorXd& x, Eigen::VectorXd& Ax) const;             // A x
  void multiply_transpose(const Eigen::VectorXd& y, Eigen::VectorXd& ATy) const;  // Aᵀ y
};

struct Options {
  int max_iterations = 120;
  double feasibility_tolerance = 1e-8;   // relative primal and dual residuals
  double gap_tolerance = 1e-9;           // relative duality gap
  double acceptable_primal_residual = 1e-6;  // of the best iterate, when the method stalls
  double infeasibility_tolerance = 1e-9; // certificate: max(Aᵀy)₊ / bᵀy (columns of norm ~1)
  /// The LP is known to have a feasible point and to be bounded (by `upper`): the primal-dual
  /// method with separate primal and dual steps and upper bounds instead of the self-dual
  /// embedding (no infeasibility certificate).
  bool known_feasible = false;
};

enum class Status { Optimal, PrimalInfeasible, DualInfeasible, Stalled };
const char* to_string(Status s);

struct Result {
  Status status = Status::Stalled;
  Eigen::VectorXd x, y;                  // optimal (x, y), or the certificate (x: ray, y: Farkas)
  double objective = 0.0;
  int iterations = 0, factorizations = 0;
  double primal_residual = 0.0, dual_residual = 0.0, gap = 0.0;  // relative, at the end
};

/// Solves the LP (Options::known_feasible: the bounded primal-dual method, else the self-dual
/// embedding); never throws on numerical trouble (status Stalled: the caller falls back).
/// \throws std::invalid_argument for inconsistent dimensions.
Result solve(const StructuredLp& lp, const Options& options = {});

}  // namespace masonry::verify::ipm
