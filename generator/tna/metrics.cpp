#include "generator/tna/metrics.h"

#include "generator/tna/polygon_cdt.h"

#include <cmath>
#include <vector>

namespace masonry::gen {

double max_relative_residual(const Eigen::MatrixX2d& V, const Eigen::VectorXd& z, const Eigen::VectorXd& w,
                             const Eigen::VectorXd& loads, const TnaTopology& topo) {
  const int n = topo.num_vertices;
  Eigen::MatrixX3d R = Eigen::MatrixX3d::Zero(n, 3);
  for (size_t e = 0; e < topo.edges.size(); ++e) {
    const auto [i, j] = topo.edges[e];
    const Eigen::Vector3d d(V(j, 0) - V(i, 0), V(j, 1) - V(i, 1), z[j] - z[i]);
    R.row(i) += w[e] * d.transpose();
    R.row(j) -= w[e] * d.transpose();
  }
  double mean_load = 0.0;
  for (int v : topo.unsupported) mean_load += std::abs(loads[v]);
  mean_load = topo.unsupported.empty() ? 1.0 : mean_load / topo.unsupported.size();
  double err = 0.0;
  for (int v : topo.unsupported) {
    const Eigen::Vector3d r = R.row(v).transpose() - Eigen::Vector3d(0, 0, -loads[v]);
    const double ref = std::abs(loads[v]) > 0 ? std::abs(loads[v]) : mean_load;
    err = std::max(err, r.norm() / std::max(ref, 1e-300));
  }
  return err;
}

Eigen::MatrixX3i triangulate_faces(const FormDiagram& form, const Eigen::MatrixX2d& V) {
  std::vector<Eigen::Vector3i> tris;
  auto cross = [&](int a, int b, int c) {
    const Eigen::Vector2d u = V.row(b) - V.row(a), v = V.row(c) - V.row(a);
    return u.x() * v.y() - u.y() * v.x();
  };
  // make_mesh_field calls a triangle of area at most 1e-14 × S's plan extent degenerate; twice
  // that here (`tiny` is a doubled area)
  double area_scale = 0.0;
  if (V.rows() > 0) {
    const Eigen::Vector2d ext = V.colwise().maxCoeff() - V.colwise().minCoeff();
    area_scale = ext.x() * ext.y();
  }
  const double tiny = 4e-14 * area_scale;
  for (size_t f = 0; f < form.faces.size(); ++f) {
    if (!form.face_loaded[f]) continue;
    const size_t first = tris.size();
    std::vector<int> poly = form.faces[f];
    // ear clipping (faces are counter-clockwise simple polygons), best-shaped ear first, so
    // that collinear vertices (pinned straight supports) never become the tip of a sliver
    int guard = 0;
    while (poly.size() > 3 && guard++ < 10000) {
      const size_t k = poly.size();
      double best_q = 0.0;
      size_t best = k;
      for (size_t i = 0; i < k; ++i) {
        const int a = poly[(i + k - 1) % k], b = poly[i], c = poly[(i + 1) % k];
        const double area2 = cross(a, b, c);
        const double l2 = (V.row(b) - V.row(a)).squaredNorm() + (V.row(c) - V.row(b)).squaredNorm() + (V.row(a) - V.row(c)).squaredNorm();
        double q = l2 > 0 ? area2 / l2 : 0.0;
        if (k == 4) {  // the last cut: the triangle left over must not be a sliver either (a
                       // straight corner, e.g. a valence-2 vertex in equilibrium, as its tip)
          const int d = poly[(i + 2) % k];
          const double l2r = (V.row(c) - V.row(d)).squaredNorm() + (V.row(d) - V.row(a)).squaredNorm() + (V.row(a) - V.row(c)).squaredNorm();
          q = std::min(q, l2r > 0 ? cross(c, d, a) / l2r : 0.0);
        }
        if (!(q > 1e-9) || q <= best_q) continue;
        bool empty = true;
        for (int p : poly) {
          if (p == a || p == b || p == c) continue;
          if (cross(a, b, p) >= 0 && cross(b, c, p) >= 0 && cross(c, a, p) >= 0) {
            empty = false;
            break;
          }
        }
        if (empty) best_q = q, best = i;
      }
      if (best == k) break;  // no well-shaped ear left: fan the rest
      tris.emplace_back(poly[(best + k - 1) % k], poly[best], poly[(best + 1) % k]);
      poly.erase(poly.begin() + static_cast<long>(best));
    }
    for (size_t i = 1; i + 1 < poly.size(); ++i) tris.emplace_back(poly[0], poly[i], poly[i + 1]);
    // Greedy ears can end on a reflex rest whose fan folds, e.g. where the fit brought a side of
    // a face onto a hole's corner: then the face's constrained Delaunay triangulation (never
    // folded; polygon_cdt.h), without the zero-area triangle such a touching corner leaves.
    bool bad = false;
    for (size_t t = first; t < tris.size(); ++t) bad = bad || !(cross(tris[t][0], tris[t][1], tris[t][2]) > tiny);
    if (!bad) continue;
    std::vector<Eigen::Vector3i> cdt;
    if (!triangulate_polygon_cdt(V, form.faces[f], cdt)) continue;  // not a simple polygon: as it was
    std::erase_if(cdt, [&](const Eigen::Vector3i& t) {
      const double a = cross(t[0], t[1], t[2]);
      return a >= 0 && a <= tiny;
    });
    tris.resize(first);
    tris.insert(tris.end(), cdt.begin(), cdt.end());
  }
  Eigen::MatrixX3i T(static_cast<Eigen::Index>(tris.size()), 3);
  for (size_t i = 0; i < tris.size(); ++i) T.row(static_cast<Eigen::Index>(i)) = tris[i].transpose();
  return T;
}

double bounding_box_diagonal(const Eigen::MatrixX2d& V, const Eigen::VectorXd& z) {
  if (V.rows() == 0) return 0.0;
  const Eigen::Vector2d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
  return std::sqrt((hi - lo).squaredNorm() + std::pow(z.maxCoeff() - z.minCoeff(), 2));
}

std::shared_ptr<HeightField> thrust_surface_field(const FormDiagram& form, const Eigen::MatrixX2d& V,
                                                  const Eigen::VectorXd& z) {
  Eigen::MatrixX3d P(V.rows(), 3);
  P << V, z;
  return make_mesh_field(P, triangulate_faces(form, V));
}

}  // namespace masonry::gen
