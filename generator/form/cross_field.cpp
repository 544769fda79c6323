#include "generator/form/cross_field.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <unordered_map>

#include "generator/tna/spd.h"

namespace masonry::gen {
namespace {

using cd = std::complex<double>;
using Trip = Eigen::Triplet<double>;
constexpr double kQuarter = M_PI / 2.0;
// A vertex (or face) is constrained when the directions e^{4iφ} of its aligned edges agree:
// |mean| at least this (below it they disagree, e.g. at a corner, and it is left free).
constexpr double kAgreement = 0.75;
constexpr double kRegularisation = 1e-12;  // diagonal shift keeping the systems SPD
constexpr double kTinyModulus = 1e-300;    // below this |u| has no direction
constexpr double kMiqPull = 1e-9;          // MIQ: weight pulling each angle to its last value
constexpr double kMiqImprovement = 1e-12;  // MIQ: relative energy decrease needed to go on
constexpr int kMaxFan = 1000;              // guard of the walk around a vertex
constexpr double kHalfTurn = 1e-6;         // a corner turn within this of a half-integer is ambiguous

double wrap_quarter(double d) { return d - kQuarter * std::round(d / kQuarter); }

std::int64_t key(int a, int b) { return (std::int64_t(a) << 32) | std::uint32_t(b); }

struct Operators {
  detail::SpMat L;      // cotan stiffness (dimensionless, PSD)
  Eigen::VectorXd mass; // lumped barycentric areas [m²]
  Eigen::VectorXd area; // per face
};

Operators build_operators(const DomainMesh& m) {
  Operators op;
  const Eigen::Index n = m.V.rows();
  std::vector<Trip> t;
  op.mass.setZero(n);
  op.area.setZero(m.F.rows());
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector2d p0 = m.V.row(m.F(f, 0)), p1 = m.V.row(m.F(f, 1)), p2 = m.V.row(m.F(f, 2));
    const Eigen::Vector2d e1 = p1 - p0, e2 = p2 - p0;
    const double a2 = e1.x() * e2.y() - e1.y() * e2.x();
    op.area[f] = 0.5 * a2;
    for (int k = 0; k < 3; ++k) {
      const int i = m.F(f, (k + 1) % 3), j = m.F(f, (k + 2) % 3), o = m.F(f, k);
      const Eigen::Vector2d u = m.V.row(i) - m.V.row(o), v = m.V.row(j) - m.V.row(o);
      const double cot = u.dot(v) / std::max(std::abs(u.x() * v.y() - u.y() * v.x()), kTinyModulus);
      const double w = 0.5 * cot;
      t.emplace_back(i, j, -w);
      t.emplace_back(j, i, -w);
      t.emplace_back(i, i, w);
      t.emplace_back(j, j, w);
      op.mass[o] += a2 / 6.0;
    }
  }
  op.L.resize(n, n);
  op.L.setFromTriplets(t.begin(), t.end());
  return op;
}

}  // namespace

double cross_deviation(double direction_angle, double cross_angle) {
  return std::abs(wrap_quarter(direction_angle - cross_angle));
}

FieldConstraints make_field_constraints(const DomainMesh& mesh, const std::vector<char>& aligned_edge,
                                        const Eigen::MatrixX2d& soft_dir, const Eigen::VectorXd& soft_weight) {
  const Eigen::Index n = mesh.V.rows();
  FieldConstraints c;
  c.aligned_edge = aligned_edge;
  c.hard.assign(size_t(n), 0);
  c.hard_value.setZero(n);
  Eigen::VectorXi count = Eigen::VectorXi::Zero(n);
  Eigen::VectorXcd acc = Eigen::VectorXcd::Zero(n);
  for (size_t e = 0; e < mesh.constrained_edges.size(); ++e) {
    if (!aligned_edge[e]) continue;
    const auto [a, b] = mesh.constrained_edges[e];
    const Eigen::Vector2d d = mesh.V.row(b) - mesh.V.row(a);
    const cd u = std::polar(1.0, 4.0 * std::atan2(d.y(), d.x()));
    for (int v : {a, b}) acc[v] += u, ++count[v];
  }
  for (Eigen::Index v = 0; v < n; ++v) {
    if (!count[v]) continue;
    const double r = std::abs(acc[v]) / count[v];
    if (r >= kAgreement) c.hard[size_t(v)] = 1, c.hard_value[v] = acc[v] / std::abs(acc[v]);
    else ++c.free_corners;
  }
  for (Eigen::Index v = 0; v < n; ++v)
    if (mesh.boundary_loop[size_t(v)] >= 0 && !count[v]) c.boundary_fully_aligned = false;
  c.soft_weight = soft_weight.size() == n ? soft_weight : Eigen::VectorXd::Zero(n);
  c.soft_value.setZero(n);
  for (Eigen::Index v = 0; v < n; ++v)
    if (c.soft_weight[v] > 0) c.soft_value[v] = std::polar(1.0, 4.0 * std::atan2(soft_dir(v, 1), soft_dir(v, 0)));
  return c;
}

