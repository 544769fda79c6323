#include "generator/tna/equilibrium_fit.h"

#include <chrono>
#include <cmath>

#include "generator/core/errors.h"
#include "generator/tna/metrics.h"
#include "generator/tna/reciprocal.h"
#include "generator/tna/vertical.h"

namespace masonry::gen {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr double kTiny = 1e-300;
constexpr double kZeroResidual = 1e-12;       // × plan diagonal per vertex: the fit is exact
constexpr double kFiniteDifference = 1e-6;    // × plan diagonal: step of the target's slope ∂H/∂x
constexpr double kMaxLogStep = 2.0;           // a step changes no force density by more than e^2
constexpr double kZeroForce = 1e-9;           // w <= this · max w counts as a zero-force edge
constexpr double kTinyLog = 1e-12;            // θ this close to a bound is at the bound
constexpr double kMinAreaRatio = 0.02;        // hard floor: faces keep this share of their reference area
constexpr double kFaceRatio = 0.5;            // soft barrier: below this share a face term enters E
constexpr double kFacePenalty = 10.0;         // its weight β
constexpr int kRefinements = 1;               // iterative refinement of every equilibrium solve
constexpr int kConsistencyIterations = 100;   // cap of the final load/scale fixed point

double plan_diagonal(const Eigen::MatrixX2d& V) {
  if (V.rows() == 0) return 0.0;
  return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
}

// The network of force densities w: plan Γ(w), heights z(w), target heights s = H(Γ(w)),
// and E with its height part.
struct Network {
  Eigen::MatrixX2d X;
  Eigen::VectorXd z, s;
  double f = INFINITY;   // E
  double fh = INFINITY;  // Σ_U (z - s)^2
};

class Problem {
 public:
  Problem(const FormDiagram& form, const TnaTopology& topo, const HeightField& target, double alpha)
      : form_(form),
        topo_(topo),
        target_(target),
        solver_(topo),
        alpha_(alpha),
        X0_(form.vertices),
        zero_(Eigen::VectorXd::Zero(topo.num_vertices)),
        z_fixed_(zero_) {
    for (int v = 0; v < topo.num_vertices; ++v)
      if (form.supported[v]) z_fixed_[v] = form.support_z[v];
    h_ = kFiniteDifference * std::max(plan_diagonal(X0_), kTiny);
  }
  const Eigen::VectorXd& z_fixed() const { return z_fixed_; }
  const Eigen::MatrixX2d& input_form() const { return X0_; }
  VerticalSolver& solver() { return solver_; }

  // Factorizes L_UU(w) and solves Γ(w), z(w); false when not SPD, non-finite or folded.
  bool evaluate(const Eigen::VectorXd& w, const Eigen::VectorXd& p, Network& n) {
    if (!w.allFinite() || !factorize(w)) return false;
    n.X.resize(X0_.rows(), 2);
    // Γ(w) = Γ0 + D with L_UU D_U = −(L Γ0)_U, D_B = 0: solving for the correction from the
    // edge differences of Γ0 keeps an input already in equilibrium exactly where it is.
    Eigen::MatrixX2d q = Eigen::MatrixX2d::Zero(X0_.rows(), 2);
    for (size_t e = 0; e < topo_.edges.size(); ++e) {
      const auto [i, j] = topo_.edges[e];
      const Eigen::RowVector2d d = w[Eigen::Index(e)] * (X0_.row(i) - X0_.row(j));
      q.row(i) -= d;
      q.row(j) += d;
    }
    for (int c = 0; c < 2; ++c) n.X.col(c) = X0_.col(c) + solver_.solve(q.col(c), zero_, kRefinements);
    n.z = solver_.solve(p, z_fixed_, kRefinements);
    if (!n.X.allFinite() || !n.z.allFinite() || folded(n.X)) return false;
    n.s = target_.heights(n.X);
    if (!n.s.allFinite()) return false;
    n.fh = 0.0;
    double fp = 0.0;
    for (int v : topo_.unsupported) {
      n.fh += std::pow(n.z[v] - n.s[v], 2);
      fp += (n.X.row(v) - X0_.row(v)).squaredNorm();
    }
    n.f = n.fh + alpha_ * fp;
    for (size_t f = 0; f < form_.faces.size(); ++f) n.f += std::pow(face_residual(n.X, f), 2);
    return std::isfinite(n.f);
  }

