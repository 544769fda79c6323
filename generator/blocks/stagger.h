#pragma once
// Staggering of the quad mesh Q (paper §6): the 2-colouring of the graph G whose nodes are the
// edges of Q (per face: its two lowest-score edges; per vertex: its two lowest-score edges), by
// breadth-first search; the first colour's edges are removed → hexagon-dominant, staggered.
// Then neighbouring quads of a course that both stayed single are paired across their head joint.
// Past the paper: straight head-joint chains from the open edges ("sliding chains") that the
// 2-colouring leaves are measured and broken by further merges.
#include <Eigen/Core>
#include <array>
#include <functional>
#include <vector>

namespace masonry::gen {

/// Staggered pattern of a quad-dominant mesh (exposed for tests): removes edges of `faces`
/// by the 2-colouring of G, then completes single neighbours (StaggerResult::completed);
/// `score[e]` = s(e) for `edges[e]`; boundary edges are never removed. Returns the merged faces
/// and the removed edges.
struct StaggerResult {
  std::vector<std::vector<int>> faces;
  std::vector<std::array<int, 2>> removed;
  int conflicts = 0, kept = 0;
  /// Merges past the colouring: two neighbouring quads of a course that both stayed unmerged,
  /// joined across their head joint (an edge among the two lowest-score edges of both).
  int completed = 0;
};
/// `accept` may veto a merged block (e.g. one that is not convex in plan).
StaggerResult stagger(const std::vector<std::vector<int>>& faces, const std::vector<std::array<int, 2>>& edges,
                      const std::vector<double>& score,
                      const std::function<bool(const std::vector<int>&)>& accept = nullptr);

/// What counts as a sliding chain: it starts with an interior "vertical" edge (a head joint:
/// |ê·F| below `vertical_score`, ê the unit edge in plan, F the course field averaged over its
/// ends) leaving an open boundary vertex, and continues through each vertex along the interior
/// edge closest to straight (3D directions) if that is within `straightness_deg`; it ends where
/// none is, or before an edge that would reach an open boundary vertex. The defaults are those
/// of TessellationOptions.
struct SlidingChainCriteria {
  double vertical_score = 0.5;
  double straightness_deg = 30.0;
};

/// Longest sliding chain of the pattern `faces` on `points`, counted in edges; `on_open`: per
/// point, on an open (unsupported) boundary edge; `field_dir`: per point, the unit course
/// direction in plan.
int longest_sliding_chain(const Eigen::MatrixX3d& points, const std::vector<std::vector<int>>& faces,
                          const std::vector<char>& on_open_edge, const Eigen::MatrixX2d& field_dir,
                          const SlidingChainCriteria& criteria = {});

/// Breaks the sliding chains of two or more edges by merging the two blocks on each chain's
/// second edge (in place; passes over the pattern until nothing changes). A merge is skipped
/// when the two blocks do not form one simple polygon, when the result has more than
/// `max_corners` corners or when `accept` vetoes it (e.g. not convex in plan); a block merges
/// at most once per pass. Returns the number of merges.
int break_sliding_chains(std::vector<std::vector<int>>& blocks, const Eigen::MatrixX3d& points,
                         const std::vector<char>& on_open_edge, const Eigen::MatrixX2d& field_dir,
                         const SlidingChainCriteria& criteria, int max_corners,
                         const std::function<bool(const std::vector<int>&)>& accept);

/// Merges blocks lighter than `min_fraction` × the median block area (lifted polygons of
/// `points`) into a neighbour across a shared edge (in place; passes until nothing changes),
/// smallest first: a sliver between two streamlines of Q, or a half block the colouring left,
/// is a light block with few neighbours that slides out first (Spiral stairs' inner edge). The
/// neighbour is the one giving the smallest merged block that has at most `max_corners` corners,
/// at most `max_fraction` × the median area, is one simple polygon and passes `accept` (e.g.
/// convex in plan); a block merges at most once per pass. Returns the number of merges.
int merge_small_blocks(std::vector<std::vector<int>>& blocks, const Eigen::MatrixX3d& points, double min_fraction,
                       double max_fraction, int max_corners, const std::function<bool(const std::vector<int>&)>& accept);

}  // namespace masonry::gen
