#include "generator/tna/best_fit.h"
#include "generator/tna/metrics.h"

#include <chrono>
#include <cmath>

#include "generator/core/errors.h"
#include "generator/tna/equilibrium_fit.h"
#include "generator/tna/lbfgs.h"
#include "generator/tna/vertical.h"

namespace masonry::gen {

const char* to_string(FitStatus s) {
  switch (s) {
    case FitStatus::Converged: return "converged";
    case FitStatus::IterationCap: return "iteration_cap";
    case FitStatus::NotReachableInCompression: return "not_reachable_in_compression";
    case FitStatus::TensionRequired: return "tension_required";
    case FitStatus::Diverged: return "diverged";
  }
  return "unknown";
}

bool gives_surface(FitStatus s) { return s == FitStatus::Converged || s == FitStatus::IterationCap; }
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// f = Σ_U (z - s)^2 at the current factorization; gradient per Appendix.
double energy(const VerticalSolver& solver, const TnaTopology& topo, const Eigen::VectorXd& w,
              const Eigen::VectorXd& p, const Eigen::VectorXd& z_fixed, const Eigen::VectorXd& s,
              Eigen::VectorXd* z_out, Eigen::VectorXd* grad) {
  const Eigen::VectorXd z = solver.solve(p, z_fixed);
  const int nu = static_cast<int>(topo.unsupported.size());
  Eigen::VectorXd r(nu);
  for (int u = 0; u < nu; ++u) r[u] = z[topo.unsupported[u]] - s[topo.unsupported[u]];
  if (grad) {
    const Eigen::VectorXd yu = solver.solve_unknowns(r);
    grad->resize(static_cast<Eigen::Index>(topo.edges.size()));
    for (size_t e = 0; e < topo.edges.size(); ++e) {
      const auto [i, j] = topo.edges[e];
      const int a = topo.unknown_of_vertex[i], b = topo.unknown_of_vertex[j];
      const double cy = (a >= 0 ? yu[a] : 0.0) - (b >= 0 ? yu[b] : 0.0);
      (*grad)[e] = -2.0 * cy * (z[i] - z[j]);
    }
  }
  (void)w;
  if (z_out) *z_out = z;
  return r.squaredNorm();
}

Eigen::VectorXd clamp_min(const Eigen::VectorXd& w, double eps) { return w.cwiseMax(eps); }

}  // namespace

double fit_energy(const FormDiagram&, const TnaTopology& topo, const Eigen::VectorXd& w, const Eigen::VectorXd& p,
                  const Eigen::VectorXd& s, Eigen::VectorXd* gradient) {
  VerticalSolver solver(topo);
  if (!solver.factorize(w)) return INFINITY;
  // supported heights: taken from s (they are fixed; their residual is not counted)
  return energy(solver, topo, w, p, s, s, nullptr, gradient);
}

int self_consistent_heights(const FormDiagram& form, const TnaTopology& topo, const Eigen::VectorXd& w,
                            LoadModel model, double rho, int max_it, double tol, Eigen::VectorXd& z,
                            Eigen::VectorXd& p) {
  VerticalSolver solver(topo);
  if (!solver.factorize(w)) return -1;
  Eigen::VectorXd z_fixed = z;
  for (int v = 0; v < topo.num_vertices; ++v)
    if (form.supported[v]) z_fixed[v] = form.support_z[v];
  const double scale = std::max({form.vertices.cwiseAbs().maxCoeff(), z.cwiseAbs().maxCoeff(), 1e-300});
  for (int it = 1; it <= max_it; ++it) {
    p = vertex_loads(form, z, model, rho);
    const Eigen::VectorXd zn = solver.solve(p, z_fixed);
    const double change = (zn - z).cwiseAbs().maxCoeff();
    z = zn;
    if (model == LoadModel::Projected || change <= tol * scale) {
      p = vertex_loads(form, z, model, rho);
      return it;
    }
  }
  p = vertex_loads(form, z, model, rho);
  return max_it;
}