Eigen::VectorXcd solve_rosy_field(const DomainMesh& m, const std::vector<char>& aligned_edge, int nr) {
  const Eigen::Index n = m.V.rows();
  Eigen::VectorXcd acc = Eigen::VectorXcd::Zero(n);
  Eigen::VectorXi cnt = Eigen::VectorXi::Zero(n);
  for (size_t e = 0; e < m.constrained_edges.size() && e < aligned_edge.size(); ++e) {
    if (!aligned_edge[e]) continue;
    const auto [a, b] = m.constrained_edges[e];
    const Eigen::Vector2d d = m.V.row(b) - m.V.row(a);
    const cd u = std::polar(1.0, nr * std::atan2(d.y(), d.x()));
    for (int v : {a, b}) acc[v] += u, ++cnt[v];
  }
  std::vector<int> idx(static_cast<size_t>(n), -1);
  int nfree = 0;
  Eigen::VectorXcd u = Eigen::VectorXcd::Constant(n, cd(1, 0));
  for (Eigen::Index v = 0; v < n; ++v) {
    if (cnt[v] && std::abs(acc[v]) / cnt[v] >= kAgreement) u[v] = acc[v] / std::abs(acc[v]);
    else idx[size_t(v)] = nfree++;
  }
  if (nfree == n || nfree == 0) return u;
  const Operators op = build_operators(m);
  std::vector<Trip> t;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(nfree, 2);
  for (int k = 0; k < op.L.outerSize(); ++k)
    for (detail::SpMat::InnerIterator it(op.L, k); it; ++it) {
      const int i = idx[size_t(it.row())], j = idx[size_t(it.col())];
      if (i < 0) continue;
      if (j >= 0) t.emplace_back(i, j, it.value());
      else rhs(i, 0) -= it.value() * u[it.col()].real(), rhs(i, 1) -= it.value() * u[it.col()].imag();
    }
  for (int i = 0; i < nfree; ++i) t.emplace_back(i, i, kRegularisation);
  detail::SpMat A(nfree, nfree);
  A.setFromTriplets(t.begin(), t.end());
  detail::SpdSolver s;
  if (!s.factorize(A)) throw SolverError("line field: factorisation failed");
  const Eigen::MatrixXd x = s.solve(rhs);
  for (Eigen::Index v = 0; v < n; ++v)
    if (idx[size_t(v)] >= 0) {
      const cd z(x(idx[size_t(v)], 0), x(idx[size_t(v)], 1));
      u[v] = std::abs(z) > kTinyModulus ? z / std::abs(z) : cd(1, 0);
    }
  return u;
}

double interpolate_cross(const DomainMesh& mesh, const CrossField& field, int t, const Eigen::Vector3d& bary,
                         double* angle) {
  cd u = 0;
  for (int k = 0; k < 3; ++k) u += bary[k] * field.vertex_u[mesh.F(t, k)];
  *angle = std::arg(u) / 4.0;
  return std::abs(u);
}

