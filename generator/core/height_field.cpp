#include "generator/core/height_field.h"

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <map>

#include "generator/core/errors.h"

namespace masonry::gen {

double plane_deviation(const Eigen::MatrixX3d& P) {
  const Eigen::Index n = P.rows();
  if (n < 3) return 0.0;
  Eigen::MatrixX3d A(n, 3);
  A << P.col(0), P.col(1), Eigen::VectorXd::Ones(n);
  const Eigen::Vector3d c = A.colPivHouseholderQr().solve(P.col(2));
  return (A * c - P.col(2)).cwiseAbs().maxCoeff();
}

Eigen::VectorXd HeightField::heights(const Eigen::MatrixX2d& xy) const {
  Eigen::VectorXd h(xy.rows());
  for (Eigen::Index i = 0; i < xy.rows(); ++i) h[i] = height(xy(i, 0), xy(i, 1));
  return h;
}

namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

class MeshField final : public HeightField {
 public:
  MeshField(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) : V_(V), F_(F) {
    if (V.rows() == 0 || F.rows() == 0) throw InvalidInput("mesh has no triangles");
    if (!V.allFinite()) throw InvalidInput("mesh has non-finite vertex coordinates");
    if (F.minCoeff() < 0 || F.maxCoeff() >= V.rows()) throw InvalidInput("mesh has out-of-range triangle indices");
    lo_ = V.leftCols<2>().colwise().minCoeff().transpose();
    hi_ = V.leftCols<2>().colwise().maxCoeff().transpose();
    const Eigen::Vector2d ext = (hi_ - lo_).cwiseMax(1e-300);
    const double area_scale = ext.x() * ext.y();
    double total = 0.0;
    for (int t = 0; t < F.rows(); ++t) total += tri_area(t);
    const double sign = total >= 0 ? 1.0 : -1.0;
    for (int t = 0; t < F.rows(); ++t) {
      const double a = sign * tri_area(t);
      if (a <= 1e-14 * area_scale)
        throw InvalidInput("mesh is not a height field: triangle " + std::to_string(t) +
                           (a < 0 ? " is folded over in xy" : " is vertical or degenerate in xy"));
    }
    n_ = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(F.rows()) / 2.0)));
    cell_ = ext / n_;
    buckets_.assign(static_cast<size_t>(n_) * n_, {});
    for (int t = 0; t < F.rows(); ++t) {
      Eigen::Vector2d a = corner(t, 0), b = a;
      for (int k = 1; k < 3; ++k) {
        a = a.cwiseMin(corner(t, k));
        b = b.cwiseMax(corner(t, k));
      }
      const auto [i0, j0] = cell_of(a);
      const auto [i1, j1] = cell_of(b);
      for (int i = i0; i <= i1; ++i)
        for (int j = j0; j <= j1; ++j) buckets_[static_cast<size_t>(j) * n_ + i].push_back(t);
    }
    // Overlap check: no triangle centroid may lie strictly inside another triangle.
    for (int t = 0; t < F.rows(); ++t) {
      const Eigen::Vector2d c = (corner(t, 0) + corner(t, 1) + corner(t, 2)) / 3.0;
      const auto [i, j] = cell_of(c);
      for (int s : buckets_[static_cast<size_t>(j) * n_ + i])
        if (s != t && strictly_inside(s, c))
          throw InvalidInput("mesh is not a height field: triangles " + std::to_string(s) + " and " +
                             std::to_string(t) + " overlap in xy");
    }
  }

  double height(double x, double y) const override {
    const Eigen::Vector2d p(x, y);
    const auto [i, j] = cell_of(p);
    double best = INFINITY;
    double z = 0.0;
    auto try_triangle = [&](int t) {
      Eigen::Vector3d b = barycentric(t, p);
      const double outside = -std::min(0.0, b.minCoeff());
      if (outside < best) {
        best = outside;
        z = b[0] * V_(F_(t, 0), 2) + b[1] * V_(F_(t, 1), 2) + b[2] * V_(F_(t, 2), 2);
      }
    };
    for (int t : buckets_[static_cast<size_t>(j) * n_ + i]) try_triangle(t);
    if (best <= 1e-12) return z;
    for (int t = 0; t < F_.rows(); ++t) try_triangle(t);  // outside the mesh: nearest plane
    return z;
  }

 private:
  Eigen::Vector2d corner(int t, int k) const { return V_.row(F_(t, k)).head<2>().transpose(); }
  double tri_area(int t) const { return 0.5 * cross2(corner(t, 1) - corner(t, 0), corner(t, 2) - corner(t, 0)); }
  std::pair<int, int> cell_of(const Eigen::Vector2d& p) const {
    const int i = std::clamp(static_cast<int>(std::floor((p.x() - lo_.x()) / cell_.x())), 0, n_ - 1);
    const int j = std::clamp(static_cast<int>(std::floor((p.y() - lo_.y()) / cell_.y())), 0, n_ - 1);
    return {i, j};
  }
  Eigen::Vector3d barycentric(int t, const Eigen::Vector2d& p) const {
    const Eigen::Vector2d a = corner(t, 0), b = corner(t, 1), c = corner(t, 2);
    const double d = cross2(b - a, c - a);
    const double l1 = cross2(p - a, c - a) / d, l2 = cross2(b - a, p - a) / d;
    return {1.0 - l1 - l2, l1, l2};
  }
  bool strictly_inside(int t, const Eigen::Vector2d& p) const { return barycentric(t, p).minCoeff() > 1e-9; }

  Eigen::MatrixX3d V_;
  Eigen::MatrixX3i F_;
  Eigen::Vector2d lo_, hi_, cell_;
  int n_ = 1;
  std::vector<std::vector<int>> buckets_;
};

