#pragma once
// Stage 7 (paper §6): the staggered block pattern on the fitted surface S and its solid blocks.
// Q: a quad-dominant remesh of S at block resolution (the form-diagram generator of §4 in plan,
// with S as the target, so the same heuristics apply); F: a smooth 2-RoSy field parallel to
// the open edges; s(e) = |eᵀF(e)| (Eq. 21); the 2-colouring of the graph G whose nodes are the
// edges of Q (per face: its two lowest-score edges; per vertex: its two lowest-score edges),
// by breadth-first search; the first colour's edges are removed → hexagon-dominant, staggered.
// Solids: each block polygon lifted to S and extruded ± thickness/2 (along the normals of S)
// with its corners on the joint axes (joint_axes.h), so that every side face is a planar quad;
// side faces of neighbouring blocks use the same points and the same diagonal, so interfaces
// coincide exactly.
// The steps of tessellate() are declared in quad_mesh.h, course_field.h, stagger.h, polygons.h,
// block_info.h and solids.h (stagger.h and solids.h are included here for this header's users).
#include <Eigen/Core>
#include <array>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "generator/blocks/joint_axes.h"
#include "generator/blocks/solids.h"
#include "generator/blocks/stagger.h"
#include "generator/core/block.h"
#include "generator/core/shell_blocks.h"
#include "generator/core/domain.h"
#include "generator/form/flow.h"
#include "generator/tna/form_diagram.h"
#include "generator/core/height_field.h"

namespace masonry::gen {

struct TessellationOptions {
  int count = 250;            ///< target number of blocks (used when size == 0)
  double size = 0.0;          ///< target block edge length along the courses [m] (overrides count)
  double thickness = 0.05;    ///< shell thickness t [m]; blocks span ±t/2 along the normals
  int domain_vertices = 10000;
  FlowOptions heuristics;     ///< same heuristics as the form diagram (§6 "Initial quad mesh")
  /// Planar joints (joint_axes.h): corners on axes chosen so that every side face is planar;
  /// false: along the vertex normals as in the paper (side quads twist).
  bool planar_joints = true;
  /// With planar joints: a block's corner whose interior angle in plan is within this of 180°
  /// (the middle of a merged hexagon's long side) moves across its chord so that its two
  /// joints become one plane (joint_axes.h, StraightCorner); 0: no corner moves, and the fold
  /// there makes the block a compound of convex pieces in Bullet.
  double straight_corner_deg = 20.0;
  double convex_tolerance = 0.05;  ///< concavity depth / block diameter above which a block is flagged
  double form_spacing = 0.0;  ///< edge length of the form diagram [m] (0 = unknown): a lower bound of `size`
  // Pattern heuristics (the defaults are those the bundled scenes were made with); d is the
  // block size (`size`, or the one derived from `count`).
  /// Accepted relative deviation of Q's vertex count from its target (RemeshOptions::tolerance).
  double remesh_tolerance = 0.1;
  /// Count correction (count mode only): the number of blocks is predicted as #faces(Q) − this ×
  /// #quads(Q) (a hexagon per two quads, less the merges the stagger skips).
  double count_merge_fraction = 0.45;
  /// Count correction: when the prediction is off `count` by more than this (relative), Q is
  /// remeshed once with its vertex target divided by prediction / count.
  double count_tolerance = 0.1;
  /// Edges of Q shorter than this × d are collapsed before staggering (collapse_short_edges).
  double short_edge_fraction = 0.15;
  /// Thickness check (t/2 must stay below the smallest radius of curvature of S): edges of Q
  /// whose end normals turn by this or more are creases, ignored.
  double curvature_crease_deg = 30.0;
  /// Thickness check: edges of Q shorter than this × d are ignored.
  double curvature_min_edge_fraction = 0.3;
  /// Blocks are convex in plan within this (convex_in_plan): no merge (stagger, chain breaking)
  /// may make a corner turn clockwise by more, and blocks that do are split into convex pieces.
  double convex_in_plan_deg = 10.0;
  /// Before the split (relax_reflex_corners): a reflex corner of a joint between two blocks only
  /// is dropped (the joint runs straight); another moves by at most this × its shortest edge
  /// when that makes every block around it convex. 0: off, every such block is split.
  double reflex_move_fraction = 0.5;
  /// ... and, when set, neither may leave a block smaller in plan than the smallest piece the
  /// split would cut there (the resolution whose smallest block is the larger wins). Off by
  /// default: it widened the narrowest block on 11 of 43 scenes but changed no verdict for the
  /// better (benchmarks/results/2core-x86_64/reflex_corners/README.md, "Keeping block areas").
  bool reflex_keep_areas = false;
  /// Sliding chains (straight head-joint lines from an open edge, broken by merges): an edge is
  /// a head joint when |ê·F| is below this (ê the unit edge in plan, F the course field).
  double chain_vertical_score = 0.5;
  /// Sliding chains continue through a vertex within this of straight.
  double chain_straightness_deg = 30.0;
  /// A chain-breaking merge may make a block of at most this many corners.
  int chain_merge_max_corners = 10;
  /// Blocks of a lifted area below this × the median merge into a neighbour (merge_small_blocks;
  /// 0: off). Off by default: at 0.4 (1 / 2.5, the lower end of issue 18's area goal) it raised
  /// the smallest interior area / median to 0.19–0.43 on four paper scenes, but Jerónimos then
  /// collapsed in Bullet (two interior blocks near a pillar slid out of the shell from 0.2 s on;
  /// without the merge it stands): notes/blocks.md ...
  double small_block_fraction = 0.0;
  /// ... when the merged block stays within this × the median (the area goal of issue 18) and
  /// has at most chain_merge_max_corners corners.
  double small_merge_max_fraction = 2.5;
};

/// The driver of §6, in steps: block size d from `count` or `size`; Q, the quad-dominant remesh
/// of S at block resolution (generate_form_diagram with S as the target; one count correction);
/// Q lifted onto S, its short edges collapsed (quad_mesh.h), vertex normals and the thickness
/// against the smallest radius of curvature; F, the 2-RoSy course field, and the edge scores
/// (course_field.h); stagger, sliding-chain breaking (stagger.h) and the convex split of blocks
/// not convex in plan (polygons.h); adjacency, courses and supports (block_info.h); solids and
/// their checks (solids.h).
/// `surface`: S as a height field (e.g. make_mesh_field of the fitted thrust network).
/// \throws InvalidInput naming `where`: thickness ≤ 0 or above the smallest radius of
/// curvature of S, block size below the form-diagram spacing or above half the span.
ShellBlocks tessellate(const Domain& domain, const HeightField& surface, const std::vector<SupportSpec>& supports,
                        const TessellationOptions& options, const std::string& where);

}  // namespace masonry::gen