namespace {

// Unknowns of the complex solve: the vertices without a hard constraint; with nothing to align
// to, all but vertex 0, pinned to e^{0} (gauge). `u` starts at the hard values.
struct ComplexUnknowns {
  std::vector<int> idx;  // #V -> unknown or -1
  int nfree = 0;
  Eigen::VectorXcd u;    // #V
};

ComplexUnknowns complex_unknowns(const FieldConstraints& c, Eigen::Index n) {
  ComplexUnknowns x;
  x.idx.assign(size_t(n), -1);
  bool any_hard = false;
  for (Eigen::Index v = 0; v < n; ++v) {
    if (c.hard[size_t(v)]) any_hard = true;
    else x.idx[size_t(v)] = x.nfree++;
  }
  x.u = c.hard_value;
  const bool any_soft = c.soft_weight.size() == n && c.soft_weight.maxCoeff() > 0;
  if (!any_hard && !any_soft && n > 0) {  // nothing to align to: pin one vertex (gauge)
    x.idx.assign(size_t(n), -1);
    x.nfree = 0;
    for (Eigen::Index v = 1; v < n; ++v) x.idx[size_t(v)] = x.nfree++;
    x.u[0] = 1.0;
  }
  return x;
}

// (1-α) L + α ω M_soft + M/τ on the unknowns (real and imaginary parts as two right-hand
// sides), hard values moved to the right.
std::pair<detail::SpMat, Eigen::MatrixXd> assemble_complex(const Operators& op, const FieldConstraints& c,
                                                          const ComplexUnknowns& x, double alpha, double inv_tau) {
  const Eigen::Index n = op.L.rows();
  const std::vector<int>& idx = x.idx;
  const int nfree = x.nfree;
  std::vector<Trip> t;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(nfree, 2);
  for (int k = 0; k < op.L.outerSize(); ++k)
    for (detail::SpMat::InnerIterator it(op.L, k); it; ++it) {
      const int i = idx[size_t(it.row())], j = idx[size_t(it.col())];
      if (i < 0) continue;
      const double a = (1 - alpha) * it.value();
      if (j >= 0) t.emplace_back(i, j, a);
      else rhs(i, 0) -= a * x.u[it.col()].real(), rhs(i, 1) -= a * x.u[it.col()].imag();
    }
  for (Eigen::Index v = 0; v < n; ++v) {
    const int i = idx[size_t(v)];
    if (i < 0) continue;
    const double w = alpha * c.soft_weight[v] + inv_tau * op.mass[v];
    t.emplace_back(i, i, w + kRegularisation);
    rhs(i, 0) += alpha * c.soft_weight[v] * c.soft_value[v].real();
    rhs(i, 1) += alpha * c.soft_weight[v] * c.soft_value[v].imag();
  }
  detail::SpMat A(nfree, nfree);
  A.setFromTriplets(t.begin(), t.end());
  return std::make_pair(A, rhs);
}

void scatter(const Eigen::MatrixXd& sol, ComplexUnknowns& x) {
  for (Eigen::Index v = 0; v < x.u.size(); ++v)
    if (x.idx[size_t(v)] >= 0) x.u[v] = cd(sol(x.idx[size_t(v)], 0), sol(x.idx[size_t(v)], 1));
}

// The complex vertex field: linear solve, then `mbo_iterations` MBO steps (diffuse for τ,
// renormalise) so that cones separate.
Eigen::VectorXcd solve_complex_field(const Operators& op, const FieldConstraints& c, double alpha, double tau,
                                     int mbo_iterations) {
  const Eigen::Index n = op.L.rows();
  ComplexUnknowns x = complex_unknowns(c, n);
  if (x.nfree == 0) return x.u;
  auto [A, rhs] = assemble_complex(op, c, x, alpha, 0.0);
  detail::SpdSolver s;
  if (!s.factorize(A)) throw SolverError("cross field: factorisation failed");
  Eigen::MatrixXd sol = s.solve(rhs);
  scatter(sol, x);
  if (mbo_iterations <= 0 || !(tau > 0)) return x.u;
  auto [B, rhs0] = assemble_complex(op, c, x, alpha, 1.0 / tau);
  detail::SpdSolver sb;
  if (!sb.factorize(B)) throw SolverError("cross field: MBO factorisation failed");
  for (int it = 0; it < mbo_iterations; ++it) {
    Eigen::MatrixXd r = rhs0;
    for (Eigen::Index v = 0; v < n; ++v) {
      const int i = x.idx[size_t(v)];
      if (i < 0) continue;
      const cd un = std::abs(x.u[v]) > kTinyModulus ? x.u[v] / std::abs(x.u[v]) : cd(1, 0);
      r(i, 0) += op.mass[v] / tau * un.real();
      r(i, 1) += op.mass[v] / tau * un.imag();
    }
    sol = sb.solve(r);
    scatter(sol, x);
  }
  return x.u;
}

// θ_f = arg(Σ normalised u at the corners) / 4.
Eigen::VectorXd face_angles(const DomainMesh& m, const Eigen::VectorXcd& u) {
  const Eigen::Index nf = m.F.rows();
  Eigen::VectorXd angle(nf);
  for (Eigen::Index f = 0; f < nf; ++f) {
    cd s = 0;
    for (int k = 0; k < 3; ++k) s += std::abs(u[m.F(f, k)]) > 0 ? u[m.F(f, k)] / std::abs(u[m.F(f, k)]) : cd(0);
    angle[f] = std::arg(s) / 4.0;
  }
  return angle;
}

// Directed edge -> face, and the dual edges (f < g) between adjacent faces.
struct FaceAdjacency {
  std::unordered_map<std::int64_t, int> dir_face;
  std::vector<std::array<int, 2>> dual;
};

FaceAdjacency face_adjacency(const DomainMesh& m) {
  const Eigen::Index nf = m.F.rows();
  FaceAdjacency a;
  a.dir_face.reserve(size_t(3 * nf));
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) a.dir_face[key(m.F(f, k), m.F(f, (k + 1) % 3))] = int(f);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int p = m.F(f, k), q = m.F(f, (k + 1) % 3);
      auto it = a.dir_face.find(key(q, p));
      if (it != a.dir_face.end() && it->second > f) a.dual.push_back({int(f), it->second});
    }
  return a;
}

