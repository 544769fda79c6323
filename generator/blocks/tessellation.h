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
  double convex_tolerance = 0.05;  ///< concavity depth / block diameter above which a block is flagged
  double form_spacing = 0.0;  ///< edge length of the form diagram [m] (0 = unknown): a lower bound of `size`
};

/// `surface`: S as a height field (e.g. make_mesh_field of the fitted thrust network).
/// \throws InvalidInput naming `where`: thickness ≤ 0 or above the smallest radius of
/// curvature of S, block size below the form-diagram spacing or above half the span.
ShellBlocks tessellate(const Domain& domain, const HeightField& surface, const std::vector<SupportSpec>& supports,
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