  // Slopes ∂H/∂x, ∂H/∂y of the target at the free vertices of n (central differences).
  void slopes(const Network& n, Eigen::VectorXd& hx, Eigen::VectorXd& hy) const {
    const int nu = static_cast<int>(topo_.unsupported.size());
    Eigen::MatrixX2d P(4 * nu, 2);
    for (int u = 0; u < nu; ++u) {
      const Eigen::RowVector2d x = n.X.row(topo_.unsupported[u]);
      P.row(4 * u) = x + Eigen::RowVector2d(h_, 0);
      P.row(4 * u + 1) = x - Eigen::RowVector2d(h_, 0);
      P.row(4 * u + 2) = x + Eigen::RowVector2d(0, h_);
      P.row(4 * u + 3) = x - Eigen::RowVector2d(0, h_);
    }
    const Eigen::VectorXd hs = target_.heights(P);
    hx.resize(nu);
    hy.resize(nu);
    for (int u = 0; u < nu; ++u) {
      hx[u] = (hs[4 * u] - hs[4 * u + 1]) / (2 * h_);
      hy[u] = (hs[4 * u + 2] - hs[4 * u + 3]) / (2 * h_);
    }
  }

  // Residual r with E = |r|^2: z − H, then √α (x − x0), √α (y − y0) over V_U, then the face
  // terms (face_residual) over the faces of Γ.
  Eigen::VectorXd residual(const Network& n) const {
    const int nu = static_cast<int>(topo_.unsupported.size());
    const double sa = std::sqrt(alpha_);
    Eigen::VectorXd r(3 * nu + Eigen::Index(form_.faces.size()));
    for (size_t f = 0; f < form_.faces.size(); ++f) r[3 * nu + Eigen::Index(f)] = face_residual(n.X, f);
    for (int u = 0; u < nu; ++u) {
      const int v = topo_.unsupported[u];
      r[u] = n.z[v] - n.s[v];
      r[nu + u] = sa * (n.X(v, 0) - X0_(v, 0));
      r[2 * nu + u] = sa * (n.X(v, 1) - X0_(v, 1));
    }
    return r;
  }

  // J v: the change of r along δθ = v (three solves: dc_U = −L⁻¹ Σ_e dw_e ∂_e L c).
  Eigen::VectorXd jvp(const Eigen::VectorXd& w, const Network& n, const Eigen::VectorXd& hx, const Eigen::VectorXd& hy,
                      const Eigen::VectorXd& v) {
    const int nu = static_cast<int>(topo_.unsupported.size());
    factorize(w);
    Eigen::VectorXd bx = Eigen::VectorXd::Zero(nu), by = bx, bz = bx;
    for (size_t e = 0; e < topo_.edges.size(); ++e) {
      const auto [i, j] = topo_.edges[e];
      const double dw = w[Eigen::Index(e)] * v[Eigen::Index(e)];
      const int a = topo_.unknown_of_vertex[i], b = topo_.unknown_of_vertex[j];
      const double ex = n.X(i, 0) - n.X(j, 0), ey = n.X(i, 1) - n.X(j, 1), ez = n.z[i] - n.z[j];
      if (a >= 0) bx[a] -= dw * ex, by[a] -= dw * ey, bz[a] -= dw * ez;
      if (b >= 0) bx[b] += dw * ex, by[b] += dw * ey, bz[b] += dw * ez;
    }
    const Eigen::VectorXd dx = solver_.solve_unknowns(bx), dy = solver_.solve_unknowns(by), dz = solver_.solve_unknowns(bz);
    const double sa = std::sqrt(alpha_);
    Eigen::VectorXd jv(3 * nu + Eigen::Index(form_.faces.size()));
    jv.head(nu) = dz - hx.cwiseProduct(dx) - hy.cwiseProduct(dy);
    jv.segment(nu, nu) = sa * dx;
    jv.segment(2 * nu, nu) = sa * dy;
    for (size_t f = 0; f < form_.faces.size(); ++f) {
      double d = 0.0;
      const double c = face_slope(n.X, f);
      if (c != 0.0)
        for_face_gradient(n.X, f, [&](int vtx, double ax, double ay) {
          const int a = topo_.unknown_of_vertex[vtx];
          if (a >= 0) d += ax * dx[a] + ay * dy[a];
        });
      jv[3 * nu + Eigen::Index(f)] = c * d;
    }
    return jv;
  }

