#include "verify/rbe_ipm.h"

#include <suitesparse/cholmod.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>

namespace masonry::verify::ipm {

using Eigen::Vector3d;
using Eigen::VectorXd;

const char* to_string(Status s) {
  switch (s) {
    case Status::Optimal: return "optimal";
    case Status::PrimalInfeasible: return "primal_infeasible";
    case Status::DualInfeasible: return "dual_infeasible";
    case Status::Stalled: return "stalled";
  }
  return "?";
}

void StructuredLp::multiply(const VectorXd& x, VectorXd& Ax) const {
  Ax.setZero(rows);
  for (const Point& p : points) {
    Vector3d f = Vector3d::Zero();
    for (int j = p.first; j < p.first + p.count; ++j) f += x[j] * direction[size_t(j)];
    Ax.segment<3>(6 * p.a) += f;
    Ax.segment<3>(6 * p.a + 3) += p.ra.cross(f);
    if (p.b >= 0) {
      Ax.segment<3>(6 * p.b) -= f;
      Ax.segment<3>(6 * p.b + 3) -= p.rb.cross(f);
    }
  }
  const int n0 = point_columns();
  for (size_t e = 0; e < extra.size(); ++e)
    for (const auto& [r, v] : extra[e]) Ax[r] += v * x[n0 + static_cast<int>(e)];
}

void StructuredLp::multiply_transpose(const VectorXd& y, VectorXd& ATy) const {
  ATy.resize(columns());
  for (const Point& p : points) {
    // [g; r × g] · [y_F; y_M] = g · (y_F + y_M × r)
    Vector3d w = y.segment<3>(6 * p.a) + Vector3d(y.segment<3>(6 * p.a + 3)).cross(p.ra);
    if (p.b >= 0) w -= y.segment<3>(6 * p.b) + Vector3d(y.segment<3>(6 * p.b + 3)).cross(p.rb);
    for (int j = p.first; j < p.first + p.count; ++j) ATy[j] = direction[size_t(j)].dot(w);
  }
  const int n0 = point_columns();
  for (size_t e = 0; e < extra.size(); ++e) {
    double s = 0;
    for (const auto& [r, v] : extra[e]) s += v * y[r];
    ATy[n0 + static_cast<int>(e)] = s;
  }
}

namespace {

// MASONRY_IPM_TRACE=1: one line per iteration on stderr (residuals, μ, steps)
bool trace() { return std::getenv("MASONRY_IPM_TRACE") != nullptr; }

constexpr int kDenseColumn = 64;  // explicit columns with more entries go by Sherman–Morrison–Woodbury

// The normal equations M = A Θ Aᵀ: CHOLMOD's factor of C Cᵀ + β I (C from the points and the
// sparse explicit columns), dense explicit columns by Woodbury, one step of iterative refinement
// against the exact operator.
class NormalEquations {
 public:
  explicit NormalEquations(const StructuredLp& lp) : lp_(lp) {
    cholmod_start(&cm_);
    cm_.print = 0;
    const int n0 = lp.point_columns();
    for (size_t e = 0; e < lp.extra.size(); ++e)
      (static_cast<int>(lp.extra[e].size()) > kDenseColumn ? dense_ : sparse_).push_back(n0 + static_cast<int>(e));
    // pattern of C: three columns per point (its rows on a, then b), then the sparse extras
    size_t nnz = 0;
    for (const auto& p : lp.points) nnz += 3 * (p.b >= 0 ? 12 : 6);
    for (int e : sparse_) nnz += lp.extra[size_t(e - n0)].size();
    const size_t ncol = 3 * lp.points.size() + sparse_.size();
    C_ = cholmod_allocate_sparse(size_t(lp.rows), ncol, nnz, 1, 1, 0, CHOLMOD_REAL, &cm_);
    if (!C_) throw std::runtime_error("CHOLMOD: out of memory");
    int* Cp = static_cast<int*>(C_->p);
    int* Ci = static_cast<int*>(C_->i);
    int k = 0, col = 0;
    for (const auto& p : lp.points) {
      int blocks[2] = {p.a, p.b};
      if (p.b >= 0 && p.b < p.a) std::swap(blocks[0], blocks[1]);
      for (int q = 0; q < 3; ++q) {
        Cp[col++] = k;
        for (int s = 0; s < 2; ++s)
          if (blocks[s] >= 0)
            for (int r = 0; r < 6; ++r) Ci[k++] = 6 * blocks[s] + r;
      }
    }
    for (int e : sparse_) {
      Cp[col++] = k;
      auto entries = lp.extra[size_t(e - n0)];
      std::sort(entries.begin(), entries.end());
      for (const auto& [r, v] : entries) Ci[k++] = r;
    }
    Cp[col] = k;
    L_ = cholmod_analyze(C_, &cm_);
    if (!L_) throw std::runtime_error("CHOLMOD: analysis failed");
  }
  ~NormalEquations() {
    cholmod_free_factor(&L_, &cm_);
    cholmod_free_sparse(&C_, &cm_);
    cholmod_finish(&cm_);
  }
  NormalEquations(const NormalEquations&) = delete;
  NormalEquations& operator=(const NormalEquations&) = delete;