// Per-face constraints of the paper energy: hard faces (an aligned constrained edge) and the
// soft weight and target angle per face.
struct FaceConstraints {
  std::vector<char> hard;
  Eigen::VectorXd soft_w, soft_t;
};

// Also snaps the angle of each hard face to the representative nearest its edge direction.
FaceConstraints face_constraints(const DomainMesh& m, const FieldConstraints& c, Eigen::VectorXd& face_angle) {
  const Eigen::Index nf = m.F.rows();
  FaceConstraints fc;
  fc.hard.assign(size_t(nf), 0);
  fc.soft_w = Eigen::VectorXd::Zero(nf), fc.soft_t = Eigen::VectorXd::Zero(nf);
  std::unordered_map<std::int64_t, cd> hard_edge;
  for (size_t e = 0; e < m.constrained_edges.size(); ++e) {
    const auto [a, b] = m.constrained_edges[e];
    if (e >= c.aligned_edge.size() || !c.aligned_edge[e]) continue;
    const Eigen::Vector2d d = m.V.row(b) - m.V.row(a);
    hard_edge[key(a, b)] = std::polar(1.0, 4.0 * std::atan2(d.y(), d.x()));
  }
  for (Eigen::Index f = 0; f < nf; ++f) {
    cd acc = 0, q = 0;
    int cnt = 0;
    double w = 0;
    for (int k = 0; k < 3; ++k) {
      const int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
      auto it = hard_edge.find(key(std::min(a, b), std::max(a, b)));
      if (it != hard_edge.end()) acc += it->second, ++cnt;
      w += c.soft_weight[a] / 3.0;
      q += c.soft_weight[a] * c.soft_value[a];
    }
    if (cnt && std::abs(acc) / cnt >= kAgreement) {
      fc.hard[size_t(f)] = 1;
      const double phi = std::arg(acc) / 4.0;
      face_angle[f] = phi + kQuarter * std::round((face_angle[f] - phi) / kQuarter);
    }
    if (w > 0 && std::abs(q) > 0) fc.soft_w[f] = w, fc.soft_t[f] = std::arg(q) / 4.0;
  }
  return fc;
}

// The paper's energy (1-α) Σ_dual (θ_f - θ_g + π/2 p_fg)² + α Σ_f w_f (θ_f - t_f)², jumps
// optimal; `smooth` gets the first sum.
double paper_energy(const FaceAdjacency& adj, const FaceConstraints& fc, double alpha, const Eigen::VectorXd& th,
                    double* smooth) {
  double es = 0, ef = 0;
  for (const auto& d : adj.dual) es += std::pow(wrap_quarter(th[d[0]] - th[d[1]]), 2);
  for (Eigen::Index f = 0; f < th.size(); ++f)
    if (fc.soft_w[f] > 0) ef += fc.soft_w[f] * std::pow(wrap_quarter(th[f] - fc.soft_t[f]), 2);
  *smooth = es;
  return (1 - alpha) * es + alpha * ef;
}