  // Jᵀ u (adjoint: three solves); the gradient of E is 2 Jᵀ r.
  Eigen::VectorXd vjp(const Eigen::VectorXd& w, const Network& n, const Eigen::VectorXd& hx, const Eigen::VectorXd& hy,
                      const Eigen::VectorXd& u) {
    const int nu = static_cast<int>(topo_.unsupported.size());
    factorize(w);
    const double sa = std::sqrt(alpha_);
    const Eigen::VectorXd uz = u.head(nu);
    Eigen::VectorXd gx = -uz.cwiseProduct(hx) + sa * u.segment(nu, nu);
    Eigen::VectorXd gy = -uz.cwiseProduct(hy) + sa * u.segment(2 * nu, nu);
    for (size_t f = 0; f < form_.faces.size(); ++f) {
      const double c = face_slope(n.X, f) * u[3 * nu + Eigen::Index(f)];
      if (c != 0.0)
        for_face_gradient(n.X, f, [&](int vtx, double ax, double ay) {
          const int a = topo_.unknown_of_vertex[vtx];
          if (a >= 0) gx[a] += c * ax, gy[a] += c * ay;
        });
    }
    const Eigen::VectorXd lx = solver_.solve_unknowns(gx), ly = solver_.solve_unknowns(gy), lz = solver_.solve_unknowns(uz);
    auto at = [&](const Eigen::VectorXd& l, int vtx) {
      const int a = topo_.unknown_of_vertex[vtx];
      return a >= 0 ? l[a] : 0.0;
    };
    Eigen::VectorXd g(w.size());
    for (size_t e = 0; e < topo_.edges.size(); ++e) {
      const auto [i, j] = topo_.edges[e];
      g[Eigen::Index(e)] = -w[Eigen::Index(e)] * ((at(lx, i) - at(lx, j)) * (n.X(i, 0) - n.X(j, 0)) +
                                                  (at(ly, i) - at(ly, j)) * (n.X(i, 1) - n.X(j, 1)) +
                                                  (at(lz, i) - at(lz, j)) * (n.z[i] - n.z[j]));
    }
    return g;
  }

  // ∂E/∂θ (θ = log w) at n = the network of w.
  Eigen::VectorXd gradient(const Eigen::VectorXd& w, const Network& n) {
    if (!factorize(w)) return Eigen::VectorXd::Constant(w.size(), NAN);
    Eigen::VectorXd hx, hy;
    slopes(n, hx, hy);
    return 2.0 * vjp(w, n, hx, hy, residual(n));
  }

 private:
  bool factorize(const Eigen::VectorXd& w) {
    if (factored_ && w.size() == w_.size() && w == w_) return true;
    factored_ = solver_.factorize(w);
    w_ = w;
    return factored_;
  }
  // A face of Γ(w) below its area floor: inverted (the floor is at least 0) or collapsed
  // (below kMinAreaRatio of its area in the input Γ and at the start, see set_area_floor).
  bool folded(const Eigen::MatrixX2d& X) const {
    for (size_t f = 0; f < form_.faces.size(); ++f)
      if (!(face_area(X, f) > floor_[f])) return true;
    return false;
  }
  double face_area(const Eigen::MatrixX2d& X, size_t f) const {
    const auto& face = form_.faces[f];
    double a = 0.0;
    for (size_t k = 0; k < face.size(); ++k) {
      const auto p = X.row(face[k]), q = X.row(face[(k + 1) % face.size()]);
      a += p.x() * q.y() - q.x() * p.y();
    }
    return 0.5 * a;
  }