  /// Factors A Θ Aᵀ; false when CHOLMOD cannot (after raising the regularisation).
  bool factor(const VectorXd& theta) {
    theta_ = theta;
    double* Cx = static_cast<double*>(C_->x);
    int k = 0;
    double dmax = 0;
    for (const auto& p : lp_.points) {
      Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
      for (int j = p.first; j < p.first + p.count; ++j) S.noalias() += theta[j] * direction(j) * direction(j).transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(S);
      const Eigen::Matrix3d R = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
      dmax = std::max(dmax, S.trace());
      const int blocks[2] = {p.b >= 0 && p.b < p.a ? p.b : p.a, p.b >= 0 && p.b < p.a ? p.a : p.b};
      for (int q = 0; q < 3; ++q) {
        const Vector3d l = R.col(q);
        for (int blk : blocks) {
          if (blk < 0) continue;
          const double sg = blk == p.a ? 1.0 : -1.0;
          const Vector3d m = (blk == p.a ? p.ra : p.rb).cross(l);
          for (int r = 0; r < 3; ++r) Cx[k++] = sg * l[r];
          for (int r = 0; r < 3; ++r) Cx[k++] = sg * m[r];
        }
      }
    }
    const int n0 = lp_.point_columns();
    for (int e : sparse_) {
      auto entries = lp_.extra[size_t(e - n0)];
      std::sort(entries.begin(), entries.end());
      for (const auto& [r, v] : entries) Cx[k++] = std::sqrt(theta[e]) * v;
    }
    for (int attempt = 0; attempt < 8; ++attempt) {
      beta_ = std::max(dmax, 1e-300) * 1e-14 * std::pow(100.0, attempt);
      double beta[2] = {beta_, 0.0};
      cholmod_factorize_p(C_, beta, nullptr, 0, L_, &cm_);
      ++factorizations;
      if (cm_.status == CHOLMOD_OK && L_->minor == L_->n) break;
      if (trace()) std::fprintf(stderr, "      factor attempt %d failed (status %d, minor %d of %d)\n", attempt, cm_.status, int(L_->minor), int(L_->n));
      if (attempt == 7) return false;
    }
    // Woodbury for the dense columns: K = Θ_d⁻¹ + A_dᵀ M_s⁻¹ A_d, W = M_s⁻¹ A_d
    const int nd = static_cast<int>(dense_.size());
    W_.resize(lp_.rows, nd);
    K_.resize(nd, nd);
    for (int d = 0; d < nd; ++d) {
      VectorXd a = VectorXd::Zero(lp_.rows);
      for (const auto& [r, v] : lp_.extra[size_t(dense_[size_t(d)] - n0)]) a[r] = v;
      W_.col(d) = sparse_solve(a);
    }
    for (int d = 0; d < nd; ++d)
      for (int e = 0; e < nd; ++e) {
        double s = 0;
        for (const auto& [r, v] : lp_.extra[size_t(dense_[size_t(d)] - n0)]) s += v * W_(r, e);
        K_(d, e) = s + (d == e ? 1.0 / std::max(theta[dense_[size_t(d)]], 1e-300) : 0.0);
      }
    if (nd) Kf_.compute(K_);
    return true;
  }

