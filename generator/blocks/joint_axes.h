#pragma once
// Planar joints (past the paper): one axis per pattern vertex — the line through the vertex on S
// along which every block meeting there has its corner — chosen so that the two axes of every
// pattern edge are coplanar with the edge. Then each side face (edge × thickness) is a planar
// quad shared exactly by both blocks, and every abutment face is planar: joints a mason could
// cut and contacts well defined for the static verdicts and for Bullet. The paper extrudes along
// the vertex normals, whose side quads twist where the normals turn about an edge.
//
// Unknowns: axis d_v = n_v + a_v t1_v + b_v t2_v (t1, t2 tangent to S). Constraint per pattern
// edge (i, j): c_e = (d_i × d_j) · ê_ij = 0. A staggered, hexagon-dominant pattern has ~1.5
// edges per vertex against 2 unknowns per vertex: the freedom left goes to keeping every joint
// as close as possible to normal to S. Gauss–Newton on Σ c_e² + α (Σ θ_e² + Σ |y_v|²) with
// α driven down to 1e-12 (CHOLMOD on the 2V × 2V normal equations), θ_e the joint's lean: the
// rotation of its plane about the edge away from the plane of the edge and its mean normal.
// Leaning joints make wedges that can open under gravity; an axis tilting within its joints
// only slides the corners along them. Where the pattern is locally over-constrained (e.g. unmerged quads)
// the residual stays: it is reported, never hidden. Straight corners (StraightCorner) add one
// fold equation and one unknown (the corner's move across its chord) each.
#include <Eigen/Core>
#include <array>
#include <functional>
#include <vector>

namespace masonry::gen {

/// A straight corner m of one block between its corners a and b (counter-clockwise in plan: the
/// middle of a merged hexagon's long side, two pattern edges that are both joints). Its two side
/// faces each contain the axis at m and fold about it; folded inward (reflex) they make the block
/// non-convex — on the Teaser half the straight corners, a crease of 0.1 t at the median — and
/// Bullet collides it as several convex pieces. The faces are one plane only when d_m, m − a and
/// b − m are coplanar. A staggered pattern has about one straight corner per vertex, so with
/// ~1.5 edge equations per vertex the axes alone (2 unknowns per vertex) cannot flatten them: m
/// itself moves, on S, across the chord a–b. Only inward folds are flattened (fold ≥ 0, an
/// active set); a salient fold keeps the block convex.
struct StraightCorner {
  int a = -1, m = -1, b = -1;
  bool both_sides = false;  ///< m is a straight corner of two blocks (a vertex of two only): made flat whichever way it folds
};

struct JointAxesResult {
  Eigen::MatrixX3d axes;            ///< #P x 3, unit, with axes·normals > 0
  Eigen::MatrixX3d points;          ///< #P x 3: the points, the straight corners moved (on S when a height is given)
  int iterations = 0;
  double max_residual = 0.0;        ///< max |(d̂_i × d̂_j) · ê| over the pattern edges (sine of the twist)
  double max_deviation_deg = 0.0;   ///< largest angle between an axis and its normal
  double max_lean_deg = 0.0;        ///< largest lean of a joint plane away from the normal plane of its edge
  double p95_lean_deg = 0.0;        ///< 95th percentile of the leans
  int straight_corners = 0;         ///< straight corners made flat (those that would fold inward)
  int folded_corners = 0;           ///< straight corners left folded inward (their move would exceed a quarter of an edge)
  double max_fold = 0.0;            ///< largest inward fold left (sine, det[d̂_m, â, b̂] < 0) over the straight corners
  double max_shift = 0.0;           ///< largest move of a straight corner [m]
};

/// `edges`: the pattern edges (vertex pairs) whose side faces must be planar — the joints. Leave
/// out free faces on open edges: along a curved open edge whose normals twist (the helical free
/// edge of a stair) consecutive free faces nearly coplanar in plan can only follow the normals by
/// leaning; constrained, they tilted the axes of the whole edge (Stairs (b): 20° leans there,
/// 12.8° max over the joints once left free; Spiral stairs 34.5° → 16°).
/// `straights`: corners whose two joints may not fold inward (each m at most once, never a
/// supported or boundary vertex); one that would is made flat by moving it along the tangent of
/// S across its chord a–b, and `height` (plan x, y → z of S; empty: the move stays in the
/// tangent plane) puts it back on S.
JointAxesResult joint_axes(const Eigen::MatrixX3d& points, const Eigen::MatrixX3d& normals,
                           const std::vector<std::array<int, 2>>& edges, const std::vector<StraightCorner>& straights = {},
                           const std::function<double(double, double)>& height = {});

/// Twist of a side quad (b_i, b_j, t_j, t_i): distance of t_i from the plane of the other three,
/// the planarity error of one joint [m].
double side_quad_twist(const Eigen::Vector3d& bi, const Eigen::Vector3d& bj, const Eigen::Vector3d& tj,
                       const Eigen::Vector3d& ti);

}  // namespace masonry::gen