 public:
  // Face term: r_f = √β √a0 (τ − a/a0) while the face is below τ of its reference area a0
  // (a soft barrier, β = kFacePenalty, τ = kFaceRatio), 0 above; and its slope ∂r_f/∂a.
  double face_residual(const Eigen::MatrixX2d& X, size_t f) const {
    const double a0 = ref_area_[f];
    if (!(a0 > 0)) return 0.0;
    const double t = face_area(X, f) / a0;
    return t < kFaceRatio ? std::sqrt(kFacePenalty * a0) * (kFaceRatio - t) : 0.0;
  }
  double face_slope(const Eigen::MatrixX2d& X, size_t f) const {
    const double a0 = ref_area_[f];
    if (!(a0 > 0)) return 0.0;
    return face_area(X, f) / a0 < kFaceRatio ? -std::sqrt(kFacePenalty / a0) : 0.0;
  }
  // Calls fn(vertex, ∂a/∂x, ∂a/∂y) for each corner of face f.
  template <class Fn>
  void for_face_gradient(const Eigen::MatrixX2d& X, size_t f, const Fn& fn) const {
    const auto& face = form_.faces[f];
    const size_t m = face.size();
    for (size_t k = 0; k < m; ++k) {
      const int prev = face[(k + m - 1) % m], next = face[(k + 1) % m];
      fn(face[k], 0.5 * (X(next, 1) - X(prev, 1)), 0.5 * (X(prev, 0) - X(next, 0)));
    }
  }

  // The descent keeps every face above kMinAreaRatio of the smaller of its input area and its
  // area at the start: Γ may move, but its faces do not collapse (a collapsed face leaves a
  // vertex without load and the diagram without room for blocks).
  void set_area_floor(const Eigen::MatrixX2d& X_start, double scale = 1.0) {
    for (size_t f = 0; f < form_.faces.size(); ++f) {
      ref_area_[f] = scale * std::max(kTiny, std::min(face_area(X0_, f), face_area(X_start, f)));
      floor_[f] = kMinAreaRatio * ref_area_[f];
    }
  }

