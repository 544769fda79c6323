// CGAL checks of block solids (own translation unit).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/intersection.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include "generator/blocks/solids.h"

namespace masonry::gen {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;

template <class K>
CGAL::Surface_mesh<typename K::Point_3> to_mesh(const Block& b, bool* ok) {
  CGAL::Surface_mesh<typename K::Point_3> m;
  std::vector<typename CGAL::Surface_mesh<typename K::Point_3>::Vertex_index> vi;
  for (Eigen::Index i = 0; i < b.vertices.rows(); ++i)
    vi.push_back(m.add_vertex(typename K::Point_3(b.vertices(i, 0), b.vertices(i, 1), b.vertices(i, 2))));
  *ok = true;
  for (const auto& f : b.faces) {
    std::vector<typename CGAL::Surface_mesh<typename K::Point_3>::Vertex_index> loop;
    for (int v : f) loop.push_back(vi[size_t(v)]);
    if (m.add_face(loop) == CGAL::Surface_mesh<typename K::Point_3>::null_face()) *ok = false;
  }
  return m;
}

}  // namespace

SolidCheck check_solid(const Block& b) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  SolidCheck c;
  bool ok = false;
  auto m = to_mesh<K>(b, &ok);
  c.manifold = ok && CGAL::is_valid_polygon_mesh(m);
  c.closed = c.manifold && CGAL::is_closed(m);
  if (!c.closed) return c;
  c.outward = PMP::is_outward_oriented(m) && PMP::volume(m) > 0;
  c.self_intersection_free = !PMP::does_self_intersect(m);
  return c;
}

bool solids_overlap(const Block& a, const Block& b, double shrink) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  Block as = a;
  const Eigen::RowVector3d c = a.vertices.colwise().mean();
  for (Eigen::Index i = 0; i < as.vertices.rows(); ++i) as.vertices.row(i) = c + (1.0 - shrink) * (a.vertices.row(i) - c);
  bool oka = false, okb = false;
  auto ma = to_mesh<K>(as, &oka), mb = to_mesh<K>(b, &okb);
  if (!oka || !okb) return true;
  return PMP::do_intersect(ma, mb);
}

}  // namespace masonry::gen
