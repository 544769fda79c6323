#include "generator/tna/reciprocal.h"

#include <Eigen/QR>
#include <chrono>
#include <cmath>
#include <deque>

#include "generator/tna/spd.h"

namespace masonry::gen {
namespace {

using detail::SpdSolver;
using detail::SpMat;
using Clock = std::chrono::steady_clock;

constexpr double kDeg = 180.0 / M_PI;

Eigen::MatrixX2d form_edges(const Eigen::MatrixX2d& V, const TnaTopology& t) {
  Eigen::MatrixX2d E(t.edges.size(), 2);
  for (size_t e = 0; e < t.edges.size(); ++e) E.row(e) = V.row(t.edges[e][1]) - V.row(t.edges[e][0]);
  return E;
}

Eigen::MatrixX2d dual_edges(const Eigen::MatrixX2d& U, const TnaTopology& t) {
  Eigen::MatrixX2d E(t.edges.size(), 2);
  for (size_t e = 0; e < t.edges.size(); ++e) E.row(e) = U.row(t.dual_edges[e][0]) - U.row(t.dual_edges[e][1]);
  return E;
}

// Least squares for positions X (rows) given edge targets T: min Σ |X[b] - X[a] - T_e|^2
// over the free rows; pinned rows stay. Factor once (paper: matrices depend only on
// connectivity), back-substitute per call.
class EdgeLeastSquares {
 public:
  EdgeLeastSquares(int num_rows, const std::vector<std::array<int, 2>>& ab, const std::vector<char>& pinned)
      : ab_(ab), index_(num_rows, -1) {
    for (int i = 0; i < num_rows; ++i)
      if (!pinned[i]) index_[i] = free_++;
    std::vector<Eigen::Triplet<double>> trip;
    for (size_t e = 0; e < ab.size(); ++e) {
      if (index_[ab[e][0]] >= 0) trip.emplace_back(static_cast<int>(e), index_[ab[e][0]], -1.0);
      if (index_[ab[e][1]] >= 0) trip.emplace_back(static_cast<int>(e), index_[ab[e][1]], 1.0);
    }
    D_.resize(static_cast<int>(ab.size()), free_);
    D_.setFromTriplets(trip.begin(), trip.end());
    if (free_ > 0) {
      SpMat L = D_.transpose() * D_;
      if (!solver_.factorize(L)) throw SolverError("least-squares diagram matrix is singular (disconnected graph)");
    }
  }
  int free_count() const { return free_; }
  // Updates the free rows of X in place.
  void solve(const Eigen::MatrixX2d& T, Eigen::MatrixX2d& X) const {
    if (free_ == 0) return;
    Eigen::MatrixX2d R = T;
    for (size_t e = 0; e < ab_.size(); ++e) {  // move pinned contributions to the right side
      const auto [a, b] = ab_[e];
      if (index_[a] < 0) R.row(e) += X.row(a);
      if (index_[b] < 0) R.row(e) -= X.row(b);
    }
    const Eigen::MatrixXd Y = solver_.solve(D_.transpose() * R);
    for (size_t i = 0; i < index_.size(); ++i)
      if (index_[i] >= 0) X.row(i) = Y.row(index_[i]);
  }
  Eigen::VectorXd gather(const Eigen::MatrixX2d& X) const {
    Eigen::VectorXd v(2 * free_);
    for (size_t i = 0; i < index_.size(); ++i)
      if (index_[i] >= 0) v[index_[i]] = X(i, 0), v[free_ + index_[i]] = X(i, 1);
    return v;
  }
  void scatter(const Eigen::VectorXd& v, Eigen::MatrixX2d& X) const {
    for (size_t i = 0; i < index_.size(); ++i)
      if (index_[i] >= 0) X(i, 0) = v[index_[i]], X(i, 1) = v[free_ + index_[i]];
  }
  int solves() const { return solver_.solves; }