 private:
  const FormDiagram& form_;
  const TnaTopology& topo_;
  const HeightField& target_;
  VerticalSolver solver_;
  double alpha_;
  Eigen::MatrixX2d X0_;
  Eigen::VectorXd zero_, z_fixed_;
  double h_ = 0.0;
  Eigen::VectorXd w_;
  bool factored_ = false;
  std::vector<double> floor_ = std::vector<double>(form_.faces.size(), 0.0);
  std::vector<double> ref_area_ = std::vector<double>(form_.faces.size(), 0.0);  // 0: no face term (before set_area_floor)
};

FormDiagram with_positions(const FormDiagram& form, const Eigen::MatrixX2d& X) {
  FormDiagram f = form;
  f.vertices = X;
  return f;
}

Eigen::VectorXd loads_of(const FormDiagram& form, const Eigen::MatrixX2d& X, const Eigen::VectorXd& z,
                         const BestFitOptions& o) {
  return vertex_loads(with_positions(form, X), z, o.loads, o.rho_N_per_m2);
}

// The descent state: θ = log w, the loads of the pass and the network.
struct State {
  Eigen::VectorXd theta, p;
  double lo = -INFINITY, hi = INFINITY;  // bounds of θ
  Network n;
  int iterations = 0;
};

// The start: the least-squares diagrams' w (clamped to ε), blended in log space toward
// uniform force densities until Γ(w) does not fold (uniform w is Tutte's embedding: no fold
// for a convex fixed boundary); then the optimal scale (Eq. 15) on the loads of H over Γ(w).
// False (net filled, NotReachableInCompression, stop rule plan_collapses) when every w tried
// folds Γ (for supports on one line every w > 0 collapses Γ onto it).
bool start(Problem& pb, const FormDiagram& form, const TnaTopology& topo, const BestFitOptions& o, ThrustNetwork& net,
           State& st) {
  Eigen::VectorXd w0 = net.initial_reciprocal.w;
  const double mean = w0.size() ? w0.cwiseAbs().mean() : 0.0;
  if (!(w0.allFinite() && mean > 0)) w0 = Eigen::VectorXd::Ones(Eigen::Index(topo.edges.size()));
  w0 = w0.cwiseMax(o.min_force_density_rel * w0.cwiseAbs().mean());
  const Eigen::VectorXd th0 = w0.array().log().matrix();
  const Eigen::VectorXd thu = Eigen::VectorXd::Constant(th0.size(), th0.mean());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(topo.num_vertices);
  bool ok = false;
  for (double t : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    st.theta = (1 - t) * th0 + t * thu;
    if ((ok = pb.evaluate(st.theta.array().exp().matrix(), zero, st.n))) break;
  }
  if (!ok) {  // every w tried folds or collapses Γ: no horizontal equilibrium in compression
    net.status = FitStatus::NotReachableInCompression;
    net.stop_rule = "plan_collapses";
    const Eigen::VectorXd w = st.theta.array().exp().matrix();
    net.w = w;
    net.form = form.vertices;
    net.z = pb.z_fixed();
    net.loads = Eigen::VectorXd::Zero(topo.num_vertices);
    net.dual = Eigen::MatrixX2d::Zero(topo.num_dual_vertices, 2);
    return false;
  }
  pb.set_area_floor(st.n.X);
  if (!pb.evaluate(st.theta.array().exp().matrix(), zero, st.n)) throw SolverError("equilibrium fit: start below its own area floor");
  st.p = loads_of(form, st.n.X, st.n.s, o);
  const ScaleResult sc = optimal_scale(pb.solver(), topo, st.p, pb.z_fixed(), st.n.s);
  net.initial_scale_r = sc.r;
  net.scale_r = sc.r;
  // r <= 0: on this shape of w the target lies below what compression gives; the descent
  // still looks for another shape (at the unscaled w), the outcome is judged at the end.
  if (sc.reachable) st.theta.array() -= std::log(sc.r);
  const double wbar = st.theta.array().exp().mean();
  st.lo = std::log(o.min_force_density_bound * wbar);
  st.hi = std::log(o.max_force_density_bound * wbar);
  st.theta = st.theta.cwiseMax(st.lo).cwiseMin(st.hi);
  if (!pb.evaluate(st.theta.array().exp().matrix(), st.p, st.n)) throw SolverError("equilibrium fit: scaled start failed");
  return true;
}

// Conjugate gradients on (JᵀJ + μ I) x = b, matrix-free (`jtj` applies JᵀJ), from x = 0;
// stops at relative residual `tol` or `max_it` products (an inexact Newton step: any
// truncation is still a descent direction).
template <class Op>
Eigen::VectorXd conjugate_gradients(const Op& jtj, double mu, const Eigen::VectorXd& b, int max_it, double tol) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.size()), r = b, d = r;
  double rs = r.squaredNorm();
  const double stop = tol * tol * rs;
  for (int k = 0; k < max_it && rs > stop; ++k) {
    const Eigen::VectorXd Ad = jtj(d) + mu * d;
    const double dAd = d.dot(Ad);
    if (!(dAd > 0)) break;
    const double a = rs / dAd;
    x += a * d;
    r -= a * Ad;
    const double rs_new = r.squaredNorm();
    d = r + (rs_new / rs) * d;
    rs = rs_new;
  }
  return x;
}

