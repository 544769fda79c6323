#include "generator/blocks/block_info.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <deque>
#include <map>

#include "generator/blocks/polygons.h"
#include "generator/blocks/solids.h"
#include "generator/core/pattern_edges.h"

namespace masonry::gen {
namespace {

// Supported flags and neighbours with interface areas (ascending neighbour ids).
void adjacency(const ShellOffset& shell, const std::vector<char>& point_supported, const std::vector<std::vector<int>>& blocks,
               const PatternEdges& pattern, std::vector<BlockInfo>& info) {
  const int nb = int(blocks.size());
  std::vector<std::map<int, double>> nbr(static_cast<size_t>(nb));
  // ends of supported boundary edges (abutments: one block, both ends supported)
  std::vector<char> on_support_edge(size_t(shell.points.rows()), 0);
  for (const auto& [e, bs] : pattern.all()) {
    if (point_supported[size_t(e[0])] && point_supported[size_t(e[1])]) {
      for (int b : bs) info[size_t(b)].supported = true;  // boundary supports and walls
      if (bs.size() == 1) on_support_edge[size_t(e[0])] = on_support_edge[size_t(e[1])] = 1;
    }
    if (bs.size() == 2) {
      const Eigen::Vector3d t0 = shell.top(e[0]), t1 = shell.top(e[1]), b0 = shell.bot(e[0]), b1 = shell.bot(e[1]);
      const double area = 0.5 * (b1 - b0).cross(t0 - b0).norm() + 0.5 * (t1 - b1).cross(t0 - b1).norm();
      nbr[size_t(bs[0])][bs[1]] += area;
      nbr[size_t(bs[1])][bs[0]] += area;
    }
  }
  // Point supports: a supported vertex at no supported boundary edge — inside the domain (a
  // pillar), or on the boundary (a corner or a point of an open edge resting on a pier). The end
  // vertex of a supported boundary segment is not one: the blocks there rest on the segment.
  for (int b = 0; b < nb; ++b)
    for (int v : blocks[size_t(b)])
      if (point_supported[size_t(v)] && !on_support_edge[size_t(v)]) info[size_t(b)].supported = true;
  for (int b = 0; b < nb; ++b)
    for (const auto& [o, a] : nbr[size_t(b)]) info[size_t(b)].neighbours.push_back(o), info[size_t(b)].interface_area.push_back(a);
}

// Breadth-first layers over the neighbour graph from the blocks touching a `seed` vertex.
void courses(const std::vector<std::vector<int>>& blocks, const std::vector<char>& seed_vertex, std::vector<BlockInfo>& info) {
  const int nb = int(blocks.size());
  std::deque<int> qq;
  std::vector<int> depth(static_cast<size_t>(nb), -1);
  for (int b = 0; b < nb; ++b) {
    bool seed = false;
    for (int v : blocks[size_t(b)]) seed = seed || seed_vertex[size_t(v)] != 0;
    if (seed) depth[size_t(b)] = 0, qq.push_back(b);
  }
  while (!qq.empty()) {
    const int b = qq.front();
    qq.pop_front();
    for (int o : info[size_t(b)].neighbours)
      if (depth[size_t(o)] < 0) depth[size_t(o)] = depth[size_t(b)] + 1, qq.push_back(o);
  }
  for (int b = 0; b < nb; ++b) info[size_t(b)].course = std::max(0, depth[size_t(b)]);
}

}  // namespace

std::vector<BlockInfo> block_info(const Eigen::MatrixX3d& points, const Eigen::MatrixX3d& normals,
                                  const Eigen::MatrixX3d& axes, const std::vector<char>& point_supported, const std::vector<std::vector<int>>& blocks,
                                  const std::vector<char>& on_open, bool any_open, double thickness) {
  std::vector<BlockInfo> info(blocks.size());
  for (size_t b = 0; b < blocks.size(); ++b) {
    info[b].id = int(b);
    info[b].polygon = blocks[b];
  }
  const ShellOffset shell{points, normals, axes, 0.5 * thickness};
  adjacency(shell, point_supported, blocks, PatternEdges(blocks, point_supported), info);
  courses(blocks, any_open ? on_open : point_supported, info);
  return info;
}

std::vector<std::vector<int>> open_edge_points(const std::vector<char>& point_supported,
                                               const std::vector<std::vector<int>>& blocks, const std::vector<char>& on_open) {
  std::vector<std::vector<int>> out;
  const PatternEdges pattern(blocks, point_supported);
  for (const auto& [e, bs] : pattern.all())  // free faces (pattern_edges.h) along the open boundary
    if (pattern.role(e[0], e[1]) == EdgeRole::Free && on_open[size_t(e[0])] && on_open[size_t(e[1])])
      out.push_back({e[0], e[1]});
  return out;
}

}  // namespace masonry::gen
