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
constexpr double kMinEdgeRatio = 0.02;        // hard floor: unsupported edges keep this share of their length
constexpr double kEdgeRatio = 0.25;           // soft barrier: below this share of its length an edge term enters E
constexpr double kFaceRatio = 0.5;            // soft barrier: below this share a face term enters E
constexpr double kFacePenalty = 10.0;         // its weight β
constexpr double kClosurePenalty = 1e3;       // γ of the closed-support-group closure (augmented Lagrangian)
constexpr double kClosureTolerance = 1e-9;    // passes go on while a group's net reaction exceeds this × max force
constexpr int kRefinements = 1;               // iterative refinement of every equilibrium solve
constexpr int kConsistencyIterations = 100;   // cap of the final load/scale fixed point

double plan_diagonal(const Eigen::MatrixX2d& V) {
  if (V.rows() == 0) return 0.0;
  return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
}

// The network of force densities w: plan Γ(w), heights z(w), target heights s = H(Γ(w)),
// and E with its height part.
struct Network {
  Eigen::VectorXd w;  // force densities of the network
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
    std::vector<int> group_of(topo.num_vertices, -1);
    for (size_t g = 0; g < topo.closed_support_groups.size(); ++g)
      for (int v : topo.closed_support_groups[g]) group_of[v] = int(g);
    for (size_t e = 0; e < topo.edges.size(); ++e) {
      const auto [i, j] = topo.edges[e];
      if (group_of[i] >= 0 && group_of[i] != group_of[j]) rim_.push_back({int(e), group_of[i], i, j});
      if (group_of[j] >= 0 && group_of[j] != group_of[i]) rim_.push_back({int(e), group_of[j], j, i});
    }
    lambda_ = Eigen::MatrixX2d::Zero(Eigen::Index(topo.closed_support_groups.size()), 2);
  }
  const Eigen::VectorXd& z_fixed() const { return z_fixed_; }

  // Closed support groups (TnaTopology::closed_support_groups) take no net horizontal reaction
  // in the paper's model (Γ* closes around them). Enforced by an augmented Lagrangian: the
  // residual carries √γ (c_g + λ_g/γ) with c_g = R_g / w_ref (R_g the net force of the edges
  // leaving group g, w_ref the mean start force density, so c_g is a length), and λ_g += γ c_g
  // between passes (update_multipliers).
  Eigen::MatrixX2d group_closure(const Eigen::VectorXd& w, const Eigen::MatrixX2d& X) const {
    Eigen::MatrixX2d c = Eigen::MatrixX2d::Zero(lambda_.rows(), 2);
    for (const Rim& r : rim_) c.row(r.group) += w[r.edge] * (X.row(r.out) - X.row(r.in)) / w_ref_;
    return c;
  }
  // Max net horizontal reaction |R_g| of a closed support group relative to the largest edge force.
  double group_reaction(const Eigen::VectorXd& w, const Eigen::MatrixX2d& X) const {
    if (lambda_.rows() == 0) return 0.0;
    double fmax = kTiny;
    for (size_t e = 0; e < topo_.edges.size(); ++e)
      fmax = std::max(fmax, w[Eigen::Index(e)] * (X.row(topo_.edges[e][1]) - X.row(topo_.edges[e][0])).norm());
    return group_closure(w, X).rowwise().norm().maxCoeff() * w_ref_ / fmax;
  }
  // Multiplier step; returns group_reaction before the step.
  double update_multipliers(const Eigen::VectorXd& w, const Eigen::MatrixX2d& X) {
    if (lambda_.rows() == 0) return 0.0;
    const double reaction = group_reaction(w, X);
    lambda_ += kClosurePenalty * group_closure(w, X);
    return reaction;
  }
  void set_reference_force_density(double w_ref) { w_ref_ = w_ref; }
  int closure_rows() const { return int(2 * lambda_.rows()); }
  const Eigen::MatrixX2d& input_form() const { return X0_; }
  VerticalSolver& solver() { return solver_; }

  // Factorizes L_UU(w) and solves Γ(w), z(w); false when not SPD, non-finite or folded.
  bool evaluate(const Eigen::VectorXd& w, const Eigen::VectorXd& p, Network& n) {
    if (!w.allFinite() || !factorize(w)) return false;
    n.w = w;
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
    for (size_t e = 0; e < topo_.edges.size(); ++e) n.f += std::pow(edge_residual(n.X, e), 2);
    if (lambda_.rows()) n.f += closure_residual(w, n.X).squaredNorm();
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
    const Eigen::Index nf = Eigen::Index(form_.faces.size()), ne = Eigen::Index(topo_.edges.size());
    Eigen::VectorXd r(3 * nu + nf + ne + closure_rows());
    for (size_t f = 0; f < form_.faces.size(); ++f) r[3 * nu + Eigen::Index(f)] = face_residual(n.X, f);
    for (Eigen::Index e = 0; e < ne; ++e) r[3 * nu + nf + e] = edge_residual(n.X, size_t(e));
    if (closure_rows()) r.tail(closure_rows()) = closure_residual(n.w, n.X);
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
    const Eigen::Index nf = Eigen::Index(form_.faces.size()), ne = Eigen::Index(topo_.edges.size());
    Eigen::VectorXd jv(3 * nu + nf + ne + closure_rows());
    auto dX = [&](int vtx) {
      const int a = topo_.unknown_of_vertex[vtx];
      return a >= 0 ? Eigen::RowVector2d(dx[a], dy[a]) : Eigen::RowVector2d(0, 0);
    };
    for (Eigen::Index e = 0; e < ne; ++e) {
      const auto [i, j] = topo_.edges[size_t(e)];
      const double c = edge_slope(n.X, size_t(e));
      jv[3 * nu + nf + e] = c != 0.0 ? c * edge_direction(n.X, size_t(e)).dot(dX(j) - dX(i)) : 0.0;
    }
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
    if (closure_rows()) {  // dR_g = Σ dw_e (x_out − x_in) + w_e dx_out
      Eigen::MatrixX2d dc = Eigen::MatrixX2d::Zero(lambda_.rows(), 2);
      for (const Rim& r : rim_) {
        dc.row(r.group) += w[r.edge] * v[r.edge] * (n.X.row(r.out) - n.X.row(r.in));
        const int a = topo_.unknown_of_vertex[r.out];
        if (a >= 0) dc.row(r.group) += w[r.edge] * Eigen::RowVector2d(dx[a], dy[a]);
      }
      jv.tail(closure_rows()) = std::sqrt(kClosurePenalty) / w_ref_ * flatten(dc);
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
    const Eigen::Index nf = Eigen::Index(form_.faces.size());
    for (size_t e = 0; e < topo_.edges.size(); ++e) {
      const double c = edge_slope(n.X, e) * u[3 * nu + nf + Eigen::Index(e)];
      if (c == 0.0) continue;
      const auto [i, j] = topo_.edges[e];
      const Eigen::RowVector2d d = c * edge_direction(n.X, e);
      const int a = topo_.unknown_of_vertex[i], b = topo_.unknown_of_vertex[j];
      if (a >= 0) gx[a] -= d.x(), gy[a] -= d.y();
      if (b >= 0) gx[b] += d.x(), gy[b] += d.y();
    }
    Eigen::VectorXd direct = Eigen::VectorXd::Zero(w.size());  // ∂/∂θ at fixed positions
    if (closure_rows()) {
      const double k = std::sqrt(kClosurePenalty) / w_ref_;
      const Eigen::VectorXd ug = u.tail(closure_rows());
      for (const Rim& r : rim_) {
        const Eigen::RowVector2d ur(ug[2 * r.group], ug[2 * r.group + 1]);
        direct[r.edge] += k * w[r.edge] * ur.dot(n.X.row(r.out) - n.X.row(r.in));
        const int a = topo_.unknown_of_vertex[r.out];
        if (a >= 0) gx[a] += k * w[r.edge] * ur.x(), gy[a] += k * w[r.edge] * ur.y();
      }
    }
    const Eigen::VectorXd lx = solver_.solve_unknowns(gx), ly = solver_.solve_unknowns(gy), lz = solver_.solve_unknowns(uz);
    auto at = [&](const Eigen::VectorXd& l, int vtx) {
      const int a = topo_.unknown_of_vertex[vtx];
      return a >= 0 ? l[a] : 0.0;
    };
    Eigen::VectorXd g = direct;
    for (size_t e = 0; e < topo_.edges.size(); ++e) {
      const auto [i, j] = topo_.edges[e];
      g[Eigen::Index(e)] += -w[Eigen::Index(e)] * ((at(lx, i) - at(lx, j)) * (n.X(i, 0) - n.X(j, 0)) +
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
      if (!(face_area(X, f) > floor_[f]) || self_intersecting(X, form_.faces[f])) return true;
    for (size_t e = 0; e < topo_.edges.size(); ++e)
      if (!((X.row(topo_.edges[e][1]) - X.row(topo_.edges[e][0])).squaredNorm() > edge_floor2_[e])) return true;
    return false;
  }
  // Two non-adjacent edges of the face cross (a "bow tie" keeps a positive signed area).
  static bool self_intersecting(const Eigen::MatrixX2d& X, const std::vector<int>& face) {
    const size_t m = face.size();
    if (m < 4) return false;
    auto orient = [&](int a, int b, int c) {
      const double d = (X(b, 0) - X(a, 0)) * (X(c, 1) - X(a, 1)) - (X(b, 1) - X(a, 1)) * (X(c, 0) - X(a, 0));
      return (d > 0) - (d < 0);
    };
    for (size_t i = 0; i < m; ++i)
      for (size_t j = i + 2; j < m; ++j) {
        if (i == 0 && j == m - 1) continue;  // adjacent through the closing edge
        const int a = face[i], b = face[(i + 1) % m], c = face[j], d = face[(j + 1) % m];
        if (orient(a, b, c) * orient(a, b, d) < 0 && orient(c, d, a) * orient(c, d, b) < 0) return true;
      }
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
  // Edge term: r_e = √β l0 (τ_e − l/l0) while the edge is below τ_e of its reference length l0
  // (β = kFacePenalty, τ_e = kEdgeRatio), 0 above; ∂r_e/∂l; the unit vector of the edge.
  double edge_residual(const Eigen::MatrixX2d& X, size_t e) const {
    const double l0 = ref_length_[e];
    if (!(l0 > 0)) return 0.0;
    const double t = edge_length(X, e) / l0;
    return t < kEdgeRatio ? std::sqrt(kFacePenalty) * l0 * (kEdgeRatio - t) : 0.0;
  }
  double edge_slope(const Eigen::MatrixX2d& X, size_t e) const {
    const double l0 = ref_length_[e];
    return l0 > 0 && edge_length(X, e) / l0 < kEdgeRatio ? -std::sqrt(kFacePenalty) : 0.0;
  }
  double edge_length(const Eigen::MatrixX2d& X, size_t e) const {
    return (X.row(topo_.edges[e][1]) - X.row(topo_.edges[e][0])).norm();
  }
  Eigen::RowVector2d edge_direction(const Eigen::MatrixX2d& X, size_t e) const {
    const Eigen::RowVector2d d = X.row(topo_.edges[e][1]) - X.row(topo_.edges[e][0]);
    return d / std::max(d.norm(), kTiny);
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
    edge_floor2_.assign(topo_.edges.size(), 0.0);  // edges keep kMinEdgeRatio of their length
    for (size_t e = 0; e < topo_.edges.size(); ++e) {
      const auto [i, j] = topo_.edges[e];
      const double l2 = std::min((X0_.row(j) - X0_.row(i)).squaredNorm(), (X_start.row(j) - X_start.row(i)).squaredNorm());
      edge_floor2_[e] = kMinEdgeRatio * kMinEdgeRatio * l2;
      ref_length_[e] = scale * std::sqrt(std::max(l2, 0.0));
    }
  }

 private:
  struct Rim {
    int edge, group, in, out;  // an edge leaving closed support group `group` from `in` to `out`
  };
  Eigen::VectorXd closure_residual(const Eigen::VectorXd& w, const Eigen::MatrixX2d& X) const {
    return std::sqrt(kClosurePenalty) * flatten(group_closure(w, X) + lambda_ / kClosurePenalty);
  }
  static Eigen::VectorXd flatten(const Eigen::MatrixX2d& m) {
    Eigen::VectorXd v(2 * m.rows());
    for (Eigen::Index k = 0; k < m.rows(); ++k) v[2 * k] = m(k, 0), v[2 * k + 1] = m(k, 1);
    return v;
  }
  std::vector<Rim> rim_;
  Eigen::MatrixX2d lambda_;
  double w_ref_ = 1.0;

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
  std::vector<double> edge_floor2_ = std::vector<double>(topo_.edges.size(), 0.0);
  std::vector<double> ref_length_ = std::vector<double>(topo_.edges.size(), 0.0);  // 0: no edge term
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
bool start(Problem& pb, const FormDiagram& form, const TnaTopology& topo, const HeightField& target, const BestFitOptions& o,
           ThrustNetwork& net, State& st) {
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
    net.form = form.vertices;  // the input Γ with the last w tried: heights in vertical equilibrium,
    net.loads = loads_of(form, form.vertices, target.heights(form.vertices), o);  // Err shows the
    pb.solver().factorize(w);                                                   // horizontal misfit
    net.z = pb.solver().solve(net.loads, pb.z_fixed());
    net.dual = dual_from_force_densities(net.form, topo, w, Eigen::MatrixX2d::Zero(topo.num_dual_vertices, 2));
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
  pb.set_reference_force_density(wbar);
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
  const int pass_end = std::min(o.max_iterations, st.iterations + (pass == 0 ? o.max_iterations / 3 : o.pass_iterations));
  while (st.iterations < pass_end) {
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
  return st.iterations >= o.max_iterations ? "iteration_cap" : "pass_cap";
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
  net.support_group_reaction = pb.group_reaction(w, n.X);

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
  // A descent that ended at a stationary point (not at the cap) this far from H: the nearest
  // compression network found is not near the target (the figures are in the report).
  const bool far = !(net.max_height_deviation <= o.reach_tolerance_rel * diag && net.max_plan_move <= o.reach_tolerance_rel * diag);
  if (far && net.status == FitStatus::Converged) net.status = FitStatus::NotReachableInCompression;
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
  if (!start(pb, form, topo, target, o, net, st)) {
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
    net.support_group_reaction = pb.update_multipliers(st.n.w, st.n.X);
    if ((net.load_mismatch <= o.load_pass_tolerance && net.support_group_reaction <= kClosureTolerance) ||
        st.iterations >= o.max_iterations)
      break;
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
