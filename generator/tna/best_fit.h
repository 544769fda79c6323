#pragma once
// Best-fit thrust network (paper §5.2, Eq. 18-20, Appendix): gradient descent on the force
// densities w, reciprocity re-projected each step, exact reciprocity at the end.
#include <Eigen/Core>
#include <functional>
#include <string>

#include "generator/tna/form_diagram.h"
#include "generator/core/height_field.h"
#include "generator/tna/loads.h"
#include "generator/tna/reciprocal.h"

namespace masonry::gen {

struct BestFitOptions {
  enum class Method {
    Equilibrium,  // default: descent over networks in exact equilibrium (equilibrium_fit.h)
    Reciprocal,   // the paper's §5.2: descent on w, reciprocity re-projected per step (Eq. 22)
  };
  Method method = Method::Equilibrium;
  double plan_weight = 0.1;         // Equilibrium: α of the plan term α Σ |x_u - x0_u|^2
  double initial_damping = 1e-3;    // Equilibrium: first Levenberg-Marquardt μ, relative to JᵀJ along ∇E
  int cg_iterations = 40;           // Equilibrium: conjugate-gradient products per Gauss-Newton step
  double cg_tolerance = 1e-4;       // Equilibrium: relative residual that ends them
  double min_force_density_bound = 1e-10;  // Equilibrium: bounds of w, times the mean w of the scaled
  double max_force_density_bound = 1e2;    //   start: w → 0 is a zero-force edge; the upper bound keeps
                                           //   the thrust finite where H is flat (stairs, landings)
  double stall_tolerance = 1e-6;    // Equilibrium: a pass ends when E improves by less than this,
                                    //   relatively, for `patience` consecutive steps
  int max_load_passes = 100;        // Equilibrium: descent passes with the loads refreshed between them
  int pass_iterations = 10;         // Equilibrium: steps of each pass after the first (which may take a third
                                    //   of max_iterations); passes alternate with the load and closure updates
  double load_pass_tolerance = 1e-12;  // Equilibrium: passes end when the loads change by less (relative)
  double reach_tolerance_rel = 0.1; // Equilibrium: a best compression network whose heights miss H, or
                                    //   whose plan moves, by more than this · plan diagonal is reported
                                    //   as not_reachable_in_compression (with those figures)
  enum class Descent {
    Gradient,  // default, the paper's Eq. 20: w <- w - λ ∇f, λ by backtracking (grown 2x after success)
    Lbfgs,     // experimental: same gradient and line search along an L-BFGS direction; measured
               // worse than Gradient here (the per-step re-projection spoils the curvature pairs)
  };
  Descent descent = Descent::Gradient;
  int lbfgs_memory = 8;             // stored (s, y) pairs
  ReciprocalOptions reciprocal;     // §5.1 settings (also the final re-projection)
  LoadModel loads = LoadModel::Surface;
  double rho_N_per_m2 = 2000.0 * 9.81 * 0.05;  // density · g · thickness
  int max_iterations = 3000;        // descent steps (cap, reported; Equilibrium: Levenberg-Marquardt steps)
  double relative_tolerance = 1e-9; // stop when f improves by less than this, relatively,
  int patience = 5;                 //   for this many consecutive steps,
  double rms_height_tolerance_rel = 1e-5;  // or when RMS |z - H| over V_U is below this · plan diagonal
  double min_force_density_rel = 1e-6;  // w >= ε = this · mean(w)
  double armijo = 1e-4;             // sufficient-decrease constant of the line search
  int max_backtracks = 40;
  bool move_form = true;            // Appendix Eq. 22 form step (false: Γ fixed, w projected)
  int load_iterations = 200;        // cap of the final load/height fixed point
  double load_tolerance = 1e-14;    // relative change of z that ends it
  int initial_direct_chunk = 100;   // §5.1 start: reciprocal.direct_chunk used when that is 0
                                    //   (the start only needs to be close)
  double initial_step = 0.1;        // first λ = this · mean(w) / max|∇f| (L-BFGS: whenever its memory is empty)
  double backtrack_factor = 0.5;    // λ multiplied by this per rejected line-search step
  double step_growth = 2.0;         // Gradient: λ multiplied by this after an accepted step
  double tension_tolerance = 1e-9;  // w below -this · max|w| is tension (not self-supporting)
  double polish_max_move_rel = 1e-6;  // horizontal polish of Γ kept when it moves at most this · span
  double max_equilibrium_residual = 1e-6;  // a network with a larger relative residual Err is Diverged
};

/// Per-iteration record, for plots and stop-rule diagnostics.
struct FitTrace {
  std::vector<double> energy;       // f = ||z - H(V)||^2 after each step [m^2]
  std::vector<double> step;         // accepted λ
  std::vector<int> pass;            // Equilibrium: load pass of each step (E is monotone within a pass)
};

/// Outcome of the best fit. Only Converged and IterationCap give a surface to build blocks on
/// (and then only when ThrustNetwork::self_supporting).
enum class FitStatus {
  Converged,                  ///< a stop rule met (relative improvement, RMS height)
  IterationCap,               ///< max_iterations reached
  NotReachableInCompression,  ///< the initial diagrams admit no compression-only network
  TensionRequired,            ///< equilibrium needs a negative force density
  Diverged,                   ///< heights off the target by more than the plan diagonal (the scale collapsed)
};
/// "converged", "iteration_cap", "not_reachable_in_compression", "tension_required", "diverged"
/// (the report.json spelling).
const char* to_string(FitStatus s);
/// True when the fit ended in a surface: Converged or IterationCap.
bool gives_surface(FitStatus s);

struct ThrustNetwork {
  // Geometry and forces of S.
  Eigen::MatrixX2d form;            // #V x 2 Γ
  Eigen::VectorXd z;                // #V heights [m]
  Eigen::MatrixX2d dual;            // #V* x 2 Γ* (parallel frame), scaled to w
  Eigen::VectorXd w;                // #E_U force densities [N/m]
  Eigen::VectorXd loads;            // #V vertex loads [N] (downward), consistent with z
  // Outcome.
  FitStatus status = FitStatus::Converged;
  bool self_supporting = false;     // w >= 0 and equilibrium to round-off
  double initial_scale_r = 0.0;     // Eq. 15 r before the best fit
  double scale_r = 0.0;             // product of all scale corrections applied
  int iterations = 0;               // accepted gradient steps
  std::string stop_rule;            // which rule ended the descent
  double initial_energy = 0.0, final_energy = 0.0;
  ReciprocalResult initial_reciprocal;  // §5.1 stage
  ReciprocalResult final_reciprocal;    // after the last step
  ExactReciprocity exact;
  int load_iterations = 0;          // final self-consistent load loop (Equilibrium: load passes)
  double load_mismatch = 0.0;       // max |p(S) - p| / max p of the final loads p against the loads
                                    //   of the final surface S (Equilibrium; 0 when consistent)
  double max_plan_move = 0.0;       // max |Γ - Γ_input| over the vertices [m]
  double max_height_deviation = 0.0;  // max |z - H| over V_U [m]
  double support_group_reaction = 0.0;  // max net horizontal reaction of a closed support group,
                                        //   relative to the largest edge force (Equilibrium)
  double gradient_norm = 0.0;       // max |∂E/∂θ| at the end (Equilibrium; stationarity evidence)
  FitTrace trace;
  double time_reciprocal_s = 0.0, time_best_fit_s = 0.0, time_finish_s = 0.0;
};

using Progress = std::function<void(const std::string& stage, int iteration, double value)>;

/// The whole §5: least-squares diagrams, optimal scale, best-fit descent, exact finish.
/// \pre `topo` = prepare_form_diagram(form). Supported vertex heights come from
/// form.support_z (the caller sets them from H).
ThrustNetwork fit_thrust_network(const FormDiagram& form, const TnaTopology& topo,
                                 const HeightField& target, const BestFitOptions& options = {},
                                 const Progress& progress = {});

/// f(w) = ||z(w) - s||^2 and its gradient (Appendix) for fixed Γ, loads p and targets s
/// (supported entries of s are ignored). Exposed for tests (finite differences).
double fit_energy(const FormDiagram& form, const TnaTopology& topo, const Eigen::VectorXd& w,
                  const Eigen::VectorXd& p, const Eigen::VectorXd& s,
                  Eigen::VectorXd* gradient = nullptr);

/// Heights in equilibrium with w whose loads are those of the heights themselves
/// (fixed point z = z(w, p(z))); returns iterations used, writes z and p.
int self_consistent_heights(const FormDiagram& form, const TnaTopology& topo,
                            const Eigen::VectorXd& w, LoadModel model, double rho, int max_it,
                            double tol, Eigen::VectorXd& z, Eigen::VectorXd& p);

}  // namespace masonry::gen
