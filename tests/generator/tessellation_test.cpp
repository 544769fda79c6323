// Block tessellation (paper §6): staggered pattern, solids, interfaces. Oracles: the running-bond
// pattern of a regular grid (Fig. 11), closed/manifold/outward solids checked by CGAL, shell
// volume = area × thickness, zero pairwise intersection volume (CGAL corefinement).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <map>
#include <set>

#include "generator/core/errors.h"
#include "generator/tna/metrics.h"
#include "generator/io/scene.h"
#include "generator/blocks/tessellation.h"
#include "test_util.h"
#include "generator/io/targets.h"

using namespace masonry::gen;

namespace {

Domain square(double s = 1.0) { return {{{-s, -s}, {s, -s}, {s, s}, {-s, s}}, {}}; }

}  // namespace


TEST(Stagger, RegularGridBecomesRunningBond) {
  // n x m grid of unit quads, courses along x (F = x): vertical edges are the candidates.
  const int n = 8, m = 5;
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  std::vector<std::vector<int>> faces;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  std::set<std::pair<int, int>> es;
  for (const auto& f : faces)
    for (size_t k = 0; k < 4; ++k) es.insert({std::min(f[k], f[(k + 1) % 4]), std::max(f[k], f[(k + 1) % 4])});
  std::vector<std::array<int, 2>> edges;
  std::vector<double> score;
  for (const auto& [a, b] : es) {
    edges.push_back({a, b});
    score.push_back(b - a == 1 ? 1.0 : 0.0);  // horizontal edges (along F) score 1, vertical 0
  }
  const StaggerResult r = stagger(faces, edges, score);
  EXPECT_EQ(r.conflicts, 0);
  // Every removed edge is vertical and interior; per course, removals alternate, and the
  // removed edges of consecutive courses are offset by one quad (running bond).
  std::map<int, std::set<int>> removed_x;  // course j -> x of removed vertical edges
  for (const auto& e : r.removed) {
    const int a = std::min(e[0], e[1]), b = std::max(e[0], e[1]);
    ASSERT_EQ(b - a, n + 1) << "only vertical edges are removed";
    const int i = a % (n + 1), j = a / (n + 1);
    EXPECT_GT(i, 0);
    EXPECT_LT(i, n);
    removed_x[j].insert(i);
  }
  ASSERT_EQ(int(removed_x.size()), m);
  for (int j = 0; j < m; ++j) {
    const int first = *removed_x[j].begin();
    for (int x : removed_x[j]) EXPECT_EQ((x - first) % 2, 0) << "every second vertical edge in course " << j;
    EXPECT_EQ(int(removed_x[j].size()), (n - first) / 2 + ((n - first) % 2)) << j;
    if (j > 0) {
      EXPECT_NE(first % 2, *removed_x[j - 1].begin() % 2) << "courses " << j - 1 << ", " << j << " offset";
    }
  }
  int hexagons = 0;
  for (const auto& f : r.faces) hexagons += f.size() == 6;
  EXPECT_EQ(hexagons, int(r.removed.size()));
  EXPECT_EQ(int(r.faces.size()), n * m - int(r.removed.size()));
}

TEST(ShellBlocks, DomeBlocksAreValidSolidsThatFillTheShell) {
  auto S = make_expression_field("1.2 - 0.35*(x^2 + y^2)");
  TessellationOptions o;
  o.count = 120;
  o.thickness = 0.06;
  o.domain_vertices = 6000;
  const ShellBlocks t = tessellate(square(), *S, {SupportSpec{SupportSpec::Kind::BoundaryAll, {}}}, o, "dome");
  const auto& m = t.metrics;
  std::printf("blocks %d (hexagons %d), quads %d/%d, removed %d, conflicts %d kept %d, non-convex %d, volume %.5f vs "
              "shell %.5f, chain %d (quads %d), %.3f s\n",
              m.blocks, m.hexagons, m.quads, m.quad_mesh_faces, m.removed_edges, m.coloring_conflicts, m.conflicts_kept,
              m.non_convex_blocks, m.volume_sum, m.shell_volume, m.max_sliding_chain, m.max_sliding_chain_quads, m.time_total_s);
  EXPECT_NEAR(m.blocks, 120, 30);
  EXPECT_EQ(m.invalid_solids, 0);
  for (size_t b = 0; b < t.solids.size(); ++b) {
    EXPECT_TRUE(t.checks[b].ok()) << "block " << b;
    EXPECT_GT(t.info[b].mass.volume, 0) << b;
  }
  EXPECT_NEAR(m.volume_sum / m.shell_volume, 1.0, 0.01);
  // Neighbours share interfaces exactly and do not overlap: the shared side triangles are the
  // same points, and each block shrunk by 1e-6 no longer touches its neighbour (CGAL).
  int pairs = 0;
  for (size_t b = 0; b < t.solids.size() && pairs < 60; b += 2)
    for (int o2 : t.info[b].neighbours) {
      EXPECT_FALSE(solids_overlap(t.solids[b], t.solids[size_t(o2)])) << b << "-" << o2;
      EXPECT_TRUE(solids_overlap(t.solids[b], t.solids[size_t(o2)], -1e-6)) << "grown, they touch: " << b << "-" << o2;
      ++pairs;
    }
  EXPECT_GT(pairs, 20);
  // Supported blocks are those on the boundary; interfaces have positive area.
  int supported = 0;
  for (const auto& inf : t.info) {
    supported += inf.supported;
    for (double a : inf.interface_area) EXPECT_GT(a, 0);
  }
  EXPECT_GT(supported, 10);
}