  /// M⁻¹ r by conjugate gradients on the exact A Θ Aᵀ, preconditioned by the regularised factor
  /// (near the end Θ spans ~30 orders of magnitude: plain refinement stalls at 1e-3, CG does not).
  VectorXd solve(const VectorXd& r) {
    VectorXd x = solve_once(r);
    VectorXd res = r - apply(x);
    const double goal = 1e-14 * r.norm();
    VectorXd zr = solve_once(res), d = zr;
    double rz = res.dot(zr);
    for (int it = 0; it < 25 && res.norm() > goal && rz > 0; ++it) {
      const VectorXd Md = apply(d);
      const double dMd = d.dot(Md);
      if (!(dMd > 0)) break;
      const double alpha = rz / dMd;
      x += alpha * d, res -= alpha * Md;
      ++cg_iterations;
      zr = solve_once(res);
      const double rz_next = res.dot(zr);
      d = zr + (rz_next / rz) * d;
      rz = rz_next;
    }
    return x;
  }

  const VectorXd& theta() const { return theta_; }
  int factorizations = 0;
  long cg_iterations = 0;

 private:
  const Vector3d& direction(int j) const { return lp_.direction[size_t(j)]; }

  VectorXd apply(const VectorXd& v) const {
    VectorXd t, out;
    lp_.multiply_transpose(v, t);
    t.array() *= theta_.array();
    lp_.multiply(t, out);
    return out;
  }

  VectorXd sparse_solve(const VectorXd& r) {
    cholmod_dense* B = cholmod_allocate_dense(size_t(lp_.rows), 1, size_t(lp_.rows), CHOLMOD_REAL, &cm_);
    std::copy(r.data(), r.data() + r.size(), static_cast<double*>(B->x));
    cholmod_dense* X = cholmod_solve(CHOLMOD_A, L_, B, &cm_);
    VectorXd x = Eigen::Map<VectorXd>(static_cast<double*>(X->x), lp_.rows);
    cholmod_free_dense(&B, &cm_);
    cholmod_free_dense(&X, &cm_);
    return x;
  }

  VectorXd solve_once(const VectorXd& r) {
    VectorXd x = sparse_solve(r);
    if (!dense_.empty()) {
      const int n0 = lp_.point_columns();
      VectorXd s(static_cast<int>(dense_.size()));
      for (size_t d = 0; d < dense_.size(); ++d) {
        double acc = 0;
        for (const auto& [row, v] : lp_.extra[size_t(dense_[d] - n0)]) acc += v * x[row];
        s[static_cast<int>(d)] = acc;
      }
      x -= W_ * Kf_.solve(s);
    }
    return x;
  }