namespace {

constexpr double kTiny = 1e-300;          // guards against division by zero
constexpr double kZeroResidual = 1e-12;   // × plan diagonal per vertex: the fit is exact

void not_spd() { throw SolverError("vertical equilibrium matrix not SPD"); }

// The descent state: current Γ, Γ* (scaled to w), force densities and their lower bound,
// heights, loads and target heights, and the energy f.
struct FitState {
  FormDiagram cur;
  Eigen::MatrixX2d U;
  Eigen::VectorXd w, z, p, s, z_fixed;
  double eps = 0.0;
  double f = 0.0;
};

Eigen::VectorXd supported_heights(const FormDiagram& form, const TnaTopology& topo) {
  Eigen::VectorXd z_fixed = Eigen::VectorXd::Zero(topo.num_vertices);
  for (int v = 0; v < topo.num_vertices; ++v)
    if (form.supported[v]) z_fixed[v] = form.support_z[v];
  return z_fixed;
}

// §5.1: least-squares diagrams from the rotated barycentric dual; the descent starts there.
void initial_diagrams(const FormDiagram& form, const TnaTopology& topo, const BestFitOptions& o,
                      const Progress& progress, ThrustNetwork& net, FitState& st) {
  ReciprocalOptions initial = o.reciprocal;
  if (initial.direct_chunk == 0) initial.direct_chunk = o.initial_direct_chunk;
  net.initial_reciprocal = least_squares_diagrams(form, topo, initial_dual(form, topo), initial);
  if (progress) progress("reciprocal", net.initial_reciprocal.iterations, net.initial_reciprocal.max_angle_deg);
  st.cur.vertices = net.initial_reciprocal.form;
  st.U = net.initial_reciprocal.dual;
  st.w = net.initial_reciprocal.w;
}

// Eq. 15-17: optimal scale on the target-surface loads. False (net filled as
// NotReachableInCompression) when no compression-only scale exists.
bool initial_scale(VerticalSolver& solver, const TnaTopology& topo, const HeightField& target,
                   const BestFitOptions& o, ThrustNetwork& net, FitState& st) {
  const double eps_w = o.min_force_density_rel * std::max(st.w.cwiseAbs().mean(), kTiny);
  st.w = clamp_min(st.w, eps_w);
  st.s = target.heights(st.cur.vertices);
  st.p = vertex_loads(st.cur, st.s, o.loads, o.rho_N_per_m2);
  if (!solver.factorize(st.w)) not_spd();
  const ScaleResult sc = optimal_scale(solver, topo, st.p, st.z_fixed, st.s);
  net.initial_scale_r = sc.r;
  if (!sc.reachable) {
    net.status = FitStatus::NotReachableInCompression;
    net.form = st.cur.vertices;
    net.dual = st.U;
    net.w = st.w;
    net.z = solver.solve(st.p, st.z_fixed);
    net.loads = st.p;
    return false;
  }
  st.eps = eps_w / sc.r;
  st.w /= sc.r;
  st.U /= sc.r;
  net.scale_r = sc.r;
  st.z = sc.z;
  return true;
}

// Search directions: steepest descent, or L-BFGS (detail::Lbfgs), which restarts from -g
// when it is not a descent direction.
class Directions {
 public:
  Directions(bool lbfgs, int memory) : lbfgs_(lbfgs), memory_(memory) {}
  bool lbfgs() const { return lbfgs_; }
  // The direction at (w, g); `lambda` gets the line search's first step (kept from the
  // last step for steepest descent once set).
  Eigen::VectorXd next(const Eigen::VectorXd& w, const Eigen::VectorXd& g, double gmax, double initial_step,
                       double& lambda) {
    if (lbfgs_) {
      const Eigen::VectorXd d = memory_.direction(w, g);
      lambda = memory_.empty() ? initial_step * w.mean() / gmax : 1.0;
      return d;
    }
    if (lambda <= 0) lambda = initial_step * w.mean() / gmax;
    return -g;
  }

