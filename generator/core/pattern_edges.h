#pragma once
// The edges of a block pattern and the one rule for what each of them is, read by the block
// stage (joint axes, straight corners, block info), the physics (collision pieces, abutments,
// fixed blocks) and through them the static verifier — so that "which faces are joints" is
// decided in one place:
//   - an edge of two blocks is an interface (a joint between them);
//   - an edge of one block with both ends supported faces an abutment (a joint against it);
//   - any other edge of one block is a free face on an open edge: it touches nothing, so it need
//     not be planar and no collision shape has to respect it.
#include <array>
#include <map>
#include <vector>

#include "generator/core/shell_blocks.h"

namespace masonry::gen {

enum class EdgeRole : char { Interface, Abutment, Free };

class PatternEdges {
 public:
  /// `polygons`: the blocks' pattern polygons (vertex ids, either orientation); `point_supported`:
  /// per pattern vertex, on a support.
  PatternEdges(const std::vector<std::vector<int>>& polygons, const std::vector<char>& point_supported);

  /// Blocks whose polygon has the edge {u, v} (either order), ascending, a block once per side it
  /// has there; empty for no edge.
  const std::vector<int>& blocks(int u, int v) const;
  /// Interface, Abutment or Free as above; Free for a pair that is no edge of the pattern.
  EdgeRole role(int u, int v) const;
  /// A face against something (an interface or an abutment).
  bool joint(int u, int v) const { return role(u, v) != EdgeRole::Free; }
  /// Shared by two blocks.
  bool interface(int u, int v) const { return role(u, v) == EdgeRole::Interface; }
  /// Every edge {u, v} with u < v, in lexicographic order, with its blocks.
  const std::map<std::array<int, 2>, std::vector<int>>& all() const { return edges_; }
  /// Per vertex: on an edge of one block (the boundary of the pattern).
  std::vector<char> boundary_vertices(std::size_t vertices) const;

 private:
  std::map<std::array<int, 2>, std::vector<int>> edges_;
  std::vector<char> supported_;
};

/// The edges of a tessellation's pattern (the polygons of `s.info`, `s.point_supported`).
PatternEdges pattern_edges(const ShellBlocks& s);

}  // namespace masonry::gen
