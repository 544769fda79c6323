#pragma once
// Constrained Delaunay triangulation of one simple polygon (CGAL, exact predicates): of all
// triangulations of the polygon it maximises the smallest angle, so no vertex on a straight
// run of the boundary (a pinned support, a hole's side) becomes the tip of an avoidable sliver,
// and it never folds. Internal to the tna stage (CGAL stays in polygon_cdt_cgal.cpp).
#include <Eigen/Core>

#include <vector>

namespace masonry::gen {

/// Triangles (ids into `V`, counter-clockwise) of the polygon `loop` (ids into `V`,
/// counter-clockwise). Returns false, and leaves `out` untouched, when the loop is not a
/// simple polygon with positive area (repeated or coincident vertices, self-intersection): the
/// interior triangles then do not number `loop.size() - 2`.
bool triangulate_polygon_cdt(const Eigen::MatrixX2d& V, const std::vector<int>& loop, std::vector<Eigen::Vector3i>& out);

}  // namespace masonry::gen
