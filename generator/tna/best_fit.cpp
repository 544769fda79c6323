#include "generator/tna/best_fit.h"
#include "generator/tna/metrics.h"

#include <chrono>
#include <cmath>
#include <deque>

#include "generator/core/errors.h"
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


ThrustNetwork fit_thrust_network(const FormDiagram& form, const TnaTopology& topo, const HeightField& target,
                                 const BestFitOptions& o, const Progress& progress) {
  ThrustNetwork net;
  auto report = [&](const char* stage, int it, double v) {
    if (progress) progress(stage, it, v);
  };
  const double rho = o.rho_N_per_m2;
  FormDiagram cur = form;
  Eigen::VectorXd z_fixed = Eigen::VectorXd::Zero(topo.num_vertices);
  for (int v = 0; v < topo.num_vertices; ++v)
    if (form.supported[v]) z_fixed[v] = form.support_z[v];

  // §5.1: least-squares diagrams from the rotated barycentric dual.
  auto t0 = Clock::now();
  ReciprocalOptions initial = o.reciprocal;
  if (initial.direct_chunk == 0) initial.direct_chunk = 100;  // the start only needs to be close
  net.initial_reciprocal = least_squares_diagrams(form, topo, initial_dual(form, topo), initial);
  report("reciprocal", net.initial_reciprocal.iterations, net.initial_reciprocal.max_angle_deg);
  cur.vertices = net.initial_reciprocal.form;
  Eigen::MatrixX2d U = net.initial_reciprocal.dual;
  Eigen::VectorXd w = net.initial_reciprocal.w;
  net.time_reciprocal_s = seconds_since(t0);

  // Eq. 15-17: optimal scale on the target-surface loads.
  t0 = Clock::now();
  VerticalSolver solver(topo);
  const double eps_w = o.min_force_density_rel * std::max(w.cwiseAbs().mean(), 1e-300);
  w = clamp_min(w, eps_w);
  Eigen::VectorXd s = target.heights(cur.vertices);
  Eigen::VectorXd p = vertex_loads(cur, s, o.loads, rho);
  if (!solver.factorize(w)) throw SolverError("vertical equilibrium matrix not SPD");
  ScaleResult sc = optimal_scale(solver, topo, p, z_fixed, s);
  net.initial_scale_r = sc.r;
  if (!sc.reachable) {
    net.status = FitStatus::NotReachableInCompression;
    net.form = cur.vertices;
    net.dual = U;
    net.w = w;
    net.z = solver.solve(p, z_fixed);
    net.loads = p;
    net.time_best_fit_s = seconds_since(t0);
    return net;
  }
  double eps = eps_w / sc.r;
  w /= sc.r;
  U /= sc.r;
  net.scale_r = sc.r;
  Eigen::VectorXd z = sc.z;

  // §5.2: gradient descent on w (Eq. 20) with backtracking, reciprocity re-projected per step.
  LsdStepper stepper(form, topo);
  double lambda = -1.0;
  int stalled = 0;
  net.stop_rule = "iteration_cap";
  p = vertex_loads(cur, z, o.loads, rho);
  s = target.heights(cur.vertices);
  if (!solver.factorize(w)) throw SolverError("vertical equilibrium matrix not SPD");
  double f = energy(solver, topo, w, p, z_fixed, s, &z, nullptr);
  net.initial_energy = f;
  const double diag2 = std::pow(std::max((cur.vertices.colwise().maxCoeff() - cur.vertices.colwise().minCoeff()).norm(), 1e-300), 2);
  const double zero_f = std::pow(1e-12, 2) * diag2 * std::max<size_t>(1, topo.unsupported.size());
  const bool lbfgs = o.descent == BestFitOptions::Descent::Lbfgs;
  std::deque<Eigen::VectorXd> S, Y;  // L-BFGS pairs
  Eigen::VectorXd w_prev, g_prev;
  for (int it = 0; it < o.max_iterations; ++it) {
    if (f <= zero_f) {
      net.stop_rule = "zero_residual";
      break;
    }
    Eigen::VectorXd g;
    energy(solver, topo, w, p, z_fixed, s, nullptr, &g);
    const double gmax = g.cwiseAbs().maxCoeff();
    if (!(gmax > 0)) {
      net.stop_rule = "zero_gradient";
      break;
    }
    Eigen::VectorXd d = -g;
    if (lbfgs) {
      if (w_prev.size()) {
        const Eigen::VectorXd sk = w - w_prev, yk = g - g_prev;
        if (sk.dot(yk) > 1e-12 * sk.norm() * yk.norm()) {
          S.push_back(sk);
          Y.push_back(yk);
          if (static_cast<int>(S.size()) > o.lbfgs_memory) S.pop_front(), Y.pop_front();
        }
      }
      if (!S.empty()) {  // two-loop recursion
        std::vector<double> alpha(S.size());
        Eigen::VectorXd q = g;
        for (int k = static_cast<int>(S.size()) - 1; k >= 0; --k) {
          alpha[k] = S[k].dot(q) / Y[k].dot(S[k]);
          q -= alpha[k] * Y[k];
        }
        q *= S.back().dot(Y.back()) / Y.back().squaredNorm();
        for (size_t k = 0; k < S.size(); ++k) q += (alpha[k] - Y[k].dot(q) / Y[k].dot(S[k])) * S[k];
        d = -q;
      }
      if (!(g.dot(d) < 0)) {  // not a descent direction: restart
        d = -g;
        S.clear();
        Y.clear();
      }
      lambda = S.empty() ? 0.1 * w.mean() / gmax : 1.0;
    } else if (lambda <= 0) {
      lambda = 0.1 * w.mean() / gmax;
    }
    w_prev = w;
    g_prev = g;
    Eigen::VectorXd w_try;
    double f_try = INFINITY;
    bool accepted = false;
    for (int b = 0; b < o.max_backtracks; ++b) {
      w_try = clamp_min(w + lambda * d, eps);
      if (solver.factorize(w_try)) {
        f_try = energy(solver, topo, w_try, p, z_fixed, s, nullptr, nullptr);
        if (f_try <= f + o.armijo * g.dot(w_try - w)) {
          accepted = true;
          break;
        }
      }
      lambda *= 0.5;
    }
    if (!accepted) {
      net.stop_rule = "line_search";
      if (!solver.factorize(w)) throw SolverError("vertical equilibrium matrix not SPD");
      break;
    }
    net.trace.step.push_back(lambda);
    if (!lbfgs) lambda *= 2.0;
    // Reciprocity re-projection (Appendix Eq. 22): one least-squares-diagram step toward
    // |e*| = w |e|, then w read back from the diagrams.
    if (o.move_form) {
      Eigen::MatrixX2d V = cur.vertices;
      stepper.step(V, U, &w_try, o.reciprocal.beta, true);
      cur.vertices = V;
      w = clamp_min(force_densities(V, U, topo), eps);
    } else {
      w = clamp_min(make_exactly_reciprocal(cur.vertices, topo, w_try).w, eps);
    }
    // loads and target heights refreshed, then the optimal scale (Eq. 15) of the new w
    s = target.heights(cur.vertices);
    p = vertex_loads(cur, z, o.loads, rho);
    if (!solver.factorize(w)) throw SolverError("vertical equilibrium matrix not SPD");
    sc = optimal_scale(solver, topo, p, z_fixed, s);
    if (sc.reachable) {
      w /= sc.r;
      U /= sc.r;
      eps /= sc.r;
      net.scale_r *= sc.r;
      if (!solver.factorize(w)) throw SolverError("vertical equilibrium matrix not SPD");
    }
    const double f_new = energy(solver, topo, w, p, z_fixed, s, &z, nullptr);
    net.trace.energy.push_back(f_new);
    ++net.iterations;
    report("best_fit", net.iterations, f_new);
    if (std::sqrt(f_new / std::max<size_t>(1, topo.unsupported.size())) <= o.rms_height_tolerance_rel * std::sqrt(diag2)) {
      f = f_new;
      net.stop_rule = "height_tolerance";
      break;
    }
    const double improvement = (f - f_new) / std::max(f, 1e-300);
    f = f_new;
    stalled = improvement < o.relative_tolerance ? stalled + 1 : 0;
    if (stalled >= o.patience) {
      net.stop_rule = "relative_improvement";
      break;
    }
  }
  net.time_best_fit_s = seconds_since(t0);

  // Exact finish: full least-squares diagrams on the final Γ, projection of w onto the null
  // space of A_h (horizontal equilibrium to round-off), self-consistent loads.
  t0 = Clock::now();
  FormDiagram final_form = cur;
  net.final_reciprocal = least_squares_diagrams(final_form, topo, U, o.reciprocal);
  final_form.vertices = net.final_reciprocal.form;
  net.exact = make_exactly_reciprocal(final_form.vertices, topo, net.final_reciprocal.w, true);
  w = net.exact.w;
  net.form = final_form.vertices;
  s = target.heights(net.form);
  if (net.exact.min_w < -1e-9 * net.exact.w.cwiseAbs().maxCoeff()) {
    net.status = FitStatus::TensionRequired;
    net.w = w;
    net.dual = net.exact.dual;
    net.z = z;
    net.loads = vertex_loads(final_form, z, o.loads, rho);
    net.final_energy = f;
    net.time_finish_s = seconds_since(t0);
    return net;
  }
  {
    // Horizontal equilibrium to round-off: the projection leaves A_h w at ~1e-11 of the forces
    // along near-mechanism directions; instead of forcing w there, the unsupported vertices of
    // Γ are re-solved from Σ_j w_ij (x_j − x_i) = 0 (supports fixed, the same SPD Laplacian as
    // the vertical problem), a move of ~1e-10 of the span. Kept only when the move is tiny.
    VerticalSolver hs(topo);
    if (hs.factorize(w)) {
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(topo.num_vertices);
      Eigen::MatrixX2d Vn = final_form.vertices;
      for (int c = 0; c < 2; ++c) Vn.col(c) = hs.solve(zero, final_form.vertices.col(c));
      const Eigen::VectorXd lo = Vn.colwise().minCoeff(), hi = Vn.colwise().maxCoeff();
      const double move = (Vn - final_form.vertices).rowwise().norm().maxCoeff();
      double fmax = 1e-300;
      for (size_t e = 0; e < topo.edges.size(); ++e)
        fmax = std::max(fmax, std::abs(w[Eigen::Index(e)]) * (Vn.row(topo.edges[e][1]) - Vn.row(topo.edges[e][0])).norm());
      const double polished = Vn.allFinite() ? (horizontal_equilibrium_matrix(Vn, topo) * w).cwiseAbs().maxCoeff() / fmax : INFINITY;
      if (move <= 1e-6 * (hi - lo).norm() && polished < net.exact.horizontal_residual) {  // only when it helps
        final_form.vertices = Vn;
        net.form = Vn;
        s = target.heights(net.form);
        net.exact.horizontal_residual_polished = polished;
        net.exact.polish_move = move;
      }
    }
  }
  p = vertex_loads(final_form, z, o.loads, rho);
  if (!solver.factorize(w)) throw SolverError("vertical equilibrium matrix not SPD");
  sc = optimal_scale(solver, topo, p, z_fixed, s);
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
  net.self_supporting = w.minCoeff() >= -1e-9 * w.cwiseAbs().maxCoeff();
  net.status = net.stop_rule == "iteration_cap" ? FitStatus::IterationCap : FitStatus::Converged;
  {
    // A network whose heights run away from the target by more than the plan diagonal (the
    // scale r collapsed) is a failed fit, whatever the stop rule says.
    const Eigen::VectorXd lo = net.form.colwise().minCoeff(), hi = net.form.colwise().maxCoeff();
    const double plan_diag = (hi - lo).norm();
    double worst = 0.0;
    for (int v : topo.unsupported) worst = std::max(worst, std::abs(z[v] - s[v]));
    if (!(worst <= plan_diag)) net.status = FitStatus::Diverged;
    // Nor is one whose equilibrium does not hold (e.g. the scale collapsed to ~0 and the
    // projection flipped edges): Err above 1e-6 is never reported as converged.
    const double err = max_relative_residual(net.form, net.z, net.w, net.loads, topo);
    if (!(err <= 1e-6)) {
      net.status = FitStatus::Diverged;
      net.self_supporting = false;
    }
  }
  net.time_finish_s = seconds_since(t0);
  return net;
}

}  // namespace masonry::gen