// One descent pass at fixed loads: Levenberg–Marquardt on θ (Gauss–Newton model of
// E = |r(θ)|², step from matrix-free conjugate gradients), a step kept only when E itself
// drops (gain ratio above `armijo`), the damping μ adapted by Nielsen's rule. Returns the
// stop rule.
std::string descend_pass(Problem& pb, const TnaTopology& topo, const BestFitOptions& o, double diag, int pass,
                         const Progress& progress, ThrustNetwork& net, State& st) {
  const size_t nu = std::max<size_t>(1, topo.unsupported.size());
  const double zero_f = std::pow(kZeroResidual * diag, 2) * double(nu);
  int stalled = 0;
  double mu = -1.0, grow = 2.0;
  while (st.iterations < o.max_iterations) {
    if (st.n.f <= zero_f) return "zero_residual";
    const Eigen::VectorXd w = st.theta.array().exp().matrix();
    Eigen::VectorXd hx, hy;
    pb.slopes(st.n, hx, hy);
    const Eigen::VectorXd g = pb.vjp(w, st.n, hx, hy, pb.residual(st.n));  // ∇E / 2
    if (!(g.cwiseAbs().maxCoeff() > 0)) return "zero_gradient";
    // bounds lo <= θ <= hi: components at a bound that the gradient pushes outward are fixed
    // for this step (active set), the others take the Gauss-Newton step, then θ is clipped.
    Eigen::VectorXd free = Eigen::VectorXd::Ones(g.size());
    for (Eigen::Index e = 0; e < g.size(); ++e)
      if ((st.theta[e] <= st.lo + kTinyLog && g[e] > 0) || (st.theta[e] >= st.hi - kTinyLog && g[e] < 0)) free[e] = 0;
    auto jtj = [&](const Eigen::VectorXd& v) {
      const Eigen::VectorXd vf = v.cwiseProduct(free);
      const Eigen::VectorXd jv = pb.jvp(w, st.n, hx, hy, vf);
      Eigen::VectorXd out = pb.vjp(w, st.n, hx, hy, jv);
      return Eigen::VectorXd(out.cwiseProduct(free));
    };
    const Eigen::VectorXd gf = g.cwiseProduct(free);
    if (mu < 0) mu = o.initial_damping * pb.jvp(w, st.n, hx, hy, gf).squaredNorm() / std::max(gf.squaredNorm(), kTiny);
    Network trial;
    Eigen::VectorXd th_try;
    double step = 0.0;
    bool accepted = false;
    for (int t = 0; t < o.max_backtracks && !accepted; ++t) {
      Eigen::VectorXd delta = conjugate_gradients(jtj, mu, -gf, o.cg_iterations, o.cg_tolerance);
      delta *= std::min(1.0, kMaxLogStep / std::max(delta.cwiseAbs().maxCoeff(), kTiny));
      th_try = (st.theta + delta).cwiseMax(st.lo).cwiseMin(st.hi);
      delta = th_try - st.theta;
      const double predicted = -(2 * g.dot(delta) + pb.jvp(w, st.n, hx, hy, delta).squaredNorm());
      if (predicted > 0 && pb.evaluate(th_try.array().exp().matrix(), st.p, trial)) {
        const double gain = (st.n.f - trial.f) / predicted;
        if (gain > o.armijo && trial.f < st.n.f) {
          accepted = true;
          step = delta.cwiseAbs().maxCoeff();
          mu *= std::max(1.0 / 3.0, 1.0 - std::pow(2 * gain - 1, 3));
          grow = 2.0;
          break;
        }
      }
      mu *= grow;
      grow *= 2.0;
    }
    if (!accepted) return "stationary";
    const double improvement = (st.n.f - trial.f) / std::max(st.n.f, kTiny);
    st.theta = th_try;
    st.n = std::move(trial);
    ++st.iterations;
    net.trace.energy.push_back(st.n.f);
    net.trace.step.push_back(step);
    net.trace.pass.push_back(pass);
    if (progress) progress("best_fit", st.iterations, st.n.f);
    if (std::sqrt(st.n.fh / double(nu)) <= o.rms_height_tolerance_rel * diag) return "height_tolerance";
    stalled = improvement < o.stall_tolerance ? stalled + 1 : 0;
    if (stalled >= o.patience) return "relative_improvement";
  }
  return "iteration_cap";
}

// Max net horizontal reaction of a closed support group relative to the largest edge force.
double support_group_reaction(const TnaTopology& topo, const Eigen::MatrixX2d& X, const Eigen::VectorXd& w) {
  double fmax = kTiny, worst = 0.0;
  for (size_t e = 0; e < topo.edges.size(); ++e)
    fmax = std::max(fmax, w[Eigen::Index(e)] * (X.row(topo.edges[e][1]) - X.row(topo.edges[e][0])).norm());
  std::vector<int> group_of(topo.num_vertices, -1);
  for (size_t k = 0; k < topo.closed_support_groups.size(); ++k)
    for (int v : topo.closed_support_groups[k]) group_of[v] = int(k);
  std::vector<Eigen::RowVector2d> sum(topo.closed_support_groups.size(), Eigen::RowVector2d::Zero());
  for (size_t e = 0; e < topo.edges.size(); ++e) {
    const auto [i, j] = topo.edges[e];
    const Eigen::RowVector2d f = w[Eigen::Index(e)] * (X.row(j) - X.row(i));
    if (group_of[i] >= 0 && group_of[i] != group_of[j]) sum[group_of[i]] += f;
    if (group_of[j] >= 0 && group_of[j] != group_of[i]) sum[group_of[j]] -= f;
  }
  for (const auto& s : sum) worst = std::max(worst, s.norm() / fmax);
  return worst;
}