 private:
  bool lbfgs_;
  detail::Lbfgs memory_;
};

// Backtracking line search (Armijo) from lambda along d; on success w_try is the accepted
// point (and `lambda` its step).
bool line_search(VerticalSolver& solver, const TnaTopology& topo, const FitState& st, const Eigen::VectorXd& g,
                 const Eigen::VectorXd& d, const BestFitOptions& o, double& lambda, Eigen::VectorXd& w_try) {
  double f_try = INFINITY;
  for (int b = 0; b < o.max_backtracks; ++b) {
    w_try = clamp_min(st.w + lambda * d, st.eps);
    if (solver.factorize(w_try)) {
      f_try = energy(solver, topo, w_try, st.p, st.z_fixed, st.s, nullptr, nullptr);
      if (f_try <= st.f + o.armijo * g.dot(w_try - st.w)) return true;
    }
    lambda *= o.backtrack_factor;
  }
  return false;
}

// Reciprocity re-projection (Appendix Eq. 22): one least-squares-diagram step toward
// |e*| = w |e|, then w read back from the diagrams; then loads and target heights refreshed
// and the optimal scale (Eq. 15) of the new w applied. Returns the new energy.
double reproject(VerticalSolver& solver, LsdStepper& stepper, const TnaTopology& topo, const HeightField& target,
                 const BestFitOptions& o, Eigen::VectorXd& w_try, ThrustNetwork& net, FitState& st) {
  if (o.move_form) {
    Eigen::MatrixX2d V = st.cur.vertices;
    stepper.step(V, st.U, &w_try, o.reciprocal.beta, true);
    st.cur.vertices = V;
    st.w = clamp_min(force_densities(V, st.U, topo), st.eps);
  } else {
    st.w = clamp_min(make_exactly_reciprocal(st.cur.vertices, topo, w_try).w, st.eps);
  }
  st.s = target.heights(st.cur.vertices);
  st.p = vertex_loads(st.cur, st.z, o.loads, o.rho_N_per_m2);
  if (!solver.factorize(st.w)) not_spd();
  const ScaleResult sc = optimal_scale(solver, topo, st.p, st.z_fixed, st.s);
  if (sc.reachable) {
    st.w /= sc.r;
    st.U /= sc.r;
    st.eps /= sc.r;
    net.scale_r *= sc.r;
    if (!solver.factorize(st.w)) not_spd();
  }
  return energy(solver, topo, st.w, st.p, st.z_fixed, st.s, &st.z, nullptr);
}

// §5.2: gradient descent on w (Eq. 20) with backtracking, reciprocity re-projected per step,
// until a stop rule (recorded in net.stop_rule) or the iteration cap.
void descend(const FormDiagram& form, const TnaTopology& topo, const HeightField& target, const BestFitOptions& o,
             const Progress& progress, VerticalSolver& solver, ThrustNetwork& net, FitState& st) {
  LsdStepper stepper(form, topo);
  double lambda = -1.0;
  int stalled = 0;
  net.stop_rule = "iteration_cap";
  st.p = vertex_loads(st.cur, st.z, o.loads, o.rho_N_per_m2);
  st.s = target.heights(st.cur.vertices);
  if (!solver.factorize(st.w)) not_spd();
  st.f = energy(solver, topo, st.w, st.p, st.z_fixed, st.s, &st.z, nullptr);
  net.initial_energy = st.f;
  const Eigen::MatrixX2d& V = st.cur.vertices;
  const double diag2 = std::pow(std::max((V.colwise().maxCoeff() - V.colwise().minCoeff()).norm(), kTiny), 2);
  const double zero_f = std::pow(kZeroResidual, 2) * diag2 * std::max<size_t>(1, topo.unsupported.size());
  Directions directions(o.descent == BestFitOptions::Descent::Lbfgs, o.lbfgs_memory);
  for (int it = 0; it < o.max_iterations; ++it) {
    if (st.f <= zero_f) {
      net.stop_rule = "zero_residual";
      break;
    }
    Eigen::VectorXd g;
    energy(solver, topo, st.w, st.p, st.z_fixed, st.s, nullptr, &g);
    const double gmax = g.cwiseAbs().maxCoeff();
    if (!(gmax > 0)) {
      net.stop_rule = "zero_gradient";
      break;
    }
    const Eigen::VectorXd d = directions.next(st.w, g, gmax, o.initial_step, lambda);
    Eigen::VectorXd w_try;
    if (!line_search(solver, topo, st, g, d, o, lambda, w_try)) {
      net.stop_rule = "line_search";
      if (!solver.factorize(st.w)) not_spd();
      break;
    }
    net.trace.step.push_back(lambda);
    if (!directions.lbfgs()) lambda *= o.step_growth;
    const double f_new = reproject(solver, stepper, topo, target, o, w_try, net, st);
    net.trace.energy.push_back(f_new);
    ++net.iterations;
    if (progress) progress("best_fit", net.iterations, f_new);
    if (std::sqrt(f_new / std::max<size_t>(1, topo.unsupported.size())) <= o.rms_height_tolerance_rel * std::sqrt(diag2)) {
      st.f = f_new;
      net.stop_rule = "height_tolerance";
      break;
    }
    const double improvement = (st.f - f_new) / std::max(st.f, kTiny);
    st.f = f_new;
    stalled = improvement < o.relative_tolerance ? stalled + 1 : 0;
    if (stalled >= o.patience) {
      net.stop_rule = "relative_improvement";
      break;
    }
  }
}

// Horizontal equilibrium to round-off: the projection leaves A_h w at ~1e-11 of the forces
// along near-mechanism directions; instead of forcing w there, the unsupported vertices of
// Γ are re-solved from Σ_j w_ij (x_j − x_i) = 0 (supports fixed, the same SPD Laplacian as
// the vertical problem), a move of ~1e-10 of the span. Kept only when the move is tiny
// (polish_max_move_rel) and the residual drops; returns whether Γ moved.
bool polish_horizontal(const TnaTopology& topo, const Eigen::VectorXd& w, double max_move_rel, FormDiagram& final_form,
                       ThrustNetwork& net) {
  VerticalSolver hs(topo);
  if (!hs.factorize(w)) return false;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(topo.num_vertices);
  Eigen::MatrixX2d Vn = final_form.vertices;
  for (int c = 0; c < 2; ++c) Vn.col(c) = hs.solve(zero, final_form.vertices.col(c));
  const Eigen::VectorXd lo = Vn.colwise().minCoeff(), hi = Vn.colwise().maxCoeff();
  const double move = (Vn - final_form.vertices).rowwise().norm().maxCoeff();
  double fmax = kTiny;
  for (size_t e = 0; e < topo.edges.size(); ++e)
    fmax = std::max(fmax, std::abs(w[Eigen::Index(e)]) * (Vn.row(topo.edges[e][1]) - Vn.row(topo.edges[e][0])).norm());
  const double polished = Vn.allFinite() ? (horizontal_equilibrium_matrix(Vn, topo) * w).cwiseAbs().maxCoeff() / fmax : INFINITY;
  if (!(move <= max_move_rel * (hi - lo).norm() && polished < net.exact.horizontal_residual)) return false;
  final_form.vertices = Vn;
  net.form = Vn;
  net.exact.horizontal_residual_polished = polished;
  net.exact.polish_move = move;
  return true;
}

// The outcome of a finished network: a network whose heights run away from the target by
// more than the plan diagonal (the scale r collapsed) is a failed fit, whatever the stop rule
// says; nor is one whose equilibrium does not hold (e.g. the scale collapsed to ~0 and the
// projection flipped edges): Err above max_equilibrium_residual is never reported as converged.
void classify(const TnaTopology& topo, const Eigen::VectorXd& s, const BestFitOptions& o, ThrustNetwork& net) {
  net.self_supporting = net.w.minCoeff() >= -o.tension_tolerance * net.w.cwiseAbs().maxCoeff();
  net.status = net.stop_rule == "iteration_cap" ? FitStatus::IterationCap : FitStatus::Converged;
  const Eigen::VectorXd lo = net.form.colwise().minCoeff(), hi = net.form.colwise().maxCoeff();
  const double plan_diag = (hi - lo).norm();
  double worst = 0.0;
  for (int v : topo.unsupported) worst = std::max(worst, std::abs(net.z[v] - s[v]));
  if (!(worst <= plan_diag)) net.status = FitStatus::Diverged;
  const double err = max_relative_residual(net.form, net.z, net.w, net.loads, topo);
  if (!(err <= o.max_equilibrium_residual)) {
    net.status = FitStatus::Diverged;
    net.self_supporting = false;
  }
}

// Exact finish: full least-squares diagrams on the final Γ, projection of w onto the null
// space of A_h (horizontal equilibrium to round-off), optimal scale, self-consistent loads.
void exact_finish(const TnaTopology& topo, const HeightField& target, const BestFitOptions& o,
                  VerticalSolver& solver, ThrustNetwork& net, FitState& st) {
  const double rho = o.rho_N_per_m2;
  FormDiagram final_form = st.cur;
  net.final_reciprocal = least_squares_diagrams(final_form, topo, st.U, o.reciprocal);
  final_form.vertices = net.final_reciprocal.form;
  net.exact = make_exactly_reciprocal(final_form.vertices, topo, net.final_reciprocal.w, true);
  Eigen::VectorXd w = net.exact.w;
  net.form = final_form.vertices;
  Eigen::VectorXd s = target.heights(net.form);
  if (net.exact.min_w < -o.tension_tolerance * net.exact.w.cwiseAbs().maxCoeff()) {
    net.status = FitStatus::TensionRequired;
    net.w = w;
    net.dual = net.exact.dual;
    net.z = st.z;
    net.loads = vertex_loads(final_form, st.z, o.loads, rho);
    net.final_energy = st.f;
    return;
  }
  if (polish_horizontal(topo, w, o.polish_max_move_rel, final_form, net)) s = target.heights(net.form);
  Eigen::VectorXd z = st.z, p = vertex_loads(final_form, z, o.loads, rho);
  if (!solver.factorize(w)) not_spd();
  const ScaleResult sc = optimal_scale(solver, topo, p, st.z_fixed, s);
  if (sc.reachable) {
    w /= sc.r;
    net.scale_r *= sc.r;
    z = sc.z;
  }
  net.load_iterations =
      self_consistent_heights(final_form, topo, w, o.loads, rho, o.load_iterations, o.load_tolerance, z, p);
  net.w = w;
  net.dual = dual_from_force_densities(net.form, topo, w, Eigen::MatrixX2d::Zero(topo.num_dual_vertices, 2));
  net.z = z;
  net.loads = p;
  net.final_energy = 0.0;
  for (int v : topo.unsupported) net.final_energy += std::pow(z[v] - s[v], 2);
  classify(topo, s, o, net);
}

}  // namespace

ThrustNetwork fit_thrust_network(const FormDiagram& form, const TnaTopology& topo, const HeightField& target,
                                 const BestFitOptions& o, const Progress& progress) {
  if (o.method == BestFitOptions::Method::Equilibrium) return fit_equilibrium_network(form, topo, target, o, progress);
  ThrustNetwork net;
  FitState st;
  st.cur = form;
  st.z_fixed = supported_heights(form, topo);

  auto t0 = Clock::now();
  initial_diagrams(form, topo, o, progress, net, st);
  net.time_reciprocal_s = seconds_since(t0);

  t0 = Clock::now();
  VerticalSolver solver(topo);
  if (!initial_scale(solver, topo, target, o, net, st)) {
    net.time_best_fit_s = seconds_since(t0);
    return net;
  }
  descend(form, topo, target, o, progress, solver, net, st);
  net.time_best_fit_s = seconds_since(t0);

  t0 = Clock::now();
  exact_finish(topo, target, o, solver, net, st);
  net.time_finish_s = seconds_since(t0);
  return net;
}

}  // namespace masonry::gen