TEST(ShellBlocks, StaggeringBreaksSlidingChainsAtOpenEdges) {
  // Barrel: supported along y = ±1, open at x = ±1.5; courses follow the open edges.
  Domain d{{{-1.5, -1}, {1.5, -1}, {1.5, 1}, {-1.5, 1}}, {}};
  auto S = make_expression_field("0.8*(1 - y^2) + 0.05");
  const std::vector<SupportSpec> sup = {{SupportSpec::Kind::Polyline, {{-1.5, -1}, {1.5, -1}}},
                                        {SupportSpec::Kind::Polyline, {{-1.5, 1}, {1.5, 1}}}};
  TessellationOptions o;
  o.count = 150;
  o.thickness = 0.06;
  o.domain_vertices = 5000;
  const ShellBlocks t = tessellate(d, *S, sup, o, "barrel");
  const auto& m = t.metrics;
  std::printf("barrel: %d blocks, %d hexagons, sliding chain %d blocks (quad mesh: %d), conflicts %d\n", m.blocks, m.hexagons,
              m.max_sliding_chain, m.max_sliding_chain_quads, m.coloring_conflicts);
  EXPECT_GE(m.max_sliding_chain_quads, 5) << "the unstaggered quad mesh has chains running off the open edge";
  EXPECT_LE(m.max_sliding_chain, 1) << "the staggered pattern breaks them after one block";
  EXPECT_GT(m.hexagons, m.blocks / 2);
  EXPECT_EQ(m.invalid_solids, 0);
  EXPECT_NEAR(m.volume_sum / m.shell_volume, 1.0, 0.01);
  EXPECT_NEAR(double(m.blocks), 150.0, 0.25 * 150);
}

TEST(ShellBlocks, BadInputIsRejected) {
  auto S = make_expression_field("1 - 0.3*(x^2 + y^2)");
  const std::vector<SupportSpec> sup = {{SupportSpec::Kind::BoundaryAll, {}}};
  TessellationOptions o;
  o.domain_vertices = 2000;
  o.thickness = 0;
  EXPECT_THROW(tessellate(square(), *S, sup, o, "t0"), masonry::InvalidInput);
  o.thickness = 0.05;
  o.size = 1.5;  // above half the span
  EXPECT_THROW(tessellate(square(), *S, sup, o, "big"), masonry::InvalidInput);
  o.size = 0.01;
  o.form_spacing = 0.1;  // finer than the form diagram
  EXPECT_THROW(tessellate(square(), *S, sup, o, "fine"), masonry::InvalidInput);
  o.size = 0;
  o.form_spacing = 0;
  o.count = 60;
  o.thickness = 4.0;  // half of it above the radius of curvature (~1.7 m)
  try {
    tessellate(square(), *S, sup, o, "scene.json: /blocks");
    FAIL() << "thick shell accepted";
  } catch (const masonry::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("radius of curvature"), std::string::npos) << e.what();
  }
}


TEST(ShellBlocks, EveryBundledTargetSceneGivesValidNonOverlappingBlocks) {
  for (const char* name : {"default.json", "paraboloid.json", "dome.json", "fig6_heuristics.json"}) {
    Scene sc = load_scene(masonry::test::scene_path(name), {"form_diagram={\"generate\":{\"vertices\":300}}", "fit.max_iterations=300"});
    PreparedForm pf = build_form_diagram(sc);
    const ThrustNetwork net = fit_thrust_network(pf.form, pf.topo, *sc.target, sc.fit);
    const auto S = thrust_surface_field(pf.form, net.form, net.z);
    TessellationOptions o = sc.blocks;
    o.count = 120;
    o.domain_vertices = 4000;
    const ShellBlocks t = tessellate(sc.domain, *S, sc.supports, o, name);
    EXPECT_EQ(t.metrics.invalid_solids, 0) << name;
    for (size_t b = 0; b < t.solids.size(); ++b) EXPECT_TRUE(t.checks[b].ok() && t.info[b].mass.volume > 0) << name << " block " << b;
    EXPECT_NEAR(t.metrics.volume_sum / t.metrics.shell_volume, 1.0, 0.01) << name;
    int pairs = 0;
    for (size_t b = 0; b < t.solids.size(); b += 5)
      for (int o2 : t.info[b].neighbours) {
        EXPECT_FALSE(solids_overlap(t.solids[b], t.solids[size_t(o2)])) << name << " " << b << "-" << o2;
        ++pairs;
      }
    EXPECT_GT(pairs, 10) << name;
    std::printf("%-22s %d blocks, %d hexagons, volume ratio %.4f, chain %d (quads %d)\n", name, t.metrics.blocks,
                t.metrics.hexagons, t.metrics.volume_sum / t.metrics.shell_volume, t.metrics.max_sliding_chain,
                t.metrics.max_sliding_chain_quads);
  }
}
