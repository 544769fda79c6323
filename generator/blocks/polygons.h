#pragma once
// Polygon helpers of the block pattern (paper §6): undirected edge keys, union-find, the boundary
// loop of merged faces, ear clipping, convexity in plan and the convex split of a block polygon.
// Polygons are lists of vertex ids into a #P x 3 point matrix; "in plan" means their xy.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <set>
#include <utility>
#include <functional>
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

/// Resolves the interior corners where a polygon is reflex in plan by more than `tolerance_deg`
/// (the ones split_nonconvex would cut, often into a sliver and the rest), vertex by vertex:
/// - a vertex of two polygons only, between the same two neighbours (a joint that bends there):
///   both polygons drop it, so the joint runs straight, unless a corner at either end then
///   turns reflex beyond the tolerance;
/// - otherwise the vertex moves to the nearest plan position at which every polygon around it
///   is convex there and no corner of those polygons turns more reflex than it was (the cross
///   product of its edges, not its angle, stays above min(0, before)): a 2-D least-distance
///   problem on the corners' cross products, which are affine in the moved vertex (solved exactly over the active sets of at most two constraints), if that move is
///   at most `max_move_fraction` × the shortest edge at the vertex.
/// With `keep_areas`, neither may leave a polygon smaller in plan than the smallest convex piece
/// the split would cut at that vertex (nor smaller than it is, if it already is; an affine
/// bound on the move as well): a straightened joint or a moved corner trades a triangle between
/// blocks, so the resolution whose smallest block is the larger is taken.
/// What neither resolves is left for split_nonconvex. Vertices on the boundary of the pattern
/// (an edge of one polygon only) and those with fixed[v] stay. `height(x, y)` gives a moved
/// vertex its z.
struct ReflexRelaxation {
  int removed = 0;  ///< vertices dropped from the two polygons of a bent joint
  int moved = 0;    ///< vertices moved
};
ReflexRelaxation relax_reflex_corners(std::vector<std::vector<int>>& polygons, Eigen::MatrixX3d& points,
                                      const std::vector<char>& fixed, double tolerance_deg, double max_move_fraction,
                                      bool keep_areas, const std::function<double(double, double)>& height);

/// Replaces every polygon of `polygons` that is not convex in plan by its convex_pieces (in
/// place, pieces where the polygon was). Returns the number of polygons split.
int split_nonconvex(std::vector<std::vector<int>>& polygons, const Eigen::MatrixX3d& points, double tolerance_deg);

}  // namespace masonry::gen
