#include "verify/kinematics.h"

#include <Eigen/Dense>
#include <cmath>

namespace masonry::verify {
namespace {

// The point of smallest norm (the steepest translation) in {(x, y): |x|, |y| <= r, a_k · (x, y)
// >= b_k for all k}, if the set is not empty. The set is a bounded convex polygon, so that point
// is the origin, the origin's projection onto one of the lines, or a vertex (two lines crossing,
// the square's sides among them): every candidate is tried.
bool min_norm_2d(std::vector<Eigen::Vector2d> a, std::vector<double> b, double r, Eigen::Vector2d& out) {
  for (const auto& [n, c] : {std::pair{Eigen::Vector2d(1, 0), -r}, {Eigen::Vector2d(-1, 0), -r}, {Eigen::Vector2d(0, 1), -r},
                             {Eigen::Vector2d(0, -1), -r}})
    a.push_back(n), b.push_back(c);
  const double tol = 1e-12;
  auto ok = [&](const Eigen::Vector2d& p) {
    if (!p.allFinite()) return false;
    for (size_t k = 0; k < a.size(); ++k)
      if (!(a[k].dot(p) >= b[k] - tol * (1 + std::abs(b[k])))) return false;
    return true;
  };
  bool found = false;
  auto consider = [&](const Eigen::Vector2d& p) {
    if (ok(p) && (!found || p.norm() < out.norm())) out = p, found = true;
  };
  consider(Eigen::Vector2d::Zero());
  for (size_t i = 0; i < a.size(); ++i) {
    const double n2 = a[i].squaredNorm();
    if (n2 > 0) consider(a[i] * (b[i] / n2));
    for (size_t j = i + 1; j < a.size(); ++j) {
      Eigen::Matrix2d M;
      M.row(0) = a[i].transpose(), M.row(1) = a[j].transpose();
      const double det = M.determinant();
      if (!(std::abs(det) > 1e-14 * a[i].norm() * a[j].norm())) continue;  // parallel, or a zero row
      consider(M.inverse() * Eigen::Vector2d(b[i], b[j]));
    }
  }
  return found;
}

}  // namespace

std::vector<DropOut> drop_out_blocks(const gen::BlockAssembly& a, const std::vector<Interface>& interfaces,
                                     double max_angle_deg) {
  const size_t nb = a.blocks.size();
  // per block, the normals of its joints pointing into it
  std::vector<std::vector<Eigen::Vector3d>> into(nb);
  for (const Interface& f : interfaces) {
    into[size_t(f.a)].push_back(f.normal);
    if (f.b >= 0) into[size_t(f.b)].push_back(-f.normal);
  }
  const double r = std::tan(max_angle_deg * M_PI / 180.0);
  std::vector<DropOut> out;
  for (size_t i = 0; i < nb; ++i) {
    // d = (x, y, -1): n · d >= 0  <=>  (n_x, n_y) · (x, y) >= n_z
    std::vector<Eigen::Vector2d> A;
    std::vector<double> B;
    for (const auto& n : into[i]) A.emplace_back(n.x(), n.y()), B.push_back(n.z());
    Eigen::Vector2d p;
    if (min_norm_2d(A, B, r, p)) out.push_back({int(i), Eigen::Vector3d(p.x(), p.y(), -1.0).normalized(), int(into[i].size())});
  }
  return out;
}

}  // namespace masonry::verify