 private:
  std::vector<std::array<int, 2>> ab_;
  std::vector<int> index_;
  int free_ = 0;
  SpMat D_;
  SpdSolver solver_;
};

std::vector<std::array<int, 2>> dual_ab(const TnaTopology& t) {
  std::vector<std::array<int, 2>> ab(t.edges.size());
  for (size_t e = 0; e < t.edges.size(); ++e) ab[e] = {t.dual_edges[e][1], t.dual_edges[e][0]};  // U[l] - U[r]
  return ab;
}

std::vector<char> dual_pinned(const TnaTopology& t) {
  std::vector<char> p(t.num_dual_vertices, 0);
  for (int v : t.dual_pins) p[v] = 1;
  return p;
}

Eigen::MatrixX2d unit_rows(const Eigen::MatrixX2d& E) {
  Eigen::MatrixX2d D = E;
  for (Eigen::Index i = 0; i < E.rows(); ++i) {
    const double n = E.row(i).norm();
    if (n > 0) D.row(i) /= n;
  }
  return D;
}

// The paper's iteration map (Eq. 11-12, or Eq. 22 when `w_target` is given).
struct PaperMap {
  const TnaTopology& topo;
  const EdgeLeastSquares& form_ls;
  const EdgeLeastSquares& dual_ls;
  double beta;
  bool move_form;
  const Eigen::VectorXd* w_target;
  void apply(Eigen::MatrixX2d& V, Eigen::MatrixX2d& U) const {
    const Eigen::MatrixX2d E = form_edges(V, topo), S = dual_edges(U, topo);
    const Eigen::MatrixX2d d = unit_rows(E), ds = unit_rows(S);
    Eigen::MatrixX2d t = (1.0 - beta) * d + beta * ds;
    t = unit_rows(t);
    const Eigen::VectorXd len = E.rowwise().norm();
    Eigen::VectorXd len_star = S.rowwise().norm();
    if (w_target) len_star = len.cwiseProduct(*w_target);
    if (move_form) form_ls.solve(t.array().colwise() * len.array(), V);
    dual_ls.solve(t.array().colwise() * len_star.array(), U);
  }
};

void finish(ReciprocalResult& r, const TnaTopology& topo, const Eigen::MatrixX2d& V0, double tol,
            Clock::time_point t0) {
  const Eigen::VectorXd a = edge_angles_deg(r.form, r.dual, topo);
  r.max_angle_deg = a.size() ? a.maxCoeff() : 0.0;
  r.mean_angle_deg = a.size() ? a.mean() : 0.0;
  r.converged = r.max_angle_deg <= tol;
  r.w = force_densities(r.form, r.dual, topo);
  r.max_form_move = (r.form - V0).rowwise().norm().maxCoeff();
  r.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
}

// Γ* parallel to a fixed Γ: u <- argmin |N u|^2 + μ |u - u_k|^2, N: cross(d_e, e*_e) = 0.
class DirectDualSolver {
 public:
  DirectDualSolver(const Eigen::MatrixX2d& V, const TnaTopology& t) : topo_(t), index_(t.num_dual_vertices, -1) {
    const auto pinned = dual_pinned(t);
    for (int i = 0; i < t.num_dual_vertices; ++i)
      if (!pinned[i]) index_[i] = free_++;
    d_ = unit_rows(form_edges(V, t));
    std::vector<Eigen::Triplet<double>> trip;
    for (size_t e = 0; e < t.edges.size(); ++e) {
      const int l = t.dual_edges[e][0], r = t.dual_edges[e][1];
      const double dx = d_(e, 0), dy = d_(e, 1);
      // cross(d, U[l] - U[r]) = dx (Uy_l - Uy_r) - dy (Ux_l - Ux_r)
      auto add = [&](int v, double s) {
        if (index_[v] < 0) return;
        trip.emplace_back(static_cast<int>(e), index_[v], -dy * s);
        trip.emplace_back(static_cast<int>(e), free_ + index_[v], dx * s);
      };
      add(l, 1.0);
      add(r, -1.0);
    }
    N_.resize(static_cast<int>(t.edges.size()), 2 * free_);
    N_.setFromTriplets(trip.begin(), trip.end());
    SpMat A = N_.transpose() * N_;
    double mean_diag = 0.0;
    for (int i = 0; i < A.rows(); ++i) mean_diag += A.coeff(i, i);
    mu_ = 1e-10 * std::max(mean_diag / std::max<Eigen::Index>(1, A.rows()), 1e-300);
    SpMat I(A.rows(), A.cols());
    I.setIdentity();
    A += mu_ * I;
    if (free_ > 0 && !solver_.factorize(A)) throw SolverError("parallelity normal matrix not SPD");
  }
  void step(Eigen::MatrixX2d& U) const {
    if (free_ == 0) return;
    Eigen::VectorXd u(2 * free_), n0 = Eigen::VectorXd::Zero(N_.rows());
    for (int i = 0; i < topo_.num_dual_vertices; ++i)
      if (index_[i] >= 0) u[index_[i]] = U(i, 0), u[free_ + index_[i]] = U(i, 1);
    for (size_t e = 0; e < topo_.edges.size(); ++e) {  // pinned dual vertices: constant terms
      const int l = topo_.dual_edges[e][0], r = topo_.dual_edges[e][1];
      Eigen::Vector2d c = Eigen::Vector2d::Zero();
      if (index_[l] < 0) c += U.row(l).transpose();
      if (index_[r] < 0) c -= U.row(r).transpose();
      n0[e] = d_(e, 0) * c.y() - d_(e, 1) * c.x();
    }
    const Eigen::VectorXd x = solver_.solve(mu_ * u - N_.transpose() * n0);
    for (int i = 0; i < topo_.num_dual_vertices; ++i)
      if (index_[i] >= 0) U(i, 0) = x[index_[i]], U(i, 1) = x[free_ + index_[i]];
  }
  int solves() const { return solver_.solves; }

