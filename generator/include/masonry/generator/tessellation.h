#pragma once
// Stage 7 (paper §6): the staggered block pattern on the fitted surface S and its solid blocks.
// Q: a quad-dominant remesh of S at block resolution (the form-diagram generator of §4 in plan,
// with S as the target, so the same heuristics apply); F: a smooth 2-RoSy field parallel to
// the open edges; s(e) = |eᵀF(e)| (Eq. 21); the 2-colouring of the graph G whose nodes are the
// edges of Q (per face: its two lowest-score edges; per vertex: its two lowest-score edges),
// by breadth-first search; the first colour's edges are removed → hexagon-dominant, staggered.
// Solids: each block polygon lifted to S and extruded ± thickness/2 along the vertex normals
// of S; side faces of neighbouring blocks use the same points and the same diagonal, so
// interfaces coincide exactly.
#include <Eigen/Core>
#include <array>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "masonry/generator/blocks.h"
#include "masonry/generator/domain.h"
#include "masonry/generator/flow.h"
#include "masonry/generator/form_diagram.h"
#include "masonry/generator/height_field.h"

namespace masonry::gen {

struct TessellationOptions {
  int count = 250;            ///< target number of blocks (used when size == 0)
  double size = 0.0;          ///< target block edge length along the courses [m] (overrides count)
  double thickness = 0.05;    ///< shell thickness t [m]; blocks span ±t/2 along the normals
  int domain_vertices = 10000;
  FlowOptions heuristics;     ///< same heuristics as the form diagram (§6 "Initial quad mesh")
  double convex_tolerance = 0.05;  ///< concavity depth / block diameter above which a block is flagged
  double form_spacing = 0.0;  ///< edge length of the form diagram [m] (0 = unknown): a lower bound of `size`
};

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
  int max_sliding_chain = 0;    ///< longest straight head-joint chain from an open edge, in blocks
  int chain_breaks = 0;         ///< blocks merged to break chains the 2-colouring left
  int nonconvex_split = 0;      ///< blocks not convex in plan, split into convex pieces
  int max_sliding_chain_quads = 0;  ///< the same on Q before staggering (for comparison)
  int non_convex_blocks = 0;
  int invalid_solids = 0;
  double volume_sum = 0.0, shell_volume = 0.0;  ///< Σ block volumes; area(S) × t
  double min_radius_of_curvature = 0.0;
  double time_quad_mesh_s = 0.0, time_pattern_s = 0.0, time_solids_s = 0.0, time_total_s = 0.0;
};

struct Tessellation {
  Eigen::MatrixX3d points;               ///< pattern vertices on S (#P x 3)
  Eigen::MatrixX3d normals;              ///< unit vertex normals of S (#P x 3)
  std::vector<char> point_supported;     ///< #P
  std::vector<std::vector<int>> quads;   ///< Q's faces (for pictures)
  std::vector<std::array<int, 2>> removed;  ///< removed edges of Q
  std::vector<Block> solids;             ///< #B closed triangle meshes, outward
  std::vector<BlockInfo> info;           ///< #B
  std::vector<SolidCheck> checks;        ///< #B
  /// #B: convex pieces each block collides as in a physics engine (empty: the block's own
  /// convex hull stays inside its joint planes); pieces share the block's vertices.
  std::vector<std::vector<Block>> pieces;
  std::vector<Block> supports;           ///< static abutments under supported block faces
  std::vector<std::vector<int>> open_edge_points;  ///< open-boundary chains (pattern vertex ids)
  TessellationMetrics metrics;
};

/// `surface`: S as a height field (e.g. make_mesh_field of the fitted thrust network).
/// \throws InvalidInput naming `where`: thickness ≤ 0 or above the smallest radius of
/// curvature of S, block size below the form-diagram spacing or above half the span.
Tessellation tessellate(const Domain& domain, const HeightField& surface, const std::vector<SupportSpec>& supports,
                        const TessellationOptions& options, const std::string& where);

/// Staggered pattern of a quad-dominant mesh (exposed for tests): removes edges of `faces`
/// by the 2-colouring of G; `score[e]` = s(e) for `edges[e]`; boundary edges are never
/// removed. Returns the merged faces and the removed edges.
struct StaggerResult {
  std::vector<std::vector<int>> faces;
  std::vector<std::array<int, 2>> removed;
  int conflicts = 0, kept = 0;
};
/// `accept` may veto a merged block (e.g. one that is not convex in plan).
StaggerResult stagger(const std::vector<std::vector<int>>& faces, const std::vector<std::array<int, 2>>& edges,
                      const std::vector<double>& score,
                      const std::function<bool(const std::vector<int>&)>& accept = nullptr);

/// Longest chain of consecutive "vertical" edges (score below 0.5·|e|) continuing straight
/// (within 30°) through vertices, starting on `open` boundary vertices, counted in edges.
int longest_sliding_chain(const Eigen::MatrixX3d& points, const std::vector<std::vector<int>>& faces,
                          const std::vector<char>& on_open_edge, const Eigen::MatrixX2d& field_dir);

/// CGAL checks of one solid (closed, manifold, outward, no self-intersection).
SolidCheck check_solid(const Block& b);
/// True when `a`, shrunk about its centroid by the factor (1 - shrink), still touches or
/// penetrates `b` (CGAL do_intersect on the closed triangle meshes, exact predicates): two
/// blocks that only share an interface return false for any shrink > 0.
bool solids_overlap(const Block& a, const Block& b, double shrink = 1e-6);

}  // namespace masonry::gen