// Final loads = the loads of the final surface: the fixed point p = p(Γ, z) at the shape of
// w, with the thrust scale re-fitted each time (z = r a(p) + b, Eq. 15) so that the iteration
// cannot run away when the loads grow with the heights (a plain Picard iteration at fixed w
// diverges on steep barrels: failure mode 1 of notes/fit-failures). Counts into
// net.load_iterations; net.load_mismatch keeps what is left.
void consistent_loads(Problem& pb, const FormDiagram& form, const TnaTopology& topo, const BestFitOptions& o,
                      ThrustNetwork& net, State& st) {
  for (int k = 0; k < kConsistencyIterations; ++k) {
    const Eigen::VectorXd p_new = loads_of(form, st.n.X, st.n.z, o);
    net.load_mismatch = (p_new - st.p).cwiseAbs().maxCoeff() / std::max(st.p.cwiseAbs().maxCoeff(), kTiny);
    if (net.load_mismatch <= o.load_pass_tolerance) return;
    Network next;
    if (!pb.evaluate(st.theta.array().exp().matrix(), p_new, next)) return;
    const ScaleResult sc = optimal_scale(pb.solver(), topo, p_new, pb.z_fixed(), next.s);
    if (!sc.reachable) return;
    Eigen::VectorXd theta = st.theta;
    theta.array() -= std::log(sc.r);
    if (!pb.evaluate(theta.array().exp().matrix(), p_new, next)) return;
    st.theta = theta;
    st.p = p_new;
    st.n = std::move(next);
    ++net.load_iterations;
  }
}

// The network, its reciprocal Γ* (exact), the figures of the report, and the outcome.
void finish(Problem& pb, const FormDiagram& form, const TnaTopology& topo, const BestFitOptions& o,
            const Eigen::VectorXd& theta_start, ThrustNetwork& net, State& st) {
  const Eigen::VectorXd w = st.theta.array().exp().matrix();
  const Network& n = st.n;
  net.form = n.X;
  net.z = n.z;
  net.w = w;
  net.loads = st.p;
  net.dual = dual_from_force_densities(n.X, topo, w, Eigen::MatrixX2d::Zero(topo.num_dual_vertices, 2));
  net.iterations = st.iterations;
  net.scale_r *= std::exp(theta_start.mean() - st.theta.mean());
  net.final_energy = n.fh;
  net.max_plan_move = (n.X - pb.input_form()).rowwise().norm().maxCoeff();
  net.max_height_deviation = 0.0;
  for (int v : topo.unsupported) net.max_height_deviation = std::max(net.max_height_deviation, std::abs(n.z[v] - n.s[v]));
  net.gradient_norm = pb.gradient(w, n).cwiseAbs().maxCoeff();
  net.support_group_reaction = support_group_reaction(topo, n.X, w);

  ReciprocalResult& fr = net.final_reciprocal;
  fr.method = "equilibrium";
  fr.form = n.X;
  fr.dual = net.dual;
  fr.w = w;
  fr.iterations = st.iterations;
  const Eigen::VectorXd angles = edge_angles_deg(n.X, net.dual, topo);
  fr.max_angle_deg = angles.size() ? angles.maxCoeff() : 0.0;
  fr.mean_angle_deg = angles.size() ? angles.mean() : 0.0;
  fr.max_form_move = net.max_plan_move;
  fr.converged = true;

  ExactReciprocity& ex = net.exact;
  ex.w = w;
  ex.dual = net.dual;
  ex.min_w = w.minCoeff();
  double fmax = kTiny, res = 0.0;
  std::vector<Eigen::RowVector2d> sum(topo.num_vertices, Eigen::RowVector2d::Zero());
  for (size_t e = 0; e < topo.edges.size(); ++e) {
    const auto [i, j] = topo.edges[e];
    const Eigen::RowVector2d f = w[Eigen::Index(e)] * (n.X.row(j) - n.X.row(i));
    fmax = std::max(fmax, f.norm());
    sum[i] += f;
    sum[j] -= f;
  }
  for (int v : topo.unsupported) res = std::max(res, sum[v].norm());
  ex.horizontal_residual = res / fmax;
  ex.zero_force_edges = int((w.array() <= kZeroForce * w.maxCoeff()).count());

  const double diag = plan_diagonal(n.X);
  net.self_supporting = w.minCoeff() > 0;
  net.status = net.stop_rule == "iteration_cap" ? FitStatus::IterationCap : FitStatus::Converged;
  const double err = max_relative_residual(n.X, n.z, w, st.p, topo);
  if (!(err <= o.max_equilibrium_residual)) {
    net.status = FitStatus::Diverged;
    net.self_supporting = false;
    return;
  }
  if (!(net.max_height_deviation <= o.reach_tolerance_rel * diag && net.max_plan_move <= o.reach_tolerance_rel * diag))
    net.status = FitStatus::NotReachableInCompression;
  (void)form;
}

}  // namespace

