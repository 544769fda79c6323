// The only CGAL translation unit of the fit stage (compiles slowly; keep it small).
#include <algorithm>
#include <cmath>
#include <limits>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/Surface_mesh.h>

#include "generator/tna/metrics.h"

#include "generator/core/errors.h"

namespace masonry::gen {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
// Share of the error bound given to CGAL's estimate; the rest bounds the sampling of the target.
constexpr double kCgalShare = 0.5;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

Mesh make_mesh(const std::vector<K::Point_3>& pts, const std::vector<std::array<int, 3>>& tris) {
  Mesh m;
  std::vector<Mesh::Vertex_index> vi;
  vi.reserve(pts.size());
  for (const auto& p : pts) vi.push_back(m.add_vertex(p));
  for (const auto& t : tris) m.add_face(vi[t[0]], vi[t[1]], vi[t[2]]);
  return m;
}

}  // namespace

HausdorffResult hausdorff_to_target(const Eigen::MatrixX2d& V, const Eigen::VectorXd& z, const Eigen::MatrixX3i& T,
                                    const HeightField& target, int refine, double rel_error) {
  HausdorffResult r;
  if (T.rows() == 0) return r;
  if (!V.allFinite() || !z.allFinite()) {  // a diverged fit: no distance (CGAL's AABB tree would trap on NaN)
    r.distance = r.s_to_h = r.h_to_s = std::numeric_limits<double>::infinity();
    return r;
  }
  std::vector<K::Point_3> sp;
  for (Eigen::Index i = 0; i < V.rows(); ++i) sp.emplace_back(V(i, 0), V(i, 1), z[i]);
  std::vector<std::array<int, 3>> st;
  for (Eigen::Index t = 0; t < T.rows(); ++t) st.push_back({T(t, 0), T(t, 1), T(t, 2)});
  const Mesh S = make_mesh(sp, st);
  double diag = 0.0;
  {
    const auto bb = CGAL::bbox_3(sp.begin(), sp.end());
    diag = std::sqrt(std::pow(bb.xmax() - bb.xmin(), 2) + std::pow(bb.ymax() - bb.ymin(), 2) +
                     std::pow(bb.zmax() - bb.zmin(), 2));
  }
  const double bound = std::max(rel_error * diag, 1e-300);
  auto height = [&](const Eigen::Vector2d& q) {
    const double h = target.height(q.x(), q.y());
    if (!std::isfinite(h))
      throw InvalidInput("/target: height is not finite at (" + std::to_string(q.x()) + ", " + std::to_string(q.y()) + ")");
    return h;
  };
  // Target: each triangle subdivided k^2 times, lifted to H (triangle soup per face).
  std::vector<K::Point_3> hp;
  std::vector<std::array<int, 3>> ht;
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    const Eigen::Vector2d a = V.row(T(t, 0)), b = V.row(T(t, 1)), c = V.row(T(t, 2));
    // the interpolation error of one linear piece, at its edge midpoints and centroid
    const double ha = height(a), hb = height(b), hc = height(c);
    const double e = std::max({std::abs(height((a + b) / 2) - (ha + hb) / 2), std::abs(height((b + c) / 2) - (hb + hc) / 2),
                               std::abs(height((c + a) / 2) - (hc + ha) / 2), std::abs(height((a + b + c) / 3) - (ha + hb + hc) / 3)});
    const int k = refine > 0 ? std::min(refine, kMaxHausdorffRefine)
                             : std::clamp(static_cast<int>(std::ceil(std::sqrt(2.0 * e / ((1 - kCgalShare) * bound)))), 1, kMaxHausdorffRefine);
    r.sampling_error = std::max(r.sampling_error, 2.0 * e / (double(k) * k));
    r.max_refine = std::max(r.max_refine, k);
    const int base = static_cast<int>(hp.size());
    auto id = [&](int i, int j) { return base + i * (k + 1) - i * (i - 1) / 2 + j; };
    for (int i = 0; i <= k; ++i)
      for (int j = 0; j <= k - i; ++j) {
        const Eigen::Vector2d q = a + (b - a) * (double(i) / k) + (c - a) * (double(j) / k);
        hp.emplace_back(q.x(), q.y(), height(q));
      }
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k - i; ++j) {
        ht.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
        if (j + 1 <= k - i - 1) ht.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      }
  }
  r.target_triangles = static_cast<long long>(ht.size());
  const Mesh H = make_mesh(hp, ht);
  r.error_bound = refine <= 0 ? kCgalShare * bound : bound;
  r.s_to_h = PMP::bounded_error_Hausdorff_distance<CGAL::Sequential_tag>(S, H, r.error_bound);
  r.h_to_s = PMP::bounded_error_Hausdorff_distance<CGAL::Sequential_tag>(H, S, r.error_bound);
  r.distance = std::max(r.s_to_h, r.h_to_s);
  return r;
}

}  // namespace masonry::gen