  const StructuredLp& lp_;
  cholmod_common cm_{};
  cholmod_sparse* C_ = nullptr;
  cholmod_factor* L_ = nullptr;
  std::vector<int> sparse_, dense_;
  VectorXd theta_;
  double beta_ = 0;
  Eigen::MatrixXd W_, K_;
  Eigen::PartialPivLU<Eigen::MatrixXd> Kf_;
};

double max_step(const VectorXd& v, const VectorXd& dv) {
  double a = 1e300;
  for (int i = 0; i < v.size(); ++i)
    if (dv[i] < 0) a = std::min(a, -v[i] / dv[i]);
  return a;
}

}  // namespace

namespace {

void check_dimensions(const StructuredLp& lp) {
  const int n = lp.columns(), m = lp.rows;
  if (lp.b.size() != m || lp.c.size() != n || m <= 0 || n <= 0) throw std::invalid_argument("ipm: inconsistent LP dimensions");
  for (const auto& p : lp.points)
    if (p.a < 0 || 6 * p.a + 5 >= m || 6 * p.b + 5 >= m || p.first < 0 || p.first + p.count > lp.point_columns())
      throw std::invalid_argument("ipm: a contact point refers to rows or columns outside the LP");
}

// The primal polish: the Θ-weighted least-change correction dx = Θ Aᵀ (A Θ Aᵀ)⁻¹ (b − A x) with
// the last factorisation (variables near zero have θ ~ 0 and barely move), taken when it keeps
// 0 ≤ x ≤ u and lowers the residual: the end game's primal residual (up to 1e-6) falls to ~1e-12,
// and the load factor is then that of an equilibrium, not of an iterate.
void polish(const StructuredLp& lp, NormalEquations& ne, const VectorXd& u, Result& res) {
  VectorXd Ax, dx;
  const double nb = 1 + lp.b.lpNorm<Eigen::Infinity>();
  for (int pass = 0; pass < 3; ++pass) {
    lp.multiply(res.x, Ax);
    const VectorXd rp = lp.b - Ax;
    const double before = rp.lpNorm<Eigen::Infinity>() / nb;
    if (before <= 1e-12) break;
    lp.multiply_transpose(ne.solve(rp), dx);
    dx.array() *= ne.theta().array();
    VectorXd x = res.x + dx;
    if (trace())
      std::fprintf(stderr, "ipm polish %d: residual %.2e, min x + dx %.2e, max dx/x %.2e\n", pass, before, x.minCoeff(),
                   dx.cwiseQuotient(res.x.cwiseMax(1e-300)).cwiseAbs().maxCoeff());
    if ((x.array() < 0).any() || (x.array() > u.array()).any()) break;
    lp.multiply(x, Ax);
    const double after = (lp.b - Ax).lpNorm<Eigen::Infinity>() / nb;
    if (!(after < before)) break;
    res.x = std::move(x);
    res.primal_residual = after;
    res.objective = lp.c.dot(res.x);
  }
}

// Near the end Θ spans ~30 orders of magnitude and the primal residual can rise again (1e-8 →
// 1e-6) just as the gap closes: the iterate that best meets the tolerances is kept, and taken
// when the method stalls if its primal residual is within `acceptable_primal_residual`.
struct BestIterate {
  double score = INFINITY;
  Result r;
  void offer(const Result& cur, const VectorXd& x, const VectorXd& y, double obj) {
    const double sc = std::max({cur.primal_residual / 1e-8, cur.dual_residual / 1e-8, cur.gap / 1e-9});
    if (sc < score) score = sc, r = cur, r.x = x, r.y = y, r.objective = obj;
  }
  void take(Result& res, const Options& o) const {
    if (!(r.primal_residual <= o.acceptable_primal_residual && r.dual_residual <= o.feasibility_tolerance && r.gap <= o.gap_tolerance))
      return;
    const int it = res.iterations;
    res = r;
    res.status = Status::Optimal;
    res.iterations = it;
  }
};

// The homogeneous self-dual embedding (any LP: optimal, or a certificate of infeasibility).
Result solve_hsd(const StructuredLp& lp, const Options& o) {
  const int n = lp.columns(), m = lp.rows;
  NormalEquations ne(lp);
  Result res;
  VectorXd x = VectorXd::Ones(n), z = VectorXd::Ones(n), y = VectorXd::Zero(m);
  double tau = 1, kappa = 1, mu0 = 1;
  BestIterate best;
  const double nb = 1 + lp.b.lpNorm<Eigen::Infinity>(), nc = 1 + lp.c.lpNorm<Eigen::Infinity>();
  VectorXd Ax, ATy, ATp, ATq;
  double mu_prev = 1e300;
  int slow = 0;
  for (int it = 0; it <= o.max_iterations; ++it) {
    res.iterations = it;
    lp.multiply(x, Ax);
    lp.multiply_transpose(y, ATy);
    const VectorXd rp = lp.b * tau - Ax;
    const VectorXd rd = lp.c * tau - ATy - z;
    const double cx = lp.c.dot(x), by = lp.b.dot(y);
    const double rg = kappa + cx - by;
    const double mu = (x.dot(z) + tau * kappa) / (n + 1);
    res.primal_residual = rp.lpNorm<Eigen::Infinity>() / tau / nb;
    res.dual_residual = rd.lpNorm<Eigen::Infinity>() / tau / nc;
    res.gap = std::abs(cx - by) / tau / (1 + std::abs(cx / tau));
    if (it == 0) mu0 = mu;
    if (res.primal_residual <= o.acceptable_primal_residual && res.dual_residual <= o.feasibility_tolerance &&
        res.gap <= o.gap_tolerance && (res.primal_residual <= o.feasibility_tolerance || mu <= 1e-14 * mu0)) {
      res.status = Status::Optimal;
      res.x = x / tau, res.y = y / tau;
      res.objective = cx / tau;
      break;
    }
    best.offer(res, x / tau, y / tau, cx / tau);
    // certificates: a Farkas vector y (Aᵀy ≤ 0, bᵀy > 0) or a ray x (A x = 0, cᵀx < 0)
    if (by > 0 && ATy.cwiseMax(0.0).maxCoeff() <= o.infeasibility_tolerance * by && tau < 1e-4 * kappa) {
      res.status = Status::PrimalInfeasible;
      res.y = y / by, res.x = VectorXd::Zero(n);
      break;
    }
    if (cx < 0 && Ax.lpNorm<Eigen::Infinity>() <= o.infeasibility_tolerance * -cx && tau < 1e-4 * kappa) {
      res.status = Status::DualInfeasible;
      res.x = x / -cx, res.y = VectorXd::Zero(m);
      break;
    }
    if (trace())
      std::fprintf(stderr, "ipm %3d  pres %.2e dres %.2e gap %.2e mu %.2e tau %.2e kappa %.2e\n", it, res.primal_residual,
                   res.dual_residual, res.gap, mu, tau, kappa);
    if (it == o.max_iterations) break;
    // stall: μ no longer falls (numerical limit reached short of the tolerances)
    slow = mu > 0.9 * mu_prev ? slow + 1 : 0;
    mu_prev = mu;
    if (slow >= 6 || !std::isfinite(mu)) break;

    const VectorXd theta = x.cwiseQuotient(z);
    if (!ne.factor(theta)) break;
    res.factorizations = ne.factorizations;
    // M p = b + A Θ c
    VectorXd tc = theta.cwiseProduct(lp.c), Atc;
    lp.multiply(tc, Atc);
    const VectorXd p = ne.solve(lp.b + Atc);
    lp.multiply_transpose(p, ATp);
    const VectorXd u = theta.cwiseProduct(ATp - lp.c);
    const double den = -lp.c.dot(u) + lp.b.dot(p) + kappa / tau;

    struct Dir {
      VectorXd dx, dy, dz;
      double dtau = 0, dkappa = 0;
    };
    auto direction = [&](double eta, const VectorXd& rxz, double rtk) {
      Dir d;
      const VectorXd w = theta.cwiseProduct(eta * rd - rxz.cwiseQuotient(x));
      VectorXd Aw;
      lp.multiply(w, Aw);
      const VectorXd q = ne.solve(eta * rp + Aw);
      lp.multiply_transpose(q, ATq);
      const VectorXd v = theta.cwiseProduct(ATq) - w;  // Θ(Aᵀq − η r_d + X⁻¹ r_xz)
      d.dtau = (eta * rg + lp.c.dot(v) - lp.b.dot(q) + rtk / tau) / den;
      d.dy = p * d.dtau + q;
      d.dx = u * d.dtau + v;
      d.dz = (rxz - z.cwiseProduct(d.dx)).cwiseQuotient(x);
      d.dkappa = (rtk - kappa * d.dtau) / tau;
      return d;
    };
    auto step_length = [&](const Dir& d) {
      double a = std::min(max_step(x, d.dx), max_step(z, d.dz));
      if (d.dtau < 0) a = std::min(a, -tau / d.dtau);
      if (d.dkappa < 0) a = std::min(a, -kappa / d.dkappa);
      return a;
    };
    // predictor (affine scaling), then Mehrotra's centring and second-order correction
    const VectorXd xz = x.cwiseProduct(z);
    const Dir aff = direction(1.0, -xz, -tau * kappa);
    const double aa = std::min(1.0, step_length(aff));
    const double mu_aff = ((x + aa * aff.dx).dot(z + aa * aff.dz) + (tau + aa * aff.dtau) * (kappa + aa * aff.dkappa)) / (n + 1);
    const double sigma = std::clamp(std::pow(mu_aff / mu, 3.0), 0.0, 1.0);
    const VectorXd rxz = -xz.array() + sigma * mu - aff.dx.cwiseProduct(aff.dz).array();
    const double rtk = -tau * kappa + sigma * mu - aff.dtau * aff.dkappa;
    Dir d = direction(1.0 - sigma, rxz, rtk);
    double a_max = step_length(d);
    // Gondzio's multiple centrality correctors: push the complementarity products of a longer
    // trial step back into [0.1, 10] σμ while the step grows (the pyramid LP is highly degenerate:
    // Mehrotra's direction alone takes steps of 0.3–0.6 here)
    for (int k = 0; k < 3 && a_max < 1.0; ++k) {
      const double at = std::min(1.0, 1.5 * a_max + 0.2), target = sigma * mu;
      auto corr = [&](double v) { return std::clamp(v, 0.1 * target, 10 * target) - v; };
      VectorXd t(n);
      for (int i = 0; i < n; ++i) t[i] = std::max(corr((x[i] + at * d.dx[i]) * (z[i] + at * d.dz[i])), -10 * target);
      const double tk = std::max(corr((tau + at * d.dtau) * (kappa + at * d.dkappa)), -10 * target);
      const Dir c = direction(0.0, t, tk);
      Dir e = d;
      e.dx += c.dx, e.dy += c.dy, e.dz += c.dz, e.dtau += c.dtau, e.dkappa += c.dkappa;
      const double a_e = step_length(e);
      if (!(a_e >= 1.01 * a_max)) break;
      d = std::move(e), a_max = a_e;
    }
    const double a = std::min(1.0, 0.995 * a_max);
    if (trace()) std::fprintf(stderr, "    alpha_aff %.3f sigma %.3f alpha %.3f\n", aa, sigma, a);
    x += a * d.dx, y += a * d.dy, z += a * d.dz;
    tau += a * d.dtau, kappa += a * d.dkappa;
    // keep the embedding's scale bounded (it is homogeneous)
    const double s = std::max({x.lpNorm<Eigen::Infinity>(), tau, 1.0});
    if (s > 1e8) x /= s, y /= s, z /= s, tau /= s, kappa /= s;
  }
  if (res.status == Status::Stalled) best.take(res, o);
  res.factorizations = ne.factorizations;
  if (trace()) std::fprintf(stderr, "ipm: %s after %d iterations\n", to_string(res.status), res.iterations);
  return res;
}

// The infeasible primal-dual method with separate primal and dual step lengths (Mehrotra's
// predictor-corrector, his starting point, Gondzio's correctors) and upper bounds x_j ≤ u_j
// (slacks w = u − x with duals s), for an LP known to have a feasible point and bounded by its
// upper bounds (the load-factor LP once self-weight is feasible: λ = 0 is feasible, λ ≤ max).
// The self-dual embedding's common step took 50–100+ iterations on the load-factor LP of 300–600
// barrel blocks; separate steps take fewer, and the bound keeps an unbounded λ finite.
Result solve_bounded(const StructuredLp& lp, const Options& o) {
  const int n = lp.columns();
  VectorXd u = lp.upper.size() == n ? lp.upper : VectorXd::Constant(n, INFINITY);
  std::vector<int> bounded;
  for (int j = 0; j < n; ++j)
    if (std::isfinite(u[j])) bounded.push_back(j);
  NormalEquations ne(lp);
  Result res;
  VectorXd Ax, ATy, t;
  // Mehrotra's starting point: least-norm x, least-squares z, shifted into the interior
  if (!ne.factor(VectorXd::Ones(n))) return res;
  VectorXd x, y, z, w = VectorXd::Ones(n), sd = VectorXd::Zero(n);  // w, s: bound slacks and duals
  lp.multiply_transpose(ne.solve(lp.b), x);
  lp.multiply(lp.c, t);
  y = ne.solve(t);
  lp.multiply_transpose(y, ATy);
  z = lp.c - ATy;
  x.array() += std::max(-1.5 * x.minCoeff(), 0.0);
  z.array() += std::max(-1.5 * z.minCoeff(), 0.0);
  {
    const double xz = x.dot(z);
    x.array() += 0.5 * xz / std::max(z.sum(), 1e-300);
    z.array() += 0.5 * xz / std::max(x.sum(), 1e-300);
    x = x.cwiseMax(1e-8), z = z.cwiseMax(1e-8);
  }
  for (int j : bounded) {
    if (x[j] >= u[j]) x[j] = 0.5 * u[j];
    w[j] = u[j] - x[j];
    sd[j] = z[j];
  }
  const int nn = n + static_cast<int>(bounded.size());  // complementarity pairs
  const double nb = 1 + lp.b.lpNorm<Eigen::Infinity>(), nc = 1 + lp.c.lpNorm<Eigen::Infinity>();
  double mu_prev = 1e300, mu0 = 1, pres_prev = 1e300, dres_prev = 1e300, obj_prev = 0;
  int slow = 0;
  BestIterate best;
  auto bound_sum = [&](const VectorXd& a, const VectorXd& b) {
    double acc = 0;
    for (int j : bounded) acc += a[j] * b[j];
    return acc;
  };
  for (int it = 0; it <= o.max_iterations; ++it) {
    res.iterations = it;
    lp.multiply(x, Ax);
    lp.multiply_transpose(y, ATy);
    const VectorXd rp = lp.b - Ax;
    VectorXd rd = lp.c - ATy - z + sd, ru = VectorXd::Zero(n);
    for (int j : bounded) ru[j] = u[j] - x[j] - w[j];
    double ub = 0;
    for (int j : bounded) ub += u[j] * sd[j];
    const double cx = lp.c.dot(x), dual_obj = lp.b.dot(y) - ub;
    const double mu = (x.dot(z) + bound_sum(w, sd)) / nn;
    res.primal_residual = std::max(rp.lpNorm<Eigen::Infinity>(), ru.lpNorm<Eigen::Infinity>()) / nb;
    res.dual_residual = rd.lpNorm<Eigen::Infinity>() / nc;
    res.gap = std::abs(cx - dual_obj) / (1 + std::abs(cx));
    if (it == 0) mu0 = mu;
    if (trace())
      std::fprintf(stderr, "ipm-b %3d  pres %.2e dres %.2e gap %.2e mu %.2e obj %.9g\n", it, res.primal_residual, res.dual_residual,
                   res.gap, mu, cx);
    if (res.primal_residual <= o.acceptable_primal_residual && res.dual_residual <= o.feasibility_tolerance && res.gap <= o.gap_tolerance &&
        (res.primal_residual <= o.feasibility_tolerance || mu <= 1e-14 * mu0)) {
      res.status = Status::Optimal;
      res.x = x, res.y = y, res.objective = cx;
      break;
    }
    best.offer(res, x, y, cx);
    if (it == o.max_iterations) break;
    // stalled: ten iterations without progress in μ, the residuals or the objective (an unbounded
    // λ climbing to its cap raises μ for a while but moves the objective)
    const bool progress = mu < 0.9 * mu_prev || res.primal_residual < 0.9 * pres_prev || res.dual_residual < 0.9 * dres_prev ||
                          std::abs(cx - obj_prev) > 1e-3 * std::abs(cx);
    slow = progress ? 0 : slow + 1;
    mu_prev = mu, pres_prev = res.primal_residual, dres_prev = res.dual_residual, obj_prev = cx;
    if (slow >= 10 || !std::isfinite(mu)) break;
    // Θ = (X⁻¹Z + W⁻¹S)⁻¹
    VectorXd theta = x.cwiseQuotient(z);
    for (int j : bounded) theta[j] = 1.0 / (z[j] / x[j] + sd[j] / w[j]);
    if (!ne.factor(theta)) break;
    struct Dir {
      VectorXd dx, dy, dz, dw, ds;
    };
    // A Θ Aᵀ dy = r_p + A Θ r̂, dx = Θ(Aᵀdy − r̂), r̂ = η r_d − X⁻¹ r_xz + W⁻¹(r_ws − S η r_u)
    auto direction = [&](double eta, const VectorXd& rxz, const VectorXd& rws) {
      Dir d;
      VectorXd rh = eta * rd - rxz.cwiseQuotient(x);
      for (int j : bounded) rh[j] += (rws[j] - sd[j] * eta * ru[j]) / w[j];
      const VectorXd th = theta.cwiseProduct(rh);
      VectorXd Ath, ATdy;
      lp.multiply(th, Ath);
      d.dy = ne.solve(eta * rp + Ath);
      lp.multiply_transpose(d.dy, ATdy);
      d.dx = theta.cwiseProduct(ATdy) - th;
      d.dz = (rxz - z.cwiseProduct(d.dx)).cwiseQuotient(x);
      d.dw = VectorXd::Zero(n), d.ds = VectorXd::Zero(n);
      for (int j : bounded) {
        d.dw[j] = eta * ru[j] - d.dx[j];
        d.ds[j] = (rws[j] - sd[j] * d.dw[j]) / w[j];
      }
      return d;
    };
    auto steps = [&](const Dir& d) {
      double p = std::min(1.0, max_step(x, d.dx)), q = std::min(1.0, max_step(z, d.dz));
      for (int j : bounded) {
        if (d.dw[j] < 0) p = std::min(p, -w[j] / d.dw[j]);
        if (d.ds[j] < 0) q = std::min(q, -sd[j] / d.ds[j]);
      }
      return std::pair{p, q};
    };
    const VectorXd xz = x.cwiseProduct(z), ws = w.cwiseProduct(sd);
    const Dir aff = direction(1.0, -xz, -ws);
    const auto [ap, ad] = steps(aff);
    const double mu_aff =
        ((x + ap * aff.dx).dot(z + ad * aff.dz) + bound_sum(VectorXd(w + ap * aff.dw), VectorXd(sd + ad * aff.ds))) / nn;
    const double sigma = std::clamp(std::pow(mu_aff / mu, 3.0), 0.0, 1.0);
    Dir d = direction(1.0, VectorXd(-xz.array() + sigma * mu - aff.dx.cwiseProduct(aff.dz).array()),
                      VectorXd(-ws.array() + sigma * mu - aff.dw.cwiseProduct(aff.ds).array()));
    auto [sp, sq] = steps(d);
    for (int k = 0; k < 3 && std::min(sp, sq) < 1.0; ++k) {  // Gondzio's centrality correctors
      const double tp = std::min(1.0, 1.5 * sp + 0.2), tq = std::min(1.0, 1.5 * sq + 0.2), target = sigma * mu;
      auto corr = [&](double v) { return std::max(std::clamp(v, 0.1 * target, 10 * target) - v, -10 * target); };
      VectorXd tc(n), tw = VectorXd::Zero(n);
      for (int i = 0; i < n; ++i) tc[i] = corr((x[i] + tp * d.dx[i]) * (z[i] + tq * d.dz[i]));
      for (int j : bounded) tw[j] = corr((w[j] + tp * d.dw[j]) * (sd[j] + tq * d.ds[j]));
      const Dir c = direction(0.0, tc, tw);
      Dir e = d;
      e.dx += c.dx, e.dy += c.dy, e.dz += c.dz, e.dw += c.dw, e.ds += c.ds;
      const auto [ep, eq] = steps(e);
      if (!(ep + eq >= 1.01 * (sp + sq))) break;
      d = std::move(e), sp = ep, sq = eq;
    }
    const double step_p = std::min(1.0, 0.995 * sp), step_q = std::min(1.0, 0.995 * sq);
    x += step_p * d.dx, w += step_p * d.dw;
    y += step_q * d.dy, z += step_q * d.dz, sd += step_q * d.ds;
  }
  if (res.status != Status::Optimal) best.take(res, o);
  if (res.status == Status::Optimal) polish(lp, ne, u, res);
  res.factorizations = ne.factorizations;
  if (trace()) std::fprintf(stderr, "ipm-b: %s after %d iterations, %ld CG steps\n", to_string(res.status), res.iterations, ne.cg_iterations);
  return res;
}

}  // namespace

Result solve(const StructuredLp& lp, const Options& o) {
  check_dimensions(lp);
  return o.known_feasible ? solve_bounded(lp, o) : solve_hsd(lp, o);
}

}  // namespace masonry::verify::ipm