 private:
  const TnaTopology& topo_;
  std::vector<int> index_;
  int free_ = 0;
  Eigen::MatrixX2d d_;
  SpMat N_;
  double mu_ = 0.0;
  SpdSolver solver_;
};

double dual_size(const Eigen::MatrixX2d& U, const TnaTopology& t) { return dual_edges(U, t).rowwise().norm().sum(); }

// Paper iterations (optionally Anderson-accelerated) until the angle tolerance.
void run_paper(ReciprocalResult& r, const TnaTopology& topo, const FormDiagram& form, const ReciprocalOptions& o,
               int budget) {
  EdgeLeastSquares form_ls(topo.num_vertices, topo.edges, form.pinned);
  EdgeLeastSquares dual_ls(topo.num_dual_vertices, dual_ab(topo), dual_pinned(topo));
  const bool move_form = o.move_form && form_ls.free_count() > 0;
  PaperMap map{topo, form_ls, dual_ls, o.beta, move_form, nullptr};
  auto gather = [&](const Eigen::MatrixX2d& V, const Eigen::MatrixX2d& U) {
    Eigen::VectorXd a = form_ls.gather(V), b = dual_ls.gather(U);
    Eigen::VectorXd x(a.size() + b.size());
    x << a, b;
    return x;
  };
  auto scatter = [&](const Eigen::VectorXd& x, Eigen::MatrixX2d& V, Eigen::MatrixX2d& U) {
    const Eigen::Index na = 2 * form_ls.free_count();
    form_ls.scatter(x.head(na), V);
    dual_ls.scatter(x.tail(x.size() - na), U);
  };
  std::deque<Eigen::VectorXd> dX, dF;
  Eigen::VectorXd x_prev, f_prev;
  const int m = o.anderson_depth;
  double best_angle = INFINITY;
  for (int it = 0; it < budget; ++it) {
    const Eigen::VectorXd a = edge_angles_deg(r.form, r.dual, topo);
    const double amax = a.size() ? a.maxCoeff() : 0.0;
    if (amax <= o.max_angle_deg) break;
    if (m > 0 && amax > 10.0 * best_angle) {  // Anderson safeguard: restart history
      dX.clear();
      dF.clear();
      x_prev.resize(0);
    }
    best_angle = std::min(best_angle, amax);
    const Eigen::VectorXd x = gather(r.form, r.dual);
    Eigen::MatrixX2d V = r.form, U = r.dual;
    map.apply(V, U);
    ++r.iterations;
    if (m == 0) {
      r.form = V;
      r.dual = U;
      continue;
    }
    const Eigen::VectorXd gx = gather(V, U), f = gx - x;
    if (x_prev.size()) {
      dX.push_back(x - x_prev);
      dF.push_back(f - f_prev);
      if (static_cast<int>(dX.size()) > m) dX.pop_front(), dF.pop_front();
    }
    x_prev = x;
    f_prev = f;
    Eigen::VectorXd xn = gx;
    if (!dF.empty()) {
      Eigen::MatrixXd Fm(f.size(), dF.size()), Gm(f.size(), dF.size());
      for (size_t k = 0; k < dF.size(); ++k) Fm.col(k) = dF[k], Gm.col(k) = dX[k] + dF[k];
      const Eigen::VectorXd gamma = Fm.colPivHouseholderQr().solve(f);
      if (gamma.allFinite()) xn = gx - Gm * gamma;
    }
    scatter(xn, r.form, r.dual);
  }
  r.solves += form_ls.solves() + dual_ls.solves();
  r.factorizations += 2;
}

}  // namespace

Eigen::VectorXd edge_angles_deg(const Eigen::MatrixX2d& V, const Eigen::MatrixX2d& U, const TnaTopology& topo) {
  const Eigen::MatrixX2d E = form_edges(V, topo), S = dual_edges(U, topo);
  Eigen::VectorXd a(E.rows());
  const double smax = S.rows() ? S.rowwise().norm().maxCoeff() : 0.0;
  for (Eigen::Index e = 0; e < E.rows(); ++e) {
    const double c = E(e, 0) * S(e, 1) - E(e, 1) * S(e, 0), d = E.row(e).dot(S.row(e));
    // a zero-force edge (|e*| = 0, allowed by Eq. 2) has no direction to compare
    a[e] = S.row(e).norm() <= 1e-9 * smax ? 0.0 : std::atan2(std::abs(c), d) * kDeg;
  }
  return a;
}

Eigen::VectorXd force_densities(const Eigen::MatrixX2d& V, const Eigen::MatrixX2d& U, const TnaTopology& topo) {
  const Eigen::MatrixX2d E = form_edges(V, topo), S = dual_edges(U, topo);
  return (E.cwiseProduct(S).rowwise().sum()).cwiseQuotient(E.rowwise().squaredNorm());
}

ReciprocalResult least_squares_diagrams(const FormDiagram& form, const TnaTopology& topo,
                                        const Eigen::MatrixX2d& dual0, const ReciprocalOptions& o) {
  const auto t0 = Clock::now();
  ReciprocalResult r;
  r.form = form.vertices;
  r.dual = dual0;
  if (o.method == ReciprocalOptions::Method::Paper) {
    r.method = o.anderson_depth > 0 ? "paper+anderson" : "paper";
    run_paper(r, topo, form, o, o.max_iterations);
    finish(r, topo, form.vertices, o.max_angle_deg, t0);
    return r;
  }
  r.method = "direct";
  auto guarded_direct = [&](int passes) {
    DirectDualSolver ds(r.form, topo);
    ++r.factorizations;
    for (int p = 0; p < passes; ++p) {
      const double before = edge_angles_deg(r.form, r.dual, topo).maxCoeff();
      if (before <= 1e-6 * o.max_angle_deg) break;
      Eigen::MatrixX2d U = r.dual;
      ds.step(U);
      const double after = edge_angles_deg(r.form, U, topo).maxCoeff();
      // reject a step that collapses Γ* (Γ has no reciprocal) or does not improve
      if (dual_size(U, topo) < 0.25 * dual_size(r.dual, topo) || !(after < before)) break;
      r.dual = U;
      ++r.iterations;
    }
    r.solves += ds.solves();
  };
  guarded_direct(3);
  if (edge_angles_deg(r.form, r.dual, topo).maxCoeff() > o.max_angle_deg) {
    // Γ alone has no reciprocal: paper steps move the form, in chunks; after each chunk the
    // direct solve on the moved form usually closes the last angles at once (the paper
    // iteration alone stalls near the tolerance: 20,000 iterations on the Teaser's Γ+).
    ReciprocalOptions po = o;
    po.anderson_depth = o.anderson_depth > 0 ? o.anderson_depth : 5;
    r.method = "direct+paper";
    const int chunk = o.direct_chunk > 0 ? o.direct_chunk : o.max_iterations;
    for (int done = 0; done < o.max_iterations; done += chunk) {
      run_paper(r, topo, form, po, std::min(chunk, o.max_iterations - done));
      // try the direct solve on the moved form; keep it only when it closes the angles in
      // compression, else continue the paper iteration from where it was
      const Eigen::MatrixX2d dual_before = r.dual;
      const int it_before = r.iterations;
      guarded_direct(3);
      const Eigen::VectorXd wd = force_densities(r.form, r.dual, topo);
      if (edge_angles_deg(r.form, r.dual, topo).maxCoeff() <= o.max_angle_deg &&
          wd.minCoeff() >= -1e-9 * std::max(wd.cwiseAbs().maxCoeff(), 1e-300))
        break;
      r.dual = dual_before;
      r.iterations = it_before;
      if (edge_angles_deg(r.form, r.dual, topo).maxCoeff() <= o.max_angle_deg) break;
    }
  }
  if (force_densities(r.form, r.dual, topo).minCoeff() < 0) {
    // the parallel solve produced tension (e.g. straight open edges need zero-force edges):
    // nearest compression-only equilibrium of this Γ
    const ExactReciprocity ex = make_exactly_reciprocal(r.form, topo, force_densities(r.form, r.dual, topo), true);
    if (ex.min_w >= -1e-9 * ex.w.cwiseAbs().maxCoeff()) {
      r.dual = ex.dual;
      r.method += "+compression";
      r.solves += ex.projection_iterations;
    }
  }
  finish(r, topo, form.vertices, o.max_angle_deg, t0);
  return r;
}

struct LsdStepper::Impl {
  const TnaTopology& topo;
  EdgeLeastSquares form_ls, dual_ls;
  Impl(const FormDiagram& form, const TnaTopology& t)
      : topo(t), form_ls(t.num_vertices, t.edges, form.pinned), dual_ls(t.num_dual_vertices, dual_ab(t), dual_pinned(t)) {}
};

LsdStepper::LsdStepper(const FormDiagram& form, const TnaTopology& topo) : impl_(std::make_unique<Impl>(form, topo)) {}
LsdStepper::~LsdStepper() = default;

void LsdStepper::step(Eigen::MatrixX2d& V, Eigen::MatrixX2d& U, const Eigen::VectorXd* w_target, double beta,
                      bool move_form) const {
  PaperMap map{impl_->topo, impl_->form_ls, impl_->dual_ls, beta, move_form && impl_->form_ls.free_count() > 0,
               w_target};
  map.apply(V, U);
}

Eigen::SparseMatrix<double> horizontal_equilibrium_matrix(const Eigen::MatrixX2d& V, const TnaTopology& topo) {
  const int nu = static_cast<int>(topo.unsupported.size());
  std::vector<int> row(topo.num_vertices, -1);
  for (int u = 0; u < nu; ++u) row[topo.unsupported[u]] = u;
  int k = nu;
  for (const auto& group : topo.closed_support_groups) {  // one row pair per group: net reaction 0
    for (int v : group) row[v] = k;
    ++k;
  }
  std::vector<Eigen::Triplet<double>> trip;
  for (size_t e = 0; e < topo.edges.size(); ++e) {
    const auto [i, j] = topo.edges[e];
    const Eigen::Vector2d d = V.row(j) - V.row(i);
    const int ri = row[i], rj = row[j];
    if (ri >= 0) trip.emplace_back(ri, static_cast<int>(e), d.x()), trip.emplace_back(k + ri, static_cast<int>(e), d.y());
    if (rj >= 0) trip.emplace_back(rj, static_cast<int>(e), -d.x()), trip.emplace_back(k + rj, static_cast<int>(e), -d.y());
  }
  SpMat A(2 * k, static_cast<int>(topo.edges.size()));
  A.setFromTriplets(trip.begin(), trip.end());
  return A;
}

Eigen::MatrixX2d dual_from_force_densities(const Eigen::MatrixX2d& V, const TnaTopology& topo,
                                           const Eigen::VectorXd& w, const Eigen::MatrixX2d& dual_ref) {
  EdgeLeastSquares ls(topo.num_dual_vertices, dual_ab(topo), dual_pinned(topo));
  Eigen::MatrixX2d U = dual_ref;
  const Eigen::MatrixX2d T = form_edges(V, topo).array().colwise() * w.array();
  ls.solve(T, U);
  return U;
}

ExactReciprocity make_exactly_reciprocal(const Eigen::MatrixX2d& V, const TnaTopology& topo,
                                         const Eigen::VectorXd& w0, bool nonnegative, int max_projections) {
  ExactReciprocity out;
  const SpMat A = horizontal_equilibrium_matrix(V, topo);
  const Eigen::VectorXd len = form_edges(V, topo).rowwise().norm();
  Eigen::VectorXd w = w0;
  if (A.rows() > 0) {
    // P_null(x) = x - A^T (A A^T + δI)^{-1} A x, refined: exact on the well-conditioned part of
    // A_h; near-mechanism directions (σ² < δ) are left as they are, so the input must already
    // be close to equilibrium (a converged least-squares diagram).
    SpMat AAt = A * A.transpose();
    double mean_diag = 0.0;
    for (int i = 0; i < AAt.rows(); ++i) mean_diag += AAt.coeff(i, i);
    mean_diag /= std::max<Eigen::Index>(1, AAt.rows());
    SpMat I(AAt.rows(), AAt.cols());
    I.setIdentity();
    AAt += 1e-14 * mean_diag * I;
    SpdSolver chol;
    if (!chol.factorize(AAt)) throw SolverError("horizontal equilibrium normal matrix not SPD");
    // Refinement to round-off relative to the input forces; near-mechanism directions (σ² < δ)
    // are left as they are (projecting them exactly would collapse w on near-mechanisms).
    const double force_scale = std::max((len.array() * w0.array().abs()).maxCoeff(), 1e-300);
    auto project = [&](const Eigen::VectorXd& x) {
      Eigen::VectorXd y = x;
      for (int r = 0; r < 20; ++r) {
        const Eigen::VectorXd res = A * y;
        if (res.cwiseAbs().maxCoeff() <= 1e-16 * force_scale) break;
        y -= A.transpose() * chol.solve(res).col(0);
      }
      return y;
    };
    w = project(w0);
    const double tol = 1e-12 * std::max(w.cwiseAbs().maxCoeff(), 1e-300);
    if (nonnegative && w.minCoeff() < -tol) {
      // Dykstra: subspace {A w = 0} and orthant {w >= 0}; the iterate y stays in equilibrium.
      Eigen::VectorXd x = w0.cwiseMax(0.0), q = Eigen::VectorXd::Zero(w0.size()), y = w;
      for (int it = 0; it < max_projections; ++it) {
        y = project(x);
        ++out.projection_iterations;
        if (y.minCoeff() >= -tol) break;
        const Eigen::VectorXd xn = (y + q).cwiseMax(0.0);
        q = y + q - xn;
        x = xn;
      }
      w = y;
    }
  }
  out.w = w;
  const double final_scale = std::max((len.array() * w.array().abs()).maxCoeff(), 1e-300);
  out.horizontal_residual = A.rows() ? (A * w).cwiseAbs().maxCoeff() / final_scale : 0.0;
  out.max_correction = (w - w0).cwiseAbs().maxCoeff() / std::max(w0.cwiseAbs().maxCoeff(), 1e-300);
  out.min_w = w.size() ? w.minCoeff() : 0.0;
  const double wmax = w.size() ? w.cwiseAbs().maxCoeff() : 0.0;
  for (Eigen::Index e = 0; e < w.size(); ++e) out.zero_force_edges += std::abs(w[e]) <= 1e-9 * wmax;
  out.dual = dual_from_force_densities(V, topo, w, Eigen::MatrixX2d::Zero(topo.num_dual_vertices, 2));
  return out;
}

}  // namespace masonry::gen
