#pragma once
// Vertical equilibrium (paper Eq. 14-17): C_U^T D_w C z = p with z_B fixed, and the optimal
// scale r of the force densities.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>

#include "generator/tna/form_diagram.h"

namespace masonry::gen {

/// Factor once per topology (symbolic), refactor per w (numeric), solve per load case.
/// Sign convention: p >= 0 downward, Σ_j w_ij (z_i - z_j) = p_i at unsupported vertices, so a
/// compression network (w > 0) rises above its supports.
class VerticalSolver {
 public:
  explicit VerticalSolver(const TnaTopology& topo);
  ~VerticalSolver();
  VerticalSolver(const VerticalSolver&) = delete;
  VerticalSolver& operator=(const VerticalSolver&) = delete;

  /// Numeric factorization of L_UU = C_U^T D_w C_U. Returns false when it is not SPD
  /// (w has non-positive entries on a needed edge).
  bool factorize(const Eigen::VectorXd& w);
  /// z (#V) with z_B = z_fixed_B and L_UU z_U = p_U - L_UB z_B. Requires factorize().
  /// `refinements` steps of iterative refinement (residual in double, one more solve each)
  /// bring the residual to round-off when w spans many orders of magnitude.
  Eigen::VectorXd solve(const Eigen::VectorXd& p, const Eigen::VectorXd& z_fixed, int refinements = 0) const;
  /// x = L_UU^{-1} b for b of size |V_U| (adjoint solves of the gradient).
  Eigen::VectorXd solve_unknowns(const Eigen::VectorXd& b) const;
  int factorizations() const { return factorizations_; }
  int solves() const { return solves_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  const TnaTopology& topo_;
  Eigen::VectorXd w_;
  mutable int solves_ = 0;
  int factorizations_ = 0;
};

struct ScaleResult {
  double r = 0.0;             // Eq. 15: optimal scale; z solves L(w) z = r p
  Eigen::VectorXd z;          // #V heights at the optimal scale
  bool reachable = false;     // r > 0: reachable in compression with this Γ*
};

/// Eq. 15-17 with z_U(r) = r a + b: two solves with the current factorization of `solver`;
/// r* = a^T (h_U - b) / a^T a. The caller scales w by 1/r (Γ* by 1/r).
ScaleResult optimal_scale(const VerticalSolver& solver, const TnaTopology& topo,
                          const Eigen::VectorXd& p, const Eigen::VectorXd& z_fixed,
                          const Eigen::VectorXd& h);

}  // namespace masonry::gen
