#pragma once
// Polygon helpers of the block pattern (paper §6): undirected edge keys, union-find, the boundary
// loop of merged faces, ear clipping, convexity in plan and the convex split of a block polygon.
// Polygons are lists of vertex ids into a #P x 3 point matrix; "in plan" means their xy.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <set>
#include <utility>
#include <vector>

namespace masonry::gen {

/// Undirected edge key: the smaller vertex id first.
inline std::pair<int, int> edge_key(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

/// Union-find with path compression. `p` is exposed: callers set `p[root] = other_root` to
/// choose which root survives a union.
struct UnionFind {
  std::vector<int> p;
  explicit UnionFind(int n) : p(static_cast<size_t>(n)) {
    for (int i = 0; i < n; ++i) p[size_t(i)] = i;
  }
  int find(int x) { return p[size_t(x)] == x ? x : p[size_t(x)] = find(p[size_t(x)]); }
};

/// Boundary loop of the union of the faces `group` (ids into `faces`) once the `removed` edges
/// are deleted, oriented as the faces. Empty when it is not one simple loop (the boundary
/// pinches at a vertex, or falls into several loops).
std::vector<int> merged_loop(const std::vector<std::vector<int>>& faces, const std::vector<int>& group,
                             const std::set<std::pair<int, int>>& removed);

/// Ear clipping of a simple counter-clockwise polygon into #p - 2 triangles (indices into `p`).
/// Among the valid ears the one of largest area is cut first; degenerate (collinear) ears only
/// when nothing else is left, so straight corners give zero-area triangles only when unavoidable.
std::vector<std::array<int, 3>> ear_clip(const std::vector<Eigen::Vector2d>& p);

/// True when the polygon `loop` (ids into `points`, counter-clockwise in plan) turns clockwise
/// by at most `tolerance_deg` at every corner (precisely: u × w >= -sin(tolerance)·|u||w| for
/// consecutive edges u, w, so reversals sharper than 180° - tolerance also pass): no L, U or
/// zigzag blocks.
bool convex_in_plan(const Eigen::MatrixX3d& points, const std::vector<int>& loop, double tolerance_deg);

/// Width of a polygon in plan: 2 × area / diameter (the largest distance between two corners);
/// about the short side of a rectangle, ~0 for a sliver.
double plan_width(const Eigen::MatrixX3d& points, const std::vector<int>& loop);

/// Convex pieces (in plan, within `tolerance_deg`) of a polygon that is not convex in plan:
/// ear clipping, then Hertel–Mehlhorn merging of adjacent pieces while the union stays convex.
std::vector<std::vector<int>> convex_pieces(const Eigen::MatrixX3d& points, const std::vector<int>& polygon,
                                            double tolerance_deg);

/// Replaces every polygon of `polygons` that is not convex in plan by its convex_pieces (in
/// place, pieces where the polygon was). Returns the number of polygons split.
int split_nonconvex(std::vector<std::vector<int>>& polygons, const Eigen::MatrixX3d& points, double tolerance_deg);

}  // namespace masonry::gen
