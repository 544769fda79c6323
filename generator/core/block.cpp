#include "generator/core/block.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

namespace masonry::gen {

MassProperties mass_properties(const Block& b) {
  // Integrals of 1, x, y, z, x^2, y^2, z^2, xy, yz, zx over the solid, from signed tetrahedra
  // (origin, a, b, c) of a fan triangulation: exact for closed polyhedra.
  double m = 0, cx = 0, cy = 0, cz = 0, xx = 0, yy = 0, zz = 0, xy = 0, yz = 0, zx = 0;
  // reference point inside the bounding box to reduce cancellation
  const Eigen::Vector3d o = 0.5 * (b.vertices.colwise().minCoeff() + b.vertices.colwise().maxCoeff()).transpose();
  for (const auto& f : b.faces)
    for (size_t k = 1; k + 1 < f.size(); ++k) {
      const Eigen::Vector3d p = b.vertices.row(f[0]).transpose() - o, q = b.vertices.row(f[k]).transpose() - o,
                            r = b.vertices.row(f[k + 1]).transpose() - o;
      const double v = p.dot(q.cross(r)) / 6.0;  // signed tetra (0, p, q, r)
      m += v;
      const Eigen::Vector3d s = p + q + r;
      cx += v * s.x() / 4.0;
      cy += v * s.y() / 4.0;
      cz += v * s.z() / 4.0;
      // ∫ x_i x_j over tetra with a vertex at 0 = v/20 (Σ_k a_i a_j + (Σa_i)(Σa_j))
      auto second = [&](int i, int j) { return v / 20.0 * (p[i] * p[j] + q[i] * q[j] + r[i] * r[j] + s[i] * s[j]); };
      xx += second(0, 0);
      yy += second(1, 1);
      zz += second(2, 2);
      xy += second(0, 1);
      yz += second(1, 2);
      zx += second(2, 0);
    }
  MassProperties mp;
  mp.volume = m;
  if (std::abs(m) < 1e-300) return mp;
  const Eigen::Vector3d c(cx / m, cy / m, cz / m);
  mp.centroid = c + o;
  // second moments about the centroid (parallel axis)
  xx -= m * c.x() * c.x();
  yy -= m * c.y() * c.y();
  zz -= m * c.z() * c.z();
  xy -= m * c.x() * c.y();
  yz -= m * c.y() * c.z();
  zx -= m * c.z() * c.x();
  mp.inertia << yy + zz, -xy, -zx, -xy, xx + zz, -yz, -zx, -yz, xx + yy;
  return mp;
}

Eigen::Vector3d newell_normal(const Eigen::MatrixX3d& V, const std::vector<int>& f) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < f.size(); ++k) n += Eigen::Vector3d(V.row(f[k])).cross(Eigen::Vector3d(V.row(f[(k + 1) % f.size()])));
  return n;
}

double concavity(const Block& b) {
  const double size = (b.vertices.colwise().maxCoeff() - b.vertices.colwise().minCoeff()).norm();
  double worst = 0;
  for (const auto& f : b.faces) {
    Eigen::Vector3d n = newell_normal(b.vertices, f);
    if (n.norm() <= 0) return INFINITY;
    n.normalize();
    const double d = n.dot(b.vertices.row(f[0]).transpose());
    for (Eigen::Index v = 0; v < b.vertices.rows(); ++v) worst = std::max(worst, n.dot(b.vertices.row(v).transpose()) - d);
  }
  return size > 0 ? worst / size : INFINITY;
}

bool is_convex(const Block& b, double tol) { return concavity(b) <= tol; }

Block box_block(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  Block b;
  b.vertices.resize(8, 3);
  for (int i = 0; i < 8; ++i)
    b.vertices.row(i) << ((i & 1) ? hi.x() : lo.x()), ((i & 2) ? hi.y() : lo.y()), ((i & 4) ? hi.z() : lo.z());
  b.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  return b;
}

std::string block_name(int id) {
  char b[16];
  std::snprintf(b, sizeof b, "B%04d", id);
  return b;
}

Block prism_xz(const std::vector<Eigen::Vector2d>& poly, double y0, double y1) {
  const int n = static_cast<int>(poly.size());
  Block b;
  b.vertices.resize(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    b.vertices.row(i) << poly[i].x(), y0, poly[i].y();
    b.vertices.row(n + i) << poly[i].x(), y1, poly[i].y();
  }
  // polygon CCW in (x, z) seen from -y... the outward normal of the y0 cap is -y. In the
  // right-handed frame (x, y, z), a loop CCW in the (x, z) plane (x right, z up) seen from -y
  // is clockwise seen from +y, so the y0 cap keeps the order and the y1 cap reverses it.
  std::vector<int> cap0(n), cap1(n);
  for (int i = 0; i < n; ++i) cap0[i] = i, cap1[i] = 2 * n - 1 - i;
  b.faces.push_back(cap0);
  b.faces.push_back(cap1);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    b.faces.push_back({i, n + i, n + j, j});
  }
  return b;
}

}  // namespace masonry::gen