// One MIQ round: the real angles re-solved with the period jumps fixed from `th`.
Eigen::VectorXd miq_solve(const FaceAdjacency& adj, const FaceConstraints& fc, const std::vector<int>& fi, int nu,
                          double alpha, const Eigen::VectorXd& th) {
  std::vector<Trip> t;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nu);
  const double ws = 1 - alpha, eps = kMiqPull;
  for (const auto& d : adj.dual) {
    const int f = d[0], g = d[1];
    const double cjump = kQuarter * -std::round((th[f] - th[g]) / kQuarter);  // (θ_f − θ_g + c)²
    const int i = fi[size_t(f)], j = fi[size_t(g)];
    if (i >= 0) t.emplace_back(i, i, ws);
    if (j >= 0) t.emplace_back(j, j, ws);
    if (i >= 0 && j >= 0) t.emplace_back(i, j, -ws), t.emplace_back(j, i, -ws);
    if (i >= 0) rhs[i] += ws * (j >= 0 ? -cjump : th[g] - cjump);
    if (j >= 0) rhs[j] += ws * (i >= 0 ? cjump : th[f] + cjump);
  }
  for (Eigen::Index f = 0; f < th.size(); ++f) {
    const int i = fi[size_t(f)];
    if (i < 0) continue;
    double w = eps;
    rhs[i] += eps * th[f];
    if (fc.soft_w[f] > 0) {
      const double tt = fc.soft_t[f] + kQuarter * std::round((th[f] - fc.soft_t[f]) / kQuarter);
      w += alpha * fc.soft_w[f];
      rhs[i] += alpha * fc.soft_w[f] * tt;
    }
    t.emplace_back(i, i, w);
  }
  detail::SpMat H(nu, nu);
  H.setFromTriplets(t.begin(), t.end());
  detail::SpdSolver s;
  if (!s.factorize(H)) throw SolverError("cross field: MIQ factorisation failed");
  const Eigen::VectorXd x = s.solve(rhs).col(0);
  Eigen::VectorXd nth = th;
  for (Eigen::Index f = 0; f < th.size(); ++f)
    if (fi[size_t(f)] >= 0) nth[f] = x[fi[size_t(f)]];
  return nth;
}

// Up to `rounds` MIQ rounds on the free faces, each kept while it lowers the energy.
void miq_refine(const FaceAdjacency& adj, const FaceConstraints& fc, double alpha, int rounds, CrossField& out) {
  const Eigen::Index nf = out.face_angle.size();
  std::vector<int> fi(size_t(nf), -1);
  int nu = 0;
  for (Eigen::Index f = 0; f < nf; ++f)
    if (!fc.hard[size_t(f)]) fi[size_t(f)] = nu++;
  for (int round = 0; round < rounds && nu > 0; ++round) {
    const Eigen::VectorXd nth = miq_solve(adj, fc, fi, nu, alpha, out.face_angle);
    double sm = 0;
    const double e = paper_energy(adj, fc, alpha, nth, &sm);
    if (e >= out.energy_total_miq - kMiqImprovement * std::max(1.0, out.energy_total_miq)) break;
    out.face_angle = nth;
    out.energy_total_miq = e;
    out.energy_smooth_miq = sm;
  }
}

// Unit vertex values for interpolation: area-weighted face crosses, hard values kept.
Eigen::VectorXcd vertex_values(const DomainMesh& m, const Operators& op, const FieldConstraints& c,
                               const Eigen::VectorXd& face_angle) {
  Eigen::VectorXcd vu;
  vu.setZero(m.V.rows());
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) vu[m.F(f, k)] += op.area[f] * std::polar(1.0, 4.0 * face_angle[f]);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    if (c.hard[size_t(v)]) vu[v] = c.hard_value[v];
    else if (std::abs(vu[v]) > 0) vu[v] /= std::abs(vu[v]);
  }
  return vu;
}

