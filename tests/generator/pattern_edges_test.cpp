// The one rule for pattern edges (generator/core/pattern_edges.h), on a 3 × 3 grid of square
// blocks whose roles are known by construction: vertex v = i + 4 j (i, j = 0..3), block
// b = i + 3 j with polygon (i, j), (i+1, j), (i+1, j+1), (i, j+1); the left column of vertices
// supported (a wall), and vertex 3 (one end of the right edge) and the interior vertices 5 and 6
// (a pillar line) as well.
#include <gtest/gtest.h>

#include "generator/core/pattern_edges.h"

namespace masonry::gen {
namespace {

struct Grid {
  std::vector<std::vector<int>> polygons;
  std::vector<char> supported = std::vector<char>(16, 0);
  Grid() {
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) polygons.push_back({i + 4 * j, i + 1 + 4 * j, i + 1 + 4 * (j + 1), i + 4 * (j + 1)});
    for (int v : {0, 4, 8, 12, 3, 5, 6}) supported[size_t(v)] = 1;
  }
};

void expect_grid_roles(const PatternEdges& p) {
  // against the wall: boundary edges with both ends supported, in either order
  EXPECT_EQ(p.role(0, 4), EdgeRole::Abutment);
  EXPECT_EQ(p.role(12, 8), EdgeRole::Abutment);
  // two blocks: an interface, also where both ends are supported (the pillar line 5–6)
  EXPECT_EQ(p.role(1, 5), EdgeRole::Interface);
  EXPECT_EQ(p.role(6, 5), EdgeRole::Interface);
  EXPECT_TRUE(p.interface(9, 10));
  // one block, one end supported or none: a free face
  EXPECT_EQ(p.role(3, 7), EdgeRole::Free);
  EXPECT_EQ(p.role(0, 1), EdgeRole::Free);
  EXPECT_EQ(p.role(14, 15), EdgeRole::Free);
  EXPECT_FALSE(p.joint(7, 11));
  EXPECT_TRUE(p.joint(4, 8));
  // not an edge of the pattern (a diagonal): no blocks, free
  EXPECT_TRUE(p.blocks(0, 5).empty());
  EXPECT_EQ(p.role(0, 5), EdgeRole::Free);
  // blocks of an edge, ascending, whichever way it is asked
  EXPECT_EQ(p.blocks(6, 5), (std::vector<int>{1, 4}));
  EXPECT_EQ(p.blocks(4, 5), (std::vector<int>{0, 3}));
  EXPECT_EQ(p.blocks(15, 11), (std::vector<int>{8}));
  // 3 × 4 horizontal + 4 × 3 vertical edges; 12 interfaces (two per interior grid line of 3 × 2)
  EXPECT_EQ(p.all().size(), 24u);
  int interfaces = 0, abutments = 0;
  for (const auto& [e, bs] : p.all()) {
    EXPECT_LT(e[0], e[1]);
    interfaces += p.role(e[0], e[1]) == EdgeRole::Interface;
    abutments += p.role(e[0], e[1]) == EdgeRole::Abutment;
  }
  EXPECT_EQ(interfaces, 12);
  EXPECT_EQ(abutments, 3);  // the three edges of the left column
  // the boundary of the pattern: every vertex but the four interior ones
  const std::vector<char> boundary = p.boundary_vertices(16);
  for (int v = 0; v < 16; ++v) EXPECT_EQ(boundary[size_t(v)] != 0, !(v == 5 || v == 6 || v == 9 || v == 10)) << v;
}

TEST(PatternEdges, RolesOfAGridWithAWallAPillarLineAndAnOpenEdge) {
  const Grid g;
  expect_grid_roles(PatternEdges(g.polygons, g.supported));
}

TEST(PatternEdges, ReadFromATessellationsBlockInfoTheSame) {
  const Grid g;
  ShellBlocks s;
  s.point_supported = g.supported;
  for (size_t b = 0; b < g.polygons.size(); ++b) {
    BlockInfo inf;
    inf.id = int(b);
    // clockwise polygons: the rule does not depend on orientation
    inf.polygon.assign(g.polygons[b].rbegin(), g.polygons[b].rend());
    s.info.push_back(inf);
  }
  expect_grid_roles(pattern_edges(s));
}

}  // namespace
}  // namespace masonry::gen
