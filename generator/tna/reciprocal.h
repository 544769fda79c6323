#pragma once
// Least-squares diagrams (paper §5.1, Eq. 11-13; Appendix Eq. 22): a reciprocal pair (Γ, Γ*).
//
// Convention: Γ* is stored in the *parallel* frame (the paper's Γ* after its π/2 rotation):
// for E_U edge e = (i, j) with dual edge (l, r), e*_e = U[l] - U[r] and, at reciprocity,
// e*_e = w_e (v_j - v_i) with w_e >= 0 (compression).
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>

#include "generator/tna/form_diagram.h"

namespace masonry::gen {

struct ReciprocalOptions {
  enum class Method {
    Paper,   // Eq. 11-13 alternation, normal matrices factored once (optionally Anderson-accelerated)
    Direct,  // default: linear parallelity solve for Γ* (fixed form), paper steps move the form
  };
  Method method = Method::Direct;
  double beta = 0.01;              // Eq. 11 weight of Γ*'s direction in the average
  double max_angle_deg = 0.01;     // stop when every edge pair is within this angle
  int max_iterations = 20000;      // cap on iterations (Paper) or alternations (Direct)
  int anderson_depth = 0;          // Paper method: 0 = plain fixed point, m > 0 = Anderson(m)
  bool move_form = true;           // Direct: allow form steps when Γ alone has no reciprocal
  int direct_chunk = 0;            // Direct: > 0 tries the direct solve after every this many
                                   // paper steps (fast on generated Γ+; 0 = only at the end)
};

struct ReciprocalResult {
  Eigen::MatrixX2d form;           // #V x 2 final Γ (supports and pinned vertices unmoved)
  Eigen::MatrixX2d dual;           // #V* x 2 final Γ* (parallel frame)
  Eigen::VectorXd w;               // #E_U force densities dot(e*, e) / |e|^2
  int iterations = 0;              // Paper iterations or Direct solves
  int solves = 0;                  // sparse back-substitutions
  int factorizations = 0;          // numeric factorizations
  double max_angle_deg = 0.0;
  double mean_angle_deg = 0.0;
  double max_form_move = 0.0;      // max vertex displacement of Γ [m]
  bool converged = false;
  std::string method;
  double time_s = 0.0;
};

/// Angles in degrees between e and e* per E_U edge, in [0, 180] (180 = tension).
Eigen::VectorXd edge_angles_deg(const Eigen::MatrixX2d& V, const Eigen::MatrixX2d& U,
                                const TnaTopology& topo);
/// w_e = dot(e*, e) / |e|^2 (exactly |e*|/|e| at reciprocity with compression).
Eigen::VectorXd force_densities(const Eigen::MatrixX2d& V, const Eigen::MatrixX2d& U,
                                const TnaTopology& topo);

/// Iterates (Γ, Γ*) until every edge pair is within max_angle_deg (paper §5.1).
/// `dual0`: initial Γ* (e.g. initial_dual()). Not converging is reported, not thrown.
ReciprocalResult least_squares_diagrams(const FormDiagram& form, const TnaTopology& topo,
                                        const Eigen::MatrixX2d& dual0,
                                        const ReciprocalOptions& options = {});

/// One least-squares-diagram step (Eq. 11-12; with `w_target`, the Appendix's Eq. 22 whose
/// Γ* target lengths are |e| w_e), normal matrices factored once per topology.
class LsdStepper {
 public:
  LsdStepper(const FormDiagram& form, const TnaTopology& topo);
  ~LsdStepper();
  void step(Eigen::MatrixX2d& V, Eigen::MatrixX2d& U, const Eigen::VectorXd* w_target, double beta,
            bool move_form) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Horizontal equilibrium matrix A_h (2k x |E_U|): A_h w stacks Σ_j w_ij (v_j - v_i) over the
/// unsupported vertices, then the sums over topo.closed_support_groups (k rows of x, then k of y), paper Eq. 3;
/// its null space is exactly the set of w that a Γ* of this topology realises.
Eigen::SparseMatrix<double> horizontal_equilibrium_matrix(const Eigen::MatrixX2d& V,
                                                          const TnaTopology& topo);

struct ExactReciprocity {
  Eigen::VectorXd w;               // projected force densities (>= 0 when nonnegative)
  Eigen::MatrixX2d dual;           // Γ* rebuilt from w (e* = w e exactly)
  double max_correction = 0.0;     // max |w - w0| / max |w0|
  double min_w = 0.0;              // min over edges; < 0 means tension is needed
  double horizontal_residual = 0.0;  // max |A_h w| / max |w e|
  double horizontal_residual_polished = -1.0;  // the same after the best fit re-solved Γ's free
                                                // vertices for exact equilibrium (-1: not applied)
  double polish_move = 0.0;        // max vertex move of that re-solve [m]
  int zero_force_edges = 0;        // w_e <= 1e-9 max w (Eq. 2 allows them)
  int projection_iterations = 0;   // alternating projections used for w >= 0
};

/// Nearest w to `w0` in the null space of A_h(V) (regularised normal equations, CHOLMOD, refined),
/// then Γ* from it (paper §5.2's "precisely reciprocal" end state, exact to round-off).
/// With `nonnegative`, the nearest w in {A_h w = 0, w >= 0} by Dykstra's alternating
/// projections (compression only, Eq. 2; zero-force edges allowed), capped at `max_projections`.
ExactReciprocity make_exactly_reciprocal(const Eigen::MatrixX2d& V, const TnaTopology& topo,
                                         const Eigen::VectorXd& w0, bool nonnegative = false,
                                         int max_projections = 5000);

/// Γ* from force densities: least-squares U with U[l] - U[r] = w_e e_e, one dual vertex per
/// dual component pinned at its current position in `dual_ref`.
Eigen::MatrixX2d dual_from_force_densities(const Eigen::MatrixX2d& V, const TnaTopology& topo,
                                           const Eigen::VectorXd& w,
                                           const Eigen::MatrixX2d& dual_ref);

}  // namespace masonry::gen