double equilibrium_fit_energy(const FormDiagram& form, const TnaTopology& topo, const HeightField& target,
                              const Eigen::VectorXd& w, const Eigen::VectorXd& p, double plan_weight,
                              Eigen::VectorXd* grad_log_w, Eigen::MatrixX2d* form_out, Eigen::VectorXd* z_out,
                              double face_reference_scale) {
  Problem pb(form, topo, target, plan_weight);
  Network n;
  if (face_reference_scale > 0) pb.set_area_floor(form.vertices, face_reference_scale);
  if (!pb.evaluate(w, p, n)) return INFINITY;
  if (grad_log_w) *grad_log_w = pb.gradient(w, n);
  if (form_out) *form_out = n.X;
  if (z_out) *z_out = n.z;
  return n.f;
}

ThrustNetwork fit_equilibrium_network(const FormDiagram& form, const TnaTopology& topo, const HeightField& target,
                                      const BestFitOptions& o, const Progress& progress) {
  ThrustNetwork net;
  auto t0 = Clock::now();
  ReciprocalOptions initial = o.reciprocal;
  if (initial.direct_chunk == 0) initial.direct_chunk = o.initial_direct_chunk;
  net.initial_reciprocal = least_squares_diagrams(form, topo, initial_dual(form, topo), initial);
  if (progress) progress("reciprocal", net.initial_reciprocal.iterations, net.initial_reciprocal.max_angle_deg);
  net.time_reciprocal_s = seconds_since(t0);

  t0 = Clock::now();
  Problem pb(form, topo, target, o.plan_weight);
  State st;
  if (!start(pb, form, topo, o, net, st)) {
    net.time_best_fit_s = seconds_since(t0);
    return net;
  }
  const Eigen::VectorXd theta_start = st.theta;
  net.initial_energy = st.n.f;
  const double diag = std::max(plan_diagonal(form.vertices), kTiny);
  for (int pass = 0; pass < std::max(1, o.max_load_passes); ++pass) {
    net.stop_rule = descend_pass(pb, topo, o, diag, pass, progress, net, st);
    const Eigen::VectorXd p_new = loads_of(form, st.n.X, st.n.z, o);
    net.load_mismatch = (p_new - st.p).cwiseAbs().maxCoeff() / std::max(st.p.cwiseAbs().maxCoeff(), kTiny);
    net.load_iterations = pass + 1;
    if (net.load_mismatch <= o.load_pass_tolerance || st.iterations >= o.max_iterations) break;
    Network refreshed;
    if (!pb.evaluate(st.theta.array().exp().matrix(), p_new, refreshed)) break;
    st.p = p_new;
    st.n = std::move(refreshed);
  }
  net.time_best_fit_s = seconds_since(t0);

  t0 = Clock::now();
  consistent_loads(pb, form, topo, o, net, st);
  finish(pb, form, topo, o, theta_start, net, st);
  net.time_finish_s = seconds_since(t0);
  return net;
}

}  // namespace masonry::gen
