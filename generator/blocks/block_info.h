#pragma once
// Per-block data of the staggered pattern (paper §6): adjacency and interface areas, supported
// blocks, courses (breadth-first layers), and the open boundary edges.
#include <Eigen/Core>
#include <vector>

#include "generator/core/shell_blocks.h"

namespace masonry::gen {

/// BlockInfo of each block polygon of `blocks` (ids into `points`): id, polygon, neighbours
/// (ascending) with their interface areas (the shared side quad between S ± thickness/2 along
/// the joint `axes` (ShellOffset), as two triangles), `supported` (an edge with both ends in
/// `point_supported`, or a supported vertex that is off the pattern's boundary — a pillar — or on
/// it with no supported boundary edge there — a corner or open edge resting on a pier) and
/// `course` (breadth-first layer from the blocks touching `on_open` vertices when `any_open`,
/// else from the blocks touching a supported vertex; unreachable blocks get 0). Mass,
/// concavity and convexity are left for the solids.
std::vector<BlockInfo> block_info(const Eigen::MatrixX3d& points, const Eigen::MatrixX3d& normals,
                                  const Eigen::MatrixX3d& axes, const std::vector<char>& point_supported, const std::vector<std::vector<int>>& blocks,
                                  const std::vector<char>& on_open, bool any_open, double thickness);

/// The pattern's open boundary edges (pattern vertex pairs, in (min, max) order): boundary edges
/// of `blocks` with both ends on `on_open` vertices and not both supported.
std::vector<std::vector<int>> open_edge_points(const std::vector<char>& point_supported,
                                               const std::vector<std::vector<int>>& blocks, const std::vector<char>& on_open);

}  // namespace masonry::gen
