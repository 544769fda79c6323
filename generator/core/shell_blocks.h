#pragma once
// The result of the block stage (paper §6) as plain data: the staggered pattern on S and its
// solid blocks, with each block's vertex layout and face roles stated explicitly, so that the
// physics (sim/: abutments, formwork, collision pieces) and the static verifier (verify/) read
// them without CGAL, CHOLMOD or assimp and without a vertex-order contract.
#include <Eigen/Core>
#include <array>
#include <map>
#include <vector>

#include "generator/core/block.h"

namespace masonry::gen {

struct BlockInfo {
  int id = 0;
  int course = 0;                  ///< breadth-first layer from the open edges (else the supports)
  bool supported = false;          ///< touches a support
  bool convex = true;              ///< within convex_tolerance
  double concavity = 0.0;          ///< max depth of a vertex outside the block's own face planes / diameter
  MassProperties mass;             ///< per unit density (volume [m³], centroid, inertia [m⁵])
  std::vector<int> neighbours;     ///< blocks sharing an interface, ascending
  std::vector<double> interface_area;  ///< [m²], per neighbour
  std::vector<int> polygon;        ///< pattern vertices (plan, counter-clockwise)
};

struct SolidCheck {
  bool closed = false, manifold = false, outward = false, self_intersection_free = false;
  bool ok() const { return closed && manifold && outward && self_intersection_free; }
};

struct TessellationMetrics {
  int quads = 0, quad_mesh_faces = 0;  ///< faces of Q, of which quads
  int blocks = 0, hexagons = 0;
  std::map<int, int> block_degree_histogram;
  int removed_edges = 0;
  int short_edges_collapsed = 0;  ///< edges of Q below 0.15 d merged before staggering
  int coloring_conflicts = 0;   ///< G edges joining two nodes of the same colour (odd cycles)
  int conflicts_kept = 0;       ///< removals skipped (boundary edge, or a face would not stay simple)
  int completion_merges = 0;    ///< pairs of single quads merged past the colouring (StaggerResult::completed)
  /// Narrowest block in plan (polygons.h plan_width: 2 × area / diameter) over the median width.
  double min_width_over_median = 0.0;
  int small_merges = 0;         ///< blocks below TessellationOptions::small_block_fraction × the median area merged into a neighbour
  int max_sliding_chain = 0;    ///< longest straight head-joint chain from an open edge, in blocks
  int chain_breaks = 0;         ///< blocks merged to break chains the 2-colouring left
  int reflex_corners_moved = 0; ///< corners moved to make the blocks around them convex (TessellationOptions::reflex_move_fraction)
  int bent_joints_straightened = 0; ///< reflex corners of a two-block joint dropped: the joint runs straight
  int nonconvex_split = 0;      ///< blocks not convex in plan, split into convex pieces
  int max_sliding_chain_quads = 0;  ///< the same on Q before staggering (for comparison)
  int non_convex_blocks = 0;
  /// Pattern quality (issue 18's goals: ≥ 85 % hexagons among interior blocks, areas within a
  /// factor 2.5 of the median): interior = no edge on the boundary of the pattern; areas of the
  /// lifted block polygons over the median of the interior blocks' (largest and smallest).
  int interior_blocks = 0, interior_hexagons = 0;
  double interior_area_max_over_median = 0.0, interior_area_min_over_median = 0.0;
  int invalid_solids = 0;
  double volume_sum = 0.0, shell_volume = 0.0;  ///< Σ block volumes; area(S) × t
  double min_radius_of_curvature = 0.0;
  /// Joint planarity: twist of each side quad (distance of a corner from the plane of the
  /// other three) over t, max and 95th percentile over the joints (pattern edges shared by two
  /// blocks or against an abutment; free faces on open edges are not joints and may twist);
  /// largest angle between a joint axis and its normal [deg]; lean of a joint plane away from
  /// the plane of its edge and mean normal, max and 95th percentile [deg] (joint_axes.h).
  double joint_twist_max = 0.0, joint_twist_p95 = 0.0, joint_axis_deviation_deg = 0.0, joint_lean_deg = 0.0,
         joint_lean_p95_deg = 0.0;
  /// Straight corners made flat (TessellationOptions::straight_corner_deg; those that would fold
  /// inward): how many, the largest inward fold left over all straight corners (sine) and the
  /// largest move of a corner across its chord [m].
  int straight_corners = 0, straight_folded = 0;  ///< made flat; left folded inward (move too long)
  double straight_fold_max = 0.0, straight_shift_max = 0.0;
  double time_joint_axes_s = 0.0;
  double time_quad_mesh_s = 0.0, time_pattern_s = 0.0, time_solids_s = 0.0, time_total_s = 0.0;
};

/// Vertex layout and face roles of one shell block with k corners (pattern polygon of k
/// vertices, counter-clockwise in plan): rows 0..k-1 are the extrados corners (S + t/2 n),
/// rows k..2k-1 the intrados corners (S - t/2 n) of the same pattern vertices, and, when the
/// block is star-shaped from its centre, rows 2k and 2k+1 the extrados and intrados centres.
/// Face indices refer to Block::faces (triangles).
struct ShellBlockLayout {
  int corners = 0;                 ///< k
  int extrados_centre = -1;        ///< row of the extrados centre (-1: not star-shaped)
  int intrados_centre = -1;        ///< row of the intrados centre (-1: not star-shaped)
  std::vector<int> extrados_faces; ///< top surface (fan about the centre, or plan ear clipping)
  std::vector<int> intrados_faces; ///< bottom surface
  std::vector<int> side_faces;     ///< joints: 2 triangles per pattern edge, edge i first
  int extrados_corner(int i) const { return i; }
  int intrados_corner(int i) const { return corners + i; }
};

struct ShellBlocks {
  Eigen::MatrixX3d points;               ///< pattern vertices on S (#P x 3)
  Eigen::MatrixX3d normals;              ///< unit vertex normals of S (#P x 3)
  /// Unit joint axes (#P x 3): every block meeting at a pattern vertex has its corner on this
  /// line; the two axes of a pattern edge are coplanar with it, so side faces are planar
  /// (generator/blocks/joint_axes.h). Equal to `normals` with planar joints off.
  Eigen::MatrixX3d axes;
  std::vector<char> point_supported;     ///< #P
  std::vector<std::vector<int>> quads;   ///< Q's faces (for pictures)
  std::vector<std::array<int, 2>> removed;  ///< removed edges of Q
  std::vector<Block> solids;             ///< #B closed triangle meshes, outward
  std::vector<BlockInfo> info;           ///< #B
  std::vector<SolidCheck> checks;        ///< #B
  std::vector<std::vector<int>> open_edge_points;  ///< open-boundary chains (pattern vertex ids)
  std::vector<ShellBlockLayout> layout;  ///< #B: vertex rows and face roles of each solid
  double thickness = 0.0;                 ///< shell thickness t [m] (corners at ± t/2 from S along the normals, on the axes)
  TessellationMetrics metrics;
};

}  // namespace masonry::gen
