// CGAL translation unit of triangulate_polygon_cdt (polygon_cdt.h).
#include "generator/tna/polygon_cdt.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <map>

namespace masonry::gen {
namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;
}  // namespace

bool triangulate_polygon_cdt(const Eigen::MatrixX2d& V, const std::vector<int>& loop, std::vector<Eigen::Vector3i>& out) {
  const size_t k = loop.size();
  if (k < 3) return false;
  CDT cdt;
  std::vector<CDT::Vertex_handle> vh;
  vh.reserve(k);
  for (int id : loop) {
    const auto h = cdt.insert(K::Point_2(V(id, 0), V(id, 1)));
    if (cdt.number_of_vertices() != vh.size() + 1) return false;  // two loop vertices at one point
    h->info() = id;
    vh.push_back(h);
  }
  for (size_t i = 0; i < k; ++i) cdt.insert_constraint(vh[i], vh[(i + 1) % k]);
  // a crossing of two loop edges adds a vertex at the intersection
  if (cdt.number_of_vertices() != k) return false;
  // interior faces: flood from the infinite face, flipping at every constraint
  std::vector<Eigen::Vector3i> tris;
  std::map<CDT::Face_handle, int> side;  // 0 outside, 1 inside
  std::vector<std::pair<CDT::Face_handle, int>> stack{{cdt.infinite_face(), 0}};
  while (!stack.empty()) {
    const auto [f, s] = stack.back();
    stack.pop_back();
    if (side.count(f)) continue;
    side[f] = s;
    for (int e = 0; e < 3; ++e) {
      const CDT::Face_handle g = f->neighbor(e);
      if (!side.count(g)) stack.emplace_back(g, cdt.is_constrained(CDT::Edge(f, e)) ? 1 - s : s);
    }
  }
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (side[f] != 1) continue;
    tris.emplace_back(f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info());
  }
  if (tris.size() != k - 2) return false;
  out.insert(out.end(), tris.begin(), tris.end());
  return true;
}

}  // namespace masonry::gen