// Index of the field at each interior vertex (sum of wrapped angle jumps around its fan).
std::vector<Singularity> singularities(const DomainMesh& m, const FaceAdjacency& adj,
                                       const Eigen::VectorXd& face_angle) {
  const Eigen::Index n = m.V.rows();
  std::vector<Singularity> out;
  std::vector<int> some_face(size_t(n), -1);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) some_face[size_t(m.F(f, k))] = int(f);
  for (Eigen::Index v = 0; v < n; ++v) {
    if (m.boundary_loop[size_t(v)] >= 0 || some_face[size_t(v)] < 0) continue;
    const int f0 = some_face[size_t(v)];
    int f = f0, guard = 0;
    double sum = 0;
    do {
      int k = 0;
      while (m.F(f, k) != v) ++k;
      const int b = m.F(f, (k + 2) % 3);
      auto it = adj.dir_face.find(key(int(v), b));
      if (it == adj.dir_face.end()) { sum = 0; break; }
      sum += wrap_quarter(face_angle[it->second] - face_angle[f]);
      f = it->second;
    } while (f != f0 && ++guard < kMaxFan);
    const int q = int(std::lround(sum / kQuarter));
    if (q != 0) out.push_back({int(v), q, m.V.row(v).transpose()});
  }
  return out;
}

// Poincaré–Hopf for a boundary-aligned field: Σ index = 4χ − Σ_corners round(2·turn/π) in
// quarters; corners turning by a half-integer multiple of π/2 may go either way.
void check_poincare_hopf(const Domain& domain, CrossField& out) {
  int sum_n = 0, ambiguous = 0;
  auto loop_turns = [&](const Polygon2& poly, bool reverse) {
    const size_t k = poly.size();
    for (size_t i = 0; i < k; ++i) {
      auto at = [&](size_t j) { return reverse ? poly[(k - j % k) % k] : poly[j % k]; };
      const Eigen::Vector2d a = at(i + k - 1), b = at(i), cc = at(i + 1);
      const Eigen::Vector2d e1 = b - a, e2 = cc - b;
      const double turn = std::atan2(e1.x() * e2.y() - e1.y() * e2.x(), e1.dot(e2));
      const double x = 2.0 * turn / M_PI;
      if (std::abs(std::abs(x - std::floor(x)) - 0.5) < kHalfTurn) ++ambiguous, sum_n += int(std::floor(x));
      else sum_n += int(std::lround(x));
    }
  };
  loop_turns(domain.outer, false);
  for (const auto& h : domain.holes) loop_turns(h, true);
  const int chi = 1 - int(domain.holes.size());
  out.expected_index_sum_quarters = 4 * chi - sum_n;
  out.poincare_hopf_holds = out.index_sum_quarters <= out.expected_index_sum_quarters &&
                            out.index_sum_quarters >= out.expected_index_sum_quarters - ambiguous;
}

}  // namespace

CrossField solve_cross_field(const DomainMesh& m, const Domain& domain, const FieldConstraints& c,
                             const CrossFieldOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const Operators op = build_operators(m);
  const double alpha = std::clamp(o.alpha, 0.0, 1.0);
  const double tau = o.mbo_tau > 0 ? o.mbo_tau : 0.5 * o.spacing * o.spacing;
  const Eigen::VectorXcd u = solve_complex_field(op, c, alpha, tau, o.mbo_iterations);
  // Per-face angles and the paper energy, then the MIQ re-solve.
  CrossField out;
  out.face_angle = face_angles(m, u);
  const FaceAdjacency adj = face_adjacency(m);
  const FaceConstraints fc = face_constraints(m, c, out.face_angle);
  out.energy_total_complex = paper_energy(adj, fc, alpha, out.face_angle, &out.energy_smooth_complex);
  out.energy_total_miq = out.energy_total_complex;
  out.energy_smooth_miq = out.energy_smooth_complex;
  if (o.miq_refine) miq_refine(adj, fc, alpha, o.miq_rounds, out);
  out.vertex_u = vertex_values(m, op, c, out.face_angle);
  out.singularities = singularities(m, adj, out.face_angle);
  for (const auto& s : out.singularities) out.index_sum_quarters += s.index_quarters;
  out.poincare_hopf_applicable = c.boundary_fully_aligned;
  check_poincare_hopf(domain, out);
  out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace masonry::gen
