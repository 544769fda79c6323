#include "generator/core/pattern_edges.h"

#include <algorithm>

namespace masonry::gen {

namespace {
std::array<int, 2> key(int u, int v) { return {std::min(u, v), std::max(u, v)}; }
}  // namespace

PatternEdges::PatternEdges(const std::vector<std::vector<int>>& polygons, const std::vector<char>& point_supported)
    : supported_(point_supported) {
  for (int b = 0; b < int(polygons.size()); ++b) {
    const auto& f = polygons[size_t(b)];
    for (size_t k = 0; k < f.size(); ++k) {
      edges_[key(f[k], f[(k + 1) % f.size()])].push_back(b);
    }
  }
}

const std::vector<int>& PatternEdges::blocks(int u, int v) const {
  static const std::vector<int> none;
  const auto it = edges_.find(key(u, v));
  return it == edges_.end() ? none : it->second;
}

EdgeRole PatternEdges::role(int u, int v) const {
  const std::vector<int>& bs = blocks(u, v);
  if (bs.size() > 1) return EdgeRole::Interface;
  const auto on = [&](int p) { return p >= 0 && size_t(p) < supported_.size() && supported_[size_t(p)]; };
  if (bs.size() == 1 && on(u) && on(v)) return EdgeRole::Abutment;
  return EdgeRole::Free;
}

std::vector<char> PatternEdges::boundary_vertices(std::size_t vertices) const {
  std::vector<char> out(vertices, 0);
  for (const auto& [e, bs] : edges_)
    if (bs.size() == 1) out[size_t(e[0])] = out[size_t(e[1])] = 1;
  return out;
}

PatternEdges pattern_edges(const ShellBlocks& s) {
  std::vector<std::vector<int>> polygons;
  polygons.reserve(s.info.size());
  for (const BlockInfo& inf : s.info) polygons.push_back(inf.polygon);
  return PatternEdges(polygons, s.point_supported);
}

}  // namespace masonry::gen
