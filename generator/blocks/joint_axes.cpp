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

JointAxesResult joint_axes(const Eigen::MatrixX3d& P, const Eigen::MatrixX3d& N, const std::vector<std::array<int, 2>>& edges) {
  const int nv = int(P.rows()), ne = int(edges.size());
  std::vector<Eigen::Vector3d> t1(static_cast<size_t>(nv)), t2(static_cast<size_t>(nv)), ehat(static_cast<size_t>(ne));
  for (int v = 0; v < nv; ++v) std::tie(t1[size_t(v)], t2[size_t(v)]) = tangents(N.row(v).transpose().normalized());
  for (int e = 0; e < ne; ++e) {
    const Eigen::Vector3d d = P.row(edges[size_t(e)][1]) - P.row(edges[size_t(e)][0]);
    ehat[size_t(e)] = d.norm() > 0 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::Zero();
  }
  Eigen::VectorXd y = Eigen::VectorXd::Zero(2 * nv);
  auto axis = [&](int v) { return Eigen::Vector3d(N.row(v).transpose() + y[2 * v] * t1[size_t(v)] + y[2 * v + 1] * t2[size_t(v)]); };
  auto residual = [&](int e) {  // sine of the twist between the unit axes of edge e
    const int i = edges[size_t(e)][0], j = edges[size_t(e)][1];
    const Eigen::Vector3d di = axis(i), dj = axis(j);
    return di.cross(dj).dot(ehat[size_t(e)]) / (di.norm() * dj.norm());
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
    q[size_t(e)] = m.cross(ehat[size_t(e)]).normalized();
    for (int v : {i, j})
      tg.emplace_back(e, 2 * v, 0.5 * q[size_t(e)].dot(t1[size_t(v)])), tg.emplace_back(e, 2 * v + 1, 0.5 * q[size_t(e)].dot(t2[size_t(v)]));
  }
  detail::SpMat G(ne, 2 * nv), Id(2 * nv, 2 * nv);
  G.setFromTriplets(tg.begin(), tg.end());
  Id.setIdentity();
  const detail::SpMat R = detail::SpMat(G.transpose() * G) + kAlongJoint * Id;  // Σ θ² + ε |y|²
  JointAxesResult res;
  detail::SpdSolver solver;
  double alpha = 1e-2;
  for (int it = 0; it < 40; ++it) {
    double worst = 0;
    for (int e = 0; e < ne; ++e) worst = std::max(worst, std::abs(residual(e)));
    if (worst <= 1e-12 || (alpha <= 1e-12 && it > 12)) break;
    // Gauss–Newton on Σ c² + α |y|² (c in the unnormalised axes: bilinear)
    std::vector<Eigen::Triplet<double>> tj;
    Eigen::VectorXd c(ne);
    for (int e = 0; e < ne; ++e) {
      const int i = edges[size_t(e)][0], j = edges[size_t(e)][1];
      const Eigen::Vector3d di = axis(i), dj = axis(j), eh = ehat[size_t(e)];
      c[e] = di.cross(dj).dot(eh);
      const Eigen::Vector3d gi = dj.cross(eh), gj = eh.cross(di);  // ∂c/∂d_i, ∂c/∂d_j
      tj.emplace_back(e, 2 * i, gi.dot(t1[size_t(i)])), tj.emplace_back(e, 2 * i + 1, gi.dot(t2[size_t(i)]));
      tj.emplace_back(e, 2 * j, gj.dot(t1[size_t(j)])), tj.emplace_back(e, 2 * j + 1, gj.dot(t2[size_t(j)]));
    }
    detail::SpMat J(ne, 2 * nv);
    J.setFromTriplets(tj.begin(), tj.end());
    const detail::SpMat A = detail::SpMat(J.transpose() * J) + alpha * R;
    if (!solver.factorize(A)) break;
    const Eigen::VectorXd rhs = -(J.transpose() * c + alpha * (R * y));
    y += solver.solve(rhs).col(0);
    alpha = std::max(1e-12, 0.1 * alpha);
    res.iterations = it + 1;
  }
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
    const Eigen::Vector3d m = (res.axes.row(i) + res.axes.row(j)).transpose().cross(ehat[size_t(e)]).normalized();
    leans.push_back(std::acos(std::clamp(std::abs(m.dot(q[size_t(e)])), 0.0, 1.0)) * 180 / M_PI);
    res.max_lean_deg = std::max(res.max_lean_deg, leans.back());
  }
  if (!leans.empty()) {
    std::sort(leans.begin(), leans.end());
    res.p95_lean_deg = leans[std::min(leans.size() - 1, size_t(0.95 * double(leans.size())))];
  }
  return res;
}

}  // namespace masonry::gen