class ImageField final : public HeightField {
 public:
  ImageField(std::vector<double> px, int w, int h, double sx, double sy, double height)
      : px_(std::move(px)), w_(w), h_(h), sx_(sx), sy_(sy), height_(height) {
    if (w <= 0 || h <= 0 || px_.size() != static_cast<size_t>(w) * h) throw InvalidInput("heightmap: bad image size");
    if (!(sx > 0) || !(sy > 0) || !std::isfinite(sx) || !std::isfinite(sy))
      throw InvalidInput("heightmap: size must be two positive numbers");
    if (!std::isfinite(height)) throw InvalidInput("heightmap: height must be finite");
  }
  double height(double x, double y) const override {
    const double u = std::clamp(x / sx_ * w_ - 0.5, 0.0, w_ - 1.0);
    const double v = std::clamp((1.0 - y / sy_) * h_ - 0.5, 0.0, h_ - 1.0);
    const int i0 = std::min(static_cast<int>(u), w_ - 1), j0 = std::min(static_cast<int>(v), h_ - 1);
    const int i1 = std::min(i0 + 1, w_ - 1), j1 = std::min(j0 + 1, h_ - 1);
    const double fu = u - i0, fv = v - j0;
    auto at = [&](int i, int j) { return px_[static_cast<size_t>(j) * w_ + i]; };
    const double top = (1 - fu) * at(i0, j0) + fu * at(i1, j0);
    const double bot = (1 - fu) * at(i0, j1) + fu * at(i1, j1);
    return height_ * ((1 - fv) * top + fv * bot);
  }

 private:
  std::vector<double> px_;
  int w_, h_;
  double sx_, sy_, height_;
};

}  // namespace


std::shared_ptr<HeightField> make_mesh_field(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  return std::make_shared<MeshField>(V, F);
}

std::shared_ptr<HeightField> make_image_field(std::vector<double> pixels, int width, int height_px, double size_x,
                                              double size_y, double height) {
  return std::make_shared<ImageField>(std::move(pixels), width, height_px, size_x, size_y, height);
}

Domain mesh_xy_domain(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  std::map<std::pair<int, int>, int> count;
  for (int t = 0; t < F.rows(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = F(t, k), b = F(t, (k + 1) % 3);
      count[{std::min(a, b), std::max(a, b)}]++;
    }
  std::map<int, std::vector<int>> next;  // boundary adjacency
  for (const auto& [e, c] : count)
    if (c == 1) {
      next[e.first].push_back(e.second);
      next[e.second].push_back(e.first);
    }
  for (const auto& [v, nb] : next)
    if (nb.size() != 2) throw InvalidInput("mesh boundary is not manifold at vertex " + std::to_string(v));
  std::map<int, bool> seen;
  std::vector<Polygon2> loops;
  for (const auto& [start, nb] : next) {
    if (seen[start]) continue;
    Polygon2 loop;
    int prev = -1, cur = start;
    while (!seen[cur]) {
      seen[cur] = true;
      loop.emplace_back(V(cur, 0), V(cur, 1));
      const auto& n = next[cur];
      const int nxt = (n[0] != prev) ? n[0] : n[1];
      prev = cur;
      cur = nxt;
    }
    if (signed_area(loop) < 0) std::reverse(loop.begin(), loop.end());
    loops.push_back(std::move(loop));
  }
  if (loops.empty()) throw InvalidInput("mesh has no boundary (closed surface): not a height field");
  size_t outer = 0;
  for (size_t i = 1; i < loops.size(); ++i)
    if (std::abs(signed_area(loops[i])) > std::abs(signed_area(loops[outer]))) outer = i;
  Domain d;
  d.outer = loops[outer];
  for (size_t i = 0; i < loops.size(); ++i)
    if (i != outer) d.holes.push_back(loops[i]);
  return d;
}

}  // namespace masonry::gen
