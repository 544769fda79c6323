#include "generator/blocks/joint_axes.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <cmath>

#include "generator/tna/spd.h"

namespace masonry::gen {
namespace {

// Weight of the axes' deviation from the normals against the joints' lean (joint_axes.h).
constexpr double kAlongJoint = 1.0;
// A straight corner is made flat only if it moves by at most this fraction of its shorter edge;
// otherwise it stays folded (and its block a compound in Bullet) rather than distort the pattern.
constexpr double kMaxMove = 0.25;

// Orthonormal tangents of a unit normal.
std::pair<Eigen::Vector3d, Eigen::Vector3d> tangents(const Eigen::Vector3d& n) {
  const Eigen::Vector3d a = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d t1 = a.cross(n).normalized();
  return {t1, n.cross(t1)};
}

}  // namespace

double side_quad_twist(const Eigen::Vector3d& bi, const Eigen::Vector3d& bj, const Eigen::Vector3d& tj,
                       const Eigen::Vector3d& ti) {
  const Eigen::Vector3d n = (bj - bi).cross(tj - bi);
  const double len = n.norm();
  return len > 0 ? std::abs(n.dot(ti - bi)) / len : 0.0;
}

namespace {

// Fold of straight corner c at points P and axes D: det[d̂_m, â, b̂] with a = m − a, b = b − m;
// negative: the corner is reflex for its block (counter-clockwise in plan, axes up).
double fold_value(const Eigen::Vector3d& a, const Eigen::Vector3d& m, const Eigen::Vector3d& b, const Eigen::Vector3d& d) {
  const Eigen::Vector3d A = m - a, B = b - m;
  const double n = A.norm() * B.norm() * d.norm();
  return n > 0 ? d.dot(A.cross(B)) / n : 0.0;
}
double fold_of(const Eigen::MatrixX3d& P, const Eigen::MatrixX3d& D, const StraightCorner& c) {
  return fold_value(P.row(c.a).transpose(), P.row(c.m).transpose(), P.row(c.b).transpose(), D.row(c.m).transpose());
}

// The Gauss–Newton solve with every corner of `straights` flat (fold = 0).
JointAxesResult solve_axes(const Eigen::MatrixX3d& P0, const Eigen::MatrixX3d& N, const std::vector<std::array<int, 2>>& edges,
                           const std::vector<StraightCorner>& straights, const std::function<double(double, double)>& height) {
  const int nv = int(P0.rows()), ne = int(edges.size()), ns = int(straights.size()), nu = 2 * nv + ns;
  std::vector<Eigen::Vector3d> t1(static_cast<size_t>(nv)), t2(static_cast<size_t>(nv));
  for (int v = 0; v < nv; ++v) std::tie(t1[size_t(v)], t2[size_t(v)]) = tangents(N.row(v).transpose().normalized());
  // straight corners: the move direction (tangent, across the chord) and a length scale
  std::vector<int> moved(static_cast<size_t>(nv), -1);
  std::vector<Eigen::Vector3d> across(static_cast<size_t>(ns));
  std::vector<double> scale(static_cast<size_t>(ns));
  for (int k = 0; k < ns; ++k) {
    const StraightCorner& c = straights[size_t(k)];
    const Eigen::Vector3d chord = P0.row(c.b) - P0.row(c.a);
    across[size_t(k)] = N.row(c.m).transpose().cross(chord).normalized();
    scale[size_t(k)] = std::max(0.5 * chord.norm(), 1e-300);
    moved[size_t(c.m)] = k;
  }
  Eigen::MatrixX3d P = P0;
  Eigen::VectorXd y = Eigen::VectorXd::Zero(nu);  // axes' tangent parts, then the corners' moves [m]
  auto place = [&]() {                            // the moved corners from their moves, on S
    for (int k = 0; k < ns; ++k) {
      const int m = straights[size_t(k)].m;
      Eigen::Vector3d p = P0.row(m).transpose() + y[2 * nv + k] * across[size_t(k)];
      if (height) p.z() = height(p.x(), p.y());
      P.row(m) = p.transpose();
    }
  };
  auto point = [&](int v) { return Eigen::Vector3d(P.row(v).transpose()); };
  auto ehat = [&](int e) {
    const Eigen::Vector3d d = point(edges[size_t(e)][1]) - point(edges[size_t(e)][0]);
    return d.norm() > 0 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::Zero();
  };
  auto axis = [&](int v) { return Eigen::Vector3d(N.row(v).transpose() + y[2 * v] * t1[size_t(v)] + y[2 * v + 1] * t2[size_t(v)]); };
  auto residual = [&](int e) {  // sine of the twist between the unit axes of edge e
    const int i = edges[size_t(e)][0], j = edges[size_t(e)][1];
    const Eigen::Vector3d di = axis(i), dj = axis(j);
    return di.cross(dj).dot(ehat(e)) / (di.norm() * dj.norm());
  };
  auto fold = [&](int k) {
    const StraightCorner& c = straights[size_t(k)];
    return fold_value(point(c.a), point(c.m), point(c.b), axis(c.m));
  };
  // The joint's lean: rotation of the plane of edge e (through both axes) about the edge, away
  // from the plane through the edge and its mean normal (normal q_e). Linear in y:
  // θ_e ≈ ½ q_e · (T_i y_i + T_j y_j). Leaning joints make wedges that open under gravity;
  // corners sliding along a joint (the axis tilting within it) change nothing structural.
  std::vector<Eigen::Vector3d> q(static_cast<size_t>(ne));
  std::vector<Eigen::Triplet<double>> tg;
  for (int e = 0; e < ne; ++e) {
    const int i = edges[size_t(e)][0], j = edges[size_t(e)][1];
    const Eigen::Vector3d m = (N.row(i) + N.row(j)).transpose();
    q[size_t(e)] = m.cross(ehat(e)).normalized();
    for (int v : {i, j})
      tg.emplace_back(e, 2 * v, 0.5 * q[size_t(e)].dot(t1[size_t(v)])), tg.emplace_back(e, 2 * v + 1, 0.5 * q[size_t(e)].dot(t2[size_t(v)]));
  }
  detail::SpMat G(ne, nu), Id(nu, nu);
  G.setFromTriplets(tg.begin(), tg.end());
  std::vector<Eigen::Triplet<double>> ti;
  for (int u = 0; u < 2 * nv; ++u) ti.emplace_back(u, u, kAlongJoint);
  for (int k = 0; k < ns; ++k) ti.emplace_back(2 * nv + k, 2 * nv + k, 1.0 / (scale[size_t(k)] * scale[size_t(k)]));  // move / half chord
  Id.setFromTriplets(ti.begin(), ti.end());
  const detail::SpMat R = detail::SpMat(G.transpose() * G) + Id;  // Σ θ² + ε |y|² + Σ (move / half chord)²
  JointAxesResult res;
  detail::SpdSolver solver;
  double alpha = 1e-2;
  auto worst = [&]() {
    double w = 0;
    for (int e = 0; e < ne; ++e) w = std::max(w, std::abs(residual(e)));
    for (int k = 0; k < ns; ++k) w = std::max(w, std::abs(fold(k)));
    return w;
  };
  for (int it = 0; it < 60; ++it) {
    if (worst() <= 1e-12 || (alpha <= 1e-12 && it > 12 + (ns > 0 ? 8 : 0))) break;
    // Gauss–Newton on Σ c² + Σ f² + α R (c, f in the unnormalised axes: bilinear; the corners
    // placed back on S after each step, a second-order correction the next step absorbs)
    std::vector<Eigen::Triplet<double>> tj;
    Eigen::VectorXd c(ne + ns);
    auto on_move = [&](int row, int v, const Eigen::Vector3d& g) {  // ∂/∂p_v · across
      if (const int k = moved[size_t(v)]; k >= 0) tj.emplace_back(row, 2 * nv + k, g.dot(across[size_t(k)]));
    };
    for (int e = 0; e < ne; ++e) {
      const int i = edges[size_t(e)][0], j = edges[size_t(e)][1];
      const Eigen::Vector3d di = axis(i), dj = axis(j), eh = ehat(e);
      c[e] = di.cross(dj).dot(eh);
      const Eigen::Vector3d gi = dj.cross(eh), gj = eh.cross(di);  // ∂c/∂d_i, ∂c/∂d_j
      tj.emplace_back(e, 2 * i, gi.dot(t1[size_t(i)])), tj.emplace_back(e, 2 * i + 1, gi.dot(t2[size_t(i)]));
      tj.emplace_back(e, 2 * j, gj.dot(t1[size_t(j)])), tj.emplace_back(e, 2 * j + 1, gj.dot(t2[size_t(j)]));
      if (ns > 0) {  // ê moves with its ends: ∂ê/∂p_j = (I − ê êᵀ) / |e| = −∂ê/∂p_i
        const double len = (point(j) - point(i)).norm();
        const Eigen::Vector3d w = di.cross(dj), g = (w - eh * eh.dot(w)) / len;
        on_move(e, j, g), on_move(e, i, -g);
      }
    }
    for (int k = 0; k < ns; ++k) {
      const StraightCorner& s = straights[size_t(k)];
      const int row = ne + k;
      const Eigen::Vector3d A = point(s.m) - point(s.a), B = point(s.b) - point(s.m), d = axis(s.m);
      const double n = std::max(A.norm() * B.norm(), 1e-300);
      const Eigen::Vector3d AxB = A.cross(B);
      c[row] = d.dot(AxB) / n;
      tj.emplace_back(row, 2 * s.m, AxB.dot(t1[size_t(s.m)]) / n), tj.emplace_back(row, 2 * s.m + 1, AxB.dot(t2[size_t(s.m)]) / n);
      // d·(A × B): ∂/∂p_m = (A + B) × d... as gradients g with ∂f = g · δp
      on_move(row, s.m, (A + B).cross(d) / n);  // d·(δ × B + A × (−δ)) = δ·(B × d + A × d)
      on_move(row, s.a, -B.cross(d) / n);       // d·(−δ × B) = −δ·(B × d)
      on_move(row, s.b, d.cross(A) / n);        // d·(A × δ) = δ·(d × A)
    }
    detail::SpMat J(ne + ns, nu);
    J.setFromTriplets(tj.begin(), tj.end());
    const detail::SpMat A = detail::SpMat(J.transpose() * J) + alpha * R;
    if (!solver.factorize(A)) break;
    const Eigen::VectorXd rhs = -(J.transpose() * c + alpha * (R * y));
    y += solver.solve(rhs).col(0);
    place();
    alpha = std::max(1e-12, 0.1 * alpha);
    res.iterations = it + 1;
  }
  res.points = P;  // the folds are measured by joint_axes, over all straight corners
  for (const StraightCorner& c : straights) res.max_shift = std::max(res.max_shift, (P.row(c.m) - P0.row(c.m)).norm());
  res.axes.resize(nv, 3);
  for (int v = 0; v < nv; ++v) {
    const Eigen::Vector3d d = axis(v).normalized();
    res.axes.row(v) = d.transpose();
    res.max_deviation_deg = std::max(res.max_deviation_deg, std::acos(std::clamp(d.dot(N.row(v).transpose().normalized()), -1.0, 1.0)) * 180 / M_PI);
  }
  std::vector<double> leans;
  for (int e = 0; e < ne; ++e) {
    res.max_residual = std::max(res.max_residual, std::abs(residual(e)));
    const int i = edges[size_t(e)][0], j = edges[size_t(e)][1];
    const Eigen::Vector3d m = (res.axes.row(i) + res.axes.row(j)).transpose().cross(ehat(e)).normalized();
    leans.push_back(std::acos(std::clamp(std::abs(m.dot(q[size_t(e)])), 0.0, 1.0)) * 180 / M_PI);
    res.max_lean_deg = std::max(res.max_lean_deg, leans.back());
  }
  if (!leans.empty()) {
    std::sort(leans.begin(), leans.end());
    res.p95_lean_deg = leans[std::min(leans.size() - 1, size_t(0.95 * double(leans.size())))];
  }
  return res;
}

}  // namespace

JointAxesResult joint_axes(const Eigen::MatrixX3d& P0, const Eigen::MatrixX3d& N, const std::vector<std::array<int, 2>>& edges,
                           const std::vector<StraightCorner>& straights, const std::function<double(double, double)>& height) {
  // Active set on fold ≥ 0: a salient fold keeps its block convex, only reflex ones are made
  // flat (about half the straight corners; flattening them all moved corners by up to 75 % of an
  // edge on the Teaser and leaned joints by 23°). Rounds until no free corner folds inward.
  std::vector<StraightCorner> active;
  std::vector<char> state(straights.size(), 0);  // 0 free, 1 flat, 2 left folded (its move too long)
  JointAxesResult res = solve_axes(P0, N, edges, active, height);
  for (int round = 0; round < 8; ++round) {
    bool changed = false;
    for (size_t k = 0; k < straights.size(); ++k) {  // a flattened corner moved too far: left folded
      const StraightCorner& c = straights[k];
      const double reach = kMaxMove * std::min((P0.row(c.m) - P0.row(c.a)).norm(), (P0.row(c.b) - P0.row(c.m)).norm());
      if (state[k] == 1 && (res.points.row(c.m) - P0.row(c.m)).norm() > reach) state[k] = 2, changed = true;
    }
    for (size_t k = 0; k < straights.size(); ++k)
      if (const double f = fold_of(res.points, res.axes, straights[k]);
          !state[k] && (f < -1e-9 || (straights[k].both_sides && f > 1e-9)))
        state[k] = 1, changed = true;
    if (!changed) break;
    active.clear();
    for (size_t k = 0; k < straights.size(); ++k)
      if (state[k] == 1) active.push_back(straights[k]);
    res = solve_axes(P0, N, edges, active, height);
  }
  res.straight_corners = int(active.size());
  res.max_fold = 0;
  for (const StraightCorner& c : straights) {
    const double f = fold_of(res.points, res.axes, c);
    const double inward = c.both_sides ? std::abs(f) : -f;
    res.max_fold = std::max(res.max_fold, inward);
    res.folded_corners += inward > 1e-9;
  }
  return res;
}

}  // namespace masonry::gen
