// Block tessellation (paper §6): staggered pattern, solids, interfaces. Oracles: the running-bond
// pattern of a regular grid (Fig. 11), closed/manifold/outward solids checked by CGAL, shell
// volume = area × thickness, zero pairwise intersection volume (CGAL corefinement).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <set>

#include "generator/blocks/block_info.h"
#include "generator/blocks/course_field.h"
#include "generator/blocks/polygons.h"
#include "generator/blocks/quad_mesh.h"
#include "generator/core/errors.h"
#include "generator/form/domain_mesh.h"
#include "generator/tna/metrics.h"
#include "generator/io/scene.h"
#include "generator/blocks/tessellation.h"
#include "test_util.h"
#include "generator/io/targets.h"

using namespace masonry::gen;

namespace {

Domain square(double s = 1.0) { return {{{-s, -s}, {s, -s}, {s, s}, {-s, s}}, {}}; }

Eigen::MatrixX3d plan_points(const std::vector<Eigen::Vector2d>& p, double z = 0.0) {
  Eigen::MatrixX3d P(Eigen::Index(p.size()), 3);
  for (size_t i = 0; i < p.size(); ++i) P.row(Eigen::Index(i)) << p[i].x(), p[i].y(), z;
  return P;
}

double plan_area(const Eigen::MatrixX3d& P, const std::vector<int>& loop) {
  double a = 0;
  for (size_t k = 0; k < loop.size(); ++k) {
    const int i = loop[k], j = loop[(k + 1) % loop.size()];
    a += P(i, 0) * P(j, 1) - P(j, 0) * P(i, 1);
  }
  return 0.5 * a;
}

// (n+1) x (m+1) grid of unit quads, counter-clockwise; vertex (i, j) = j (n + 1) + i.
std::vector<std::vector<int>> grid_quads(int n, int m, Eigen::MatrixX3d& P) {
  std::vector<Eigen::Vector2d> pts;
  for (int j = 0; j <= m; ++j)
    for (int i = 0; i <= n; ++i) pts.emplace_back(i, j);
  P = plan_points(pts);
  std::vector<std::vector<int>> faces;
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return faces;
}

}  // namespace

// --- polygons -----------------------------------------------------------------------------

TEST(Polygons, MergedLoopOfTwoSquaresIsTheirOutline) {
  const Eigen::MatrixX3d P = plan_points({{0, 0}, {1, 0}, {2, 0}, {2, 1}, {1, 1}, {0, 1}});
  const std::vector<std::vector<int>> faces = {{0, 1, 4, 5}, {1, 2, 3, 4}};
  const std::vector<int> loop = merged_loop(faces, {0, 1}, {edge_key(1, 4)});
  ASSERT_EQ(loop.size(), 6u);
  EXPECT_NEAR(plan_area(P, loop), 2.0, 1e-15) << "counter-clockwise outline of both squares";
  // Without removing the shared edge the union's boundary is not one simple polygon.
  EXPECT_TRUE(merged_loop(faces, {0, 1}, {}).empty());
  // Two squares touching at one corner only pinch there.
  const std::vector<std::vector<int>> corner = {{0, 1, 4, 5}, {4, 3, 6, 7}};
  EXPECT_TRUE(merged_loop(corner, {0, 1}, {}).empty());
}

TEST(Polygons, ConvexInPlanToleratesSmallClockwiseTurns) {
  // A quad turning clockwise by 5° at vertex 1: accepted within 10°, rejected within 2°.
  const double a = 5.0 * M_PI / 180.0;
  const Eigen::MatrixX3d P = plan_points({{0, 0}, {1, 0}, {1 + std::cos(a), -std::sin(a)}, {1, 1}});
  const std::vector<int> loop = {0, 1, 2, 3};
  EXPECT_TRUE(convex_in_plan(P, loop, 10.0));
  EXPECT_FALSE(convex_in_plan(P, loop, 2.0));
  EXPECT_TRUE(convex_in_plan(plan_points({{0, 0}, {1, 0}, {1, 1}, {0, 1}}), loop, 0.0));
}

TEST(Polygons, LShapeIsClippedAndSplitIntoConvexPieces) {
  // L of three unit squares; its reflex corner is vertex 3.
  const Eigen::MatrixX3d P = plan_points({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}});
  const std::vector<int> L = {0, 1, 2, 3, 4, 5};
  std::vector<Eigen::Vector2d> plan;
  for (int v : L) plan.push_back(P.row(v).head<2>().transpose());
  const auto tris = ear_clip(plan);
  ASSERT_EQ(tris.size(), 4u);
  double sum = 0;
  for (const auto& t : tris) {
    const double ar = plan_area(P, {t[0], t[1], t[2]});
    EXPECT_GT(ar, 0.0);
    sum += ar;
  }
  EXPECT_NEAR(sum, 3.0, 1e-14);
  const auto pieces = convex_pieces(P, L, 10.0);
  // Hertel–Mehlhorn: at least 2 (the L is not convex), at most 2r + 1 = 3 (r = 1 reflex corner).
  EXPECT_GE(pieces.size(), 2u);
  EXPECT_LE(pieces.size(), 3u);
  sum = 0;
  for (const auto& q : pieces) {
    EXPECT_TRUE(convex_in_plan(P, q, 10.0));
    sum += plan_area(P, q);
  }
  EXPECT_NEAR(sum, 3.0, 1e-14);
  std::vector<std::vector<int>> polys = {L, {0, 1, 2, 5}};
  EXPECT_EQ(split_nonconvex(polys, P, 10.0), 1);
  EXPECT_EQ(polys.size(), pieces.size() + 1);
}

TEST(Polygons, ConvexSplitCutsTheLAlongItsOnlyTwoPieceDiagonal) {
  // The L's only convex 2-piece split without new vertices is the diagonal from the reflex
  // corner (1, 1) to (0, 0): two quads of area 1.5 and diameter √5, width 3 / √5.
  const Eigen::MatrixX3d P = plan_points({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}});
  const auto pieces = convex_pieces(P, {0, 1, 2, 3, 4, 5}, 10.0);
  ASSERT_EQ(pieces.size(), 2u);
  for (const auto& q : pieces) {
    EXPECT_NEAR(plan_area(P, q), 1.5, 1e-14);
    EXPECT_NEAR(plan_width(P, q), 3 / std::sqrt(5.0), 1e-12);
  }
}

TEST(Polygons, ConvexSplitOfRandomStarPolygonsTilesThemWithConvexPieces) {
  // 300 seeded star-shaped polygons (6-12 corners, radii 0.3-1): the pieces are convex within
  // the tolerance, use only the polygon's corners, and their areas add up to the polygon's.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  int split = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 6 + int(u(rng) * 7);
    std::vector<Eigen::Vector2d> pts;
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * (k + 0.8 * u(rng)) / n, r = 0.3 + 0.7 * u(rng);
      pts.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    const Eigen::MatrixX3d P = plan_points(pts);
    std::vector<int> loop(static_cast<size_t>(n));
    for (int k = 0; k < n; ++k) loop[size_t(k)] = k;
    if (convex_in_plan(P, loop, 10.0)) continue;
    ++split;
    const auto pieces = convex_pieces(P, loop, 10.0);
    double area = 0;
    for (const auto& q : pieces) {
      EXPECT_GE(q.size(), 3u);
      EXPECT_TRUE(convex_in_plan(P, q, 10.0)) << "trial " << trial;
      const double a = plan_area(P, q);
      EXPECT_GT(a, 0.0) << "trial " << trial;
      area += a;
    }
    EXPECT_NEAR(area, plan_area(P, loop), 1e-12) << "trial " << trial;
  }
  EXPECT_GT(split, 200);
}

TEST(Polygons, ABentJointBetweenTwoBlocksRunsStraight) {
  // Two 1 x 1 squares side by side whose common edge bends at its midpoint v = (1 + 0.2, 0.5):
  // the left block is reflex at v by 2·atan(0.2/0.5) = 43.6°. v belongs to these two blocks only,
  // so both drop it: two unit squares again, nothing moved, nothing left to split.
  Eigen::MatrixX3d P = plan_points({{0, 0}, {1, 0}, {2, 0}, {2, 1}, {1, 1}, {0, 1}, {1.2, 0.5}});
  std::vector<std::vector<int>> polys = {{0, 1, 6, 4, 5}, {1, 2, 3, 4, 6}};
  EXPECT_FALSE(convex_in_plan(P, polys[1], 10.0));
  const Eigen::MatrixX3d before = P;
  const ReflexRelaxation r = relax_reflex_corners(polys, P, {}, 10.0, 0.5, true, [](double, double) { return 0.0; });
  EXPECT_EQ(r.removed, 1);
  EXPECT_EQ(r.moved, 0);
  EXPECT_EQ(polys[0], (std::vector<int>{0, 1, 4, 5}));
  EXPECT_EQ(polys[1], (std::vector<int>{1, 2, 3, 4}));
  EXPECT_TRUE((P - before).isZero());
  for (const auto& q : polys) EXPECT_NEAR(plan_area(P, q), 1.0, 1e-15);
}

TEST(Polygons, AJointRunsStraightOnlyIfNoBlockEndsSmallerThanTheSplitsSmallestPiece) {
  // A unit square (x from 0 to 1) and a thin block w wide (x from 1 to 1 + w); their joint
  // bulges into the square at v = (0.8, 0.5), so the square is reflex at v and the thin block
  // has the triangle (1,0)-(0.8,0.5)-(1,1) of area 0.1 extra. Straightening hands it back,
  // leaving the thin block at w; the split cuts the square at v instead. The smallest piece of
  // that split (convex_pieces, computed here) against w decides: the resolution whose smallest
  // block is the larger is taken, whichever it is (w = 0.3: straighten; w = 0.02: split).
  for (const double w : {0.3, 0.02}) {
    Eigen::MatrixX3d P = plan_points({{0, 0}, {1, 0}, {1 + w, 0}, {1 + w, 1}, {1, 1}, {0, 1}, {0.8, 0.5}});
    std::vector<std::vector<int>> polys = {{0, 1, 6, 4, 5}, {1, 2, 3, 4, 6}};
    ASSERT_FALSE(convex_in_plan(P, polys[0], 10.0));
    ASSERT_NEAR(plan_area(P, polys[1]), w + 0.1, 1e-15);
    double split_piece = INFINITY;
    for (const auto& piece : convex_pieces(P, polys[0], 10.0)) split_piece = std::min(split_piece, plan_area(P, piece));
    const bool straighten = w >= split_piece;
    EXPECT_EQ(straighten, w == 0.3) << "w " << w << ": the split's smallest piece is " << split_piece;
    for (const bool keep : {true, false}) {
      Eigen::MatrixX3d Q = P;
      std::vector<std::vector<int>> q = polys;
      const ReflexRelaxation r = relax_reflex_corners(q, Q, {}, 10.0, 0.5, keep, [](double, double) { return 0.0; });
      // without the bound the joint always runs straight
      EXPECT_EQ(r.removed, !keep || straighten ? 1 : 0) << "w " << w << " keep " << keep;
      EXPECT_EQ(r.moved, 0) << "w " << w << " keep " << keep;
      split_nonconvex(q, Q, 10.0);
      double smallest = INFINITY, total = 0;
      for (const auto& b : q) smallest = std::min(smallest, plan_area(Q, b)), total += plan_area(Q, b);
      EXPECT_NEAR(total, 1 + w, 1e-12);
      if (keep) {
        EXPECT_NEAR(smallest, std::max(w, std::min(split_piece, w + 0.1)), 1e-12) << "w " << w;
      }
    }
  }
}

TEST(Polygons, ReflexCornersOfAPerturbedGridMoveUntilEveryQuadIsConvex) {
  // 100 seeded 8 x 8 grids of unit quads whose interior vertices are displaced by up to 0.45 in
  // each direction: some quads turn reflex by more than 10°. Every interior vertex has four
  // quads, so corners move. Invariants against the geometry itself: the outline (and so the
  // total area) is unchanged, every quad keeps a positive area, no corner's cross product of
  // its edges decreases below min(0, before), every move is within half the shortest edge at the vertex, and its z is the
  // height function's; no convex quad turns reflex, reflex quads become fewer. Even trials with
  // keep_areas, odd ones without.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.45, 0.45);
  const int n = 8;
  int reflex_before = 0, reflex_after = 0, moved = 0;
  auto height = [](double x, double y) { return 0.1 * x * x - 0.05 * y; };
  for (int trial = 0; trial < 100; ++trial) {
    std::vector<Eigen::Vector2d> pts;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        const bool interior = i > 0 && i < n && j > 0 && j < n;
        pts.emplace_back(i + (interior ? u(rng) : 0.0), j + (interior ? u(rng) : 0.0));
      }
    Eigen::MatrixX3d P = plan_points(pts);
    std::vector<std::vector<int>> quads;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int a = j * (n + 1) + i;
        quads.push_back({a, a + 1, a + n + 2, a + n + 1});
      }
    auto min_turn = [&](const Eigen::MatrixX3d& X, const std::vector<int>& q) {
      double m = INFINITY;
      for (size_t k = 0; k < q.size(); ++k) {
        const Eigen::Vector2d p0 = X.row(q[(k + 3) % 4]).head<2>(), p1 = X.row(q[k]).head<2>(), p2 = X.row(q[(k + 1) % 4]).head<2>();
        const Eigen::Vector2d e = p1 - p0, f = p2 - p1;
        m = std::min(m, e.x() * f.y() - e.y() * f.x());
      }
      return m;
    };
    std::vector<double> turn_before;
    std::vector<char> convex_before;
    for (const auto& q : quads) {
      convex_before.push_back(convex_in_plan(P, q, 10.0));
      reflex_before += !convex_before.back();
      turn_before.push_back(min_turn(P, q));
    }
    const Eigen::MatrixX3d before = P;
    const ReflexRelaxation r = relax_reflex_corners(quads, P, {}, 10.0, 0.5, trial % 2 == 0, height);
    EXPECT_EQ(r.removed, 0);
    moved += r.moved;
    double area = 0;
    for (size_t f = 0; f < quads.size(); ++f) {
      ASSERT_EQ(quads[f].size(), 4u);
      const double a = plan_area(P, quads[f]);
      EXPECT_GT(a, 0.0) << "trial " << trial << " quad " << f;
      area += a;
      reflex_after += !convex_in_plan(P, quads[f], 10.0);
      if (convex_before[f]) {
        EXPECT_TRUE(convex_in_plan(P, quads[f], 10.0)) << "trial " << trial << " quad " << f;
      }
      // a quad's worst corner (the cross product of its edges): no worse than before
      EXPECT_GE(min_turn(P, quads[f]), std::min(turn_before[f], 0.0) - 1e-9) << "trial " << trial << " quad " << f;
    }
    EXPECT_NEAR(area, double(n * n), 1e-9) << "trial " << trial << ": the outline is fixed";
    for (Eigen::Index v = 0; v < P.rows(); ++v) {
      const double d = (P.row(v) - before.row(v)).head<2>().norm();
      if (d == 0) continue;
      const int i = int(v) % (n + 1), j = int(v) / (n + 1);
      ASSERT_TRUE(i > 0 && i < n && j > 0 && j < n) << "only interior vertices move";
      double shortest = INFINITY;
      for (const int w : {int(v) - 1, int(v) + 1, int(v) - n - 1, int(v) + n + 1})
        shortest = std::min(shortest, (before.row(w) - before.row(v)).head<2>().norm());
      EXPECT_LE(d, 0.5 * shortest + 1e-12);
      EXPECT_NEAR(P(v, 2), height(P(v, 0), P(v, 1)), 1e-15);
    }
  }
  std::printf("perturbed grids: %d reflex quads, %d corners moved, %d reflex quads left\n", reflex_before, moved, reflex_after);
  EXPECT_GT(reflex_before, 40);
  EXPECT_GT(moved, 20);
  EXPECT_LT(reflex_after, reflex_before / 2) << reflex_before << " reflex quads before, " << reflex_after << " after";
}

TEST(Polygons, PlanWidthIsTwiceTheAreaOverTheDiameter) {
  // 2 x 1 rectangle: area 2, diagonal √5; a cap triangle of height h on a base of 2: h.
  const Eigen::MatrixX3d P = plan_points({{0, 0}, {2, 0}, {2, 1}, {0, 1}, {1, 1.004}});
  EXPECT_NEAR(plan_width(P, {0, 1, 2, 3}), 4 / std::sqrt(5.0), 1e-14);
  EXPECT_NEAR(plan_width(P, {3, 2, 4}), 0.004, 1e-12);
  EXPECT_NEAR(plan_width(P, {3, 4, 2}), 0.004, 1e-12) << "either orientation";
}

// --- Q on S ----------------------------------------------------------------------------------

TEST(QuadMesh, ShortEdgesCollapseToMidpointsOrToTheSupportedEnd) {
  // 3 x 2 quads, the middle column 0.05 wide: its three horizontal edges (two on the boundary,
  // one interior) are short. Without supports each merges at its midpoint x = 1.025, lifted
  // onto the surface z = 0.4; the two sliver quads vanish.
  auto S = make_expression_field("0.4");
  const double xs[4] = {0, 1, 1.05, 2.05};
  std::vector<Eigen::Vector2d> xy;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i) xy.emplace_back(xs[i], j);
  auto id = [](int i, int j) { return 4 * j + i; };
  std::vector<std::vector<int>> grid;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i) grid.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  auto used = [](const std::vector<std::vector<int>>& faces) {
    std::set<int> u;
    for (const auto& f : faces) u.insert(f.begin(), f.end());
    return u;
  };
  Eigen::MatrixX3d P = plan_points(xy, 0.0);
  std::vector<std::vector<int>> faces = grid;
  EXPECT_EQ(collapse_short_edges(P, faces, std::vector<char>(12, 0), 0.15, *S), 3);
  ASSERT_EQ(faces.size(), 4u);
  for (const auto& f : faces) EXPECT_EQ(f.size(), 4u);
  int middle = 0;
  for (int v : used(faces)) {
    if (P(v, 0) > 0.5 && P(v, 0) < 1.5) {
      ++middle;
      EXPECT_NEAR(P(v, 0), 1.025, 1e-15);
      EXPECT_EQ(P(v, 2), 0.4);
    }
  }
  EXPECT_EQ(middle, 3);
  // A supported interior vertex (a pillar at (1.05, 1)) stays where it is; its unsupported
  // neighbour (1, 1) is merged into it.
  P = plan_points(xy, 0.0);
  faces = grid;
  std::vector<char> sup(12, 0);
  sup[size_t(id(2, 1))] = 1;
  EXPECT_EQ(collapse_short_edges(P, faces, sup, 0.15, *S), 3);
  ASSERT_EQ(faces.size(), 4u);
  const std::set<int> u = used(faces);
  EXPECT_TRUE(u.count(id(2, 1)) && !u.count(id(1, 1)));
  EXPECT_EQ(P(id(2, 1), 0), 1.05);
  EXPECT_EQ(P(id(2, 1), 2), 0.0);
  // Nothing below the threshold: unchanged.
  faces = grid;
  EXPECT_EQ(collapse_short_edges(P, faces, sup, 0.01, *S), 0);
  EXPECT_EQ(faces, grid);
}

TEST(QuadMesh, ACollapseThatMeetsAFaceTwiceSplitsItAndDropsTheSpike) {
  // Vertex 3 lies 0.05 from the supported tip 0 and goes into it. Face [0, 1, 2, 3, 4] then
  // meets 0 twice: it becomes the triangle [0, 1, 2] and the spike 0 → 4 → 0 (zero area) goes, as
  // does the triangle [3, 0, 5] (two corners left). Before, [0, 1, 2, 0, 4] stayed a "block" whose
  // solid was self-intersecting (the tips of a six-armed star).
  auto S = make_expression_field("0");
  Eigen::MatrixX3d P = plan_points({{0, 0}, {1, 1}, {0.5, 2}, {0.05, 0}, {-1, 1}, {0, -1}}, 0.0);
  std::vector<std::vector<int>> faces = {{0, 1, 2, 3, 4}, {3, 0, 5}};
  std::vector<char> sup(6, 0);
  sup[0] = 1;
  EXPECT_EQ(collapse_short_edges(P, faces, sup, 0.15, *S), 1);
  EXPECT_EQ(faces, (std::vector<std::vector<int>>{{0, 1, 2}}));
  EXPECT_EQ(P(0, 0), 0.0);
}

TEST(QuadMesh, NormalsAreUpwardAndAreaWeighted) {
  // Unit square in the plane z = x tan 30°, listed clockwise: normals turned upward.
  const double t = std::tan(M_PI / 6);
  Eigen::MatrixX3d P(4, 3);
  P << 0, 0, 0, 0, 1, 0, 1, 1, t, 1, 0, t;
  const VertexNormals vn = vertex_normals(P, {{0, 1, 2, 3}});
  for (int v = 0; v < 4; ++v) {
    EXPECT_NEAR(vn.normals(v, 0), -0.5, 1e-14);
    EXPECT_NEAR(vn.normals(v, 1), 0.0, 1e-14);
    EXPECT_NEAR(vn.normals(v, 2), std::sqrt(3.0) / 2, 1e-14);
  }
  EXPECT_NEAR(vn.area, 1.0 / std::cos(M_PI / 6), 1e-14);
}

TEST(QuadMesh, RadiusOfCurvatureOfASphereIsItsRadius) {
  // Points on a sphere of radius 2 with radial normals: every edge gives R = 2 exactly;
  // a crease (normals 40° apart) and a short edge of a tighter sphere (R = 0.5) are ignored.
  const double R = 2.0;
  Eigen::MatrixX3d P(7, 3), N(7, 3);
  for (int i = 0; i < 5; ++i) {
    const double th = 0.1 * i, ph = 0.3 * i;
    N.row(i) << std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th);
    P.row(i) = R * N.row(i);
  }
  N.row(5) << std::sin(40 * M_PI / 180), 0, std::cos(40 * M_PI / 180);
  P.row(5) = R * N.row(5);
  N.row(6) = (0.5 * N.row(0) + 0.5 * N.row(1)).normalized();  // tight sphere through vertex 0
  P.row(6) = P.row(0) + 0.5 * (N.row(6) - N.row(0));
  const std::vector<std::array<int, 2>> edges = {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {0, 5}, {0, 6}};
  EXPECT_NEAR(min_radius_of_curvature(P, N, edges, 0.1, 30.0), R, 1e-12);
  EXPECT_NEAR(min_radius_of_curvature(P, N, edges, 0.01, 30.0), 0.5, 1e-12) << "the short edge counts when long enough";
  EXPECT_NEAR(min_radius_of_curvature(P, N, {{0, 5}}, 0.0, 45.0), R, 1e-12) << "40° is no crease under a 45° bound";
  EXPECT_TRUE(std::isinf(min_radius_of_curvature(P, N, {{0, 5}}, 0.0, 30.0)));
  const MeshEdges me = mesh_edges({{0, 1, 2, 3}}, std::vector<char>(4, 0), 4);
  EXPECT_EQ(me.edges.size(), 4u);
  EXPECT_EQ(me.on_open, std::vector<char>(4, 1));
}

// --- the course field ------------------------------------------------------------------------

// Regression: the nearest-vertex search used to stop after 63 grid rings with no vertex found
// and then read F2[-1]. Here the grid cell (the mean edge length) is 1 mm and the points lie
// 0.2 m and more from every mesh vertex; the answer is the field at the truly nearest vertex.
TEST(CourseField, NearestVertexBeyondTheGridRings) {
  DomainMesh mesh;
  mesh.V.resize(3, 2);
  mesh.V << 0, 0, 1, 0, 0, 1;
  mesh.F.resize(1, 3);
  mesh.F << 0, 1, 2;
  mesh.mean_edge_length = 1e-3;
  const double th[3] = {0.0, M_PI / 3, -M_PI / 4};  // course directions, as lines in (-90°, 90°]
  Eigen::VectorXcd F2(3);
  for (int i = 0; i < 3; ++i) F2[i] = std::polar(1.0, 2 * th[i]);
  Eigen::MatrixX2d pts(3, 2);
  pts << 0.0004, 0.0003,  // next to vertex 0: found in the first ring
      0.9, 0.2,           // 0.22 m from vertex 1: 220 cells away
      0.1, 0.7;           // 0.32 m from vertex 2
  const Eigen::MatrixX2d dir = course_directions(mesh, F2, pts, "test");
  const int nearest[3] = {0, 1, 2};
  for (int p = 0; p < 3; ++p) {
    EXPECT_NEAR(dir(p, 0), std::cos(th[nearest[p]]), 1e-12) << p;
    EXPECT_NEAR(dir(p, 1), std::sin(th[nearest[p]]), 1e-12) << p;
  }
  Eigen::MatrixX2d bad(1, 2);
  bad << std::nan(""), 0.0;
  EXPECT_THROW(course_directions(mesh, F2, bad, "test"), masonry::InvalidInput);
  EXPECT_THROW(course_directions(DomainMesh{}, Eigen::VectorXcd(), pts, "test"), masonry::InvalidInput);
}

// The same through tessellate: 1000 boundary vertices crowded into the first centimetre of a
// square's bottom edge make the domain mesh's mean edge length (the grid cell) some 300 times
// shorter than its triangles far from the cluster, so pattern vertices there have no mesh
// vertex within 63 cells (this read F2[-1]; a sanitizer build reports it). The blocks must be
// valid and fill the shell.
TEST(CourseField, DenseBoundaryClusterStillGivesValidBlocks) {
  Domain d;
  d.outer.push_back({-1, -1});
  for (int i = 1; i <= 1000; ++i) d.outer.push_back({-1 + 0.01 * i / 1001.0, -1});
  for (Eigen::Vector2d p : {Eigen::Vector2d(1, -1), Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1)}) d.outer.push_back(p);
  DomainMeshOptions mo;
  mo.min_vertices = 200;
  const DomainMesh m = mesh_domain(d, {}, {}, mo, "cluster");
  double longest = 0;
  for (Eigen::Index t = 0; t < m.F.rows(); ++t)
    for (int k = 0; k < 3; ++k) longest = std::max(longest, (m.V.row(m.F(t, k)) - m.V.row(m.F(t, (k + 1) % 3))).norm());
  ASSERT_GT(longest, 2 * 63 * m.mean_edge_length) << "the mesh is not graded enough to exercise the fallback";
  auto S = make_expression_field("1.2 - 0.35*(x^2 + y^2)");
  TessellationOptions o;
  o.count = 40;
  o.thickness = 0.05;
  o.domain_vertices = 200;
  const ShellBlocks t = tessellate(d, *S, {SupportSpec{SupportSpec::Kind::BoundaryAll, {}}}, o, "cluster");
  EXPECT_EQ(t.metrics.invalid_solids, 0);
  EXPECT_NEAR(t.metrics.volume_sum / t.metrics.shell_volume, 1.0, 0.01);
  EXPECT_NEAR(t.metrics.blocks, 40, 10);
}

TEST(CourseField, ScoresAreAbsoluteCosinesToTheCourses) {
  // Uniform field along 20°; edges along 20°, 110°, 65° and 200° score 1, 0, cos 45° and 1.
  const double f = 20 * M_PI / 180;
  Eigen::MatrixX2d P(5, 2), F(5, 2);
  P.row(0) << 0, 0;
  const double ang[4] = {20, 110, 65, 200};
  for (int i = 0; i < 4; ++i) P.row(i + 1) << std::cos(ang[i] * M_PI / 180) * (i + 1), std::sin(ang[i] * M_PI / 180) * (i + 1);
  for (int i = 0; i < 5; ++i) F.row(i) << std::cos(f), std::sin(f);
  const std::vector<double> s = edge_scores(P, {{0, 1}, {0, 2}, {0, 3}, {0, 4}}, F);
  EXPECT_NEAR(s[0], 1.0, 1e-12);
  EXPECT_NEAR(s[1], 0.0, 1e-12);
  EXPECT_NEAR(s[2], std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(s[3], 1.0, 1e-12);
}

// --- sliding chains ----------------------------------------------------------------------------

TEST(Stagger, ChainThroughAGridIsBrokenAtItsSecondEdge) {
  // 2 x 3 unit quads, courses along x, open edge y = 0: the head joint x = 1 runs straight
  // through all three courses. Merging the two blocks on its second edge ((1,1)-(1,2)) leaves a
  // chain of one edge and a hexagon.
  Eigen::MatrixX3d P;
  const std::vector<std::vector<int>> grid = grid_quads(2, 3, P);
  std::vector<char> open(12, 0);
  open[0] = open[1] = open[2] = 1;
  Eigen::MatrixX2d F(12, 2);
  F.col(0).setOnes();
  F.col(1).setZero();
  EXPECT_EQ(longest_sliding_chain(P, grid, open, F), 3);
  std::vector<std::vector<int>> blocks = grid;
  const SlidingChainCriteria c;
  EXPECT_EQ(break_sliding_chains(blocks, P, open, F, c, 10, nullptr), 1);
  ASSERT_EQ(blocks.size(), 5u);
  int hexagons = 0;
  for (const auto& b : blocks) hexagons += b.size() == 6;
  EXPECT_EQ(hexagons, 1);
  EXPECT_EQ(longest_sliding_chain(P, blocks, open, F), 1);
  // A corner limit below six, or a veto, keeps the chain.
  blocks = grid;
  EXPECT_EQ(break_sliding_chains(blocks, P, open, F, c, 5, nullptr), 0);
  EXPECT_EQ(break_sliding_chains(blocks, P, open, F, c, 10, [](const std::vector<int>&) { return false; }), 0);
  EXPECT_EQ(blocks, grid);
  // A field along y makes x = 1 a bed joint, not a head joint: no chain.
  F.col(0).setZero();
  F.col(1).setOnes();
  EXPECT_EQ(longest_sliding_chain(P, grid, open, F), 0);
}

// --- block info and solids ----------------------------------------------------------------------

TEST(BlockInfo, StripHasCoursesFromTheOpenEdgeAndThicknessWideInterfaces) {
  // A column of 4 unit quads on z = 0 (normals up), open at y = 0, supported along y = 4.
  Eigen::MatrixX3d P;
  const std::vector<std::vector<int>> blocks = grid_quads(1, 4, P);
  Eigen::MatrixX3d N = Eigen::MatrixX3d::Zero(10, 3);
  N.col(2).setOnes();
  std::vector<char> open(10, 0), sup(10, 0);
  open[0] = open[1] = 1;
  sup[8] = sup[9] = 1;
  const double t = 0.07;
  const std::vector<BlockInfo> info = block_info(P, N, N, sup, blocks, open, true, t);
  ASSERT_EQ(info.size(), 4u);
  for (int b = 0; b < 4; ++b) {
    EXPECT_EQ(info[size_t(b)].course, b);
    EXPECT_EQ(info[size_t(b)].supported, b == 3);
    EXPECT_EQ(info[size_t(b)].neighbours.size(), b == 0 || b == 3 ? 1u : 2u);
    for (double a : info[size_t(b)].interface_area) EXPECT_NEAR(a, 1.0 * t, 1e-15);
  }
  EXPECT_EQ(info[1].neighbours, (std::vector<int>{0, 2}));
  // Without open edges the courses count from the supports.
  const std::vector<BlockInfo> closed = block_info(P, N, N, sup, blocks, open, false, t);
  for (int b = 0; b < 4; ++b) EXPECT_EQ(closed[size_t(b)].course, 3 - b);
  EXPECT_EQ(open_edge_points(sup, blocks, open), (std::vector<std::vector<int>>{{0, 1}}));
}

TEST(BlockInfo, ACornerPointSupportHoldsItsBlockButTheEndOfASupportedEdgeDoesNot) {
  // A 3 x 3 grid of unit quads (16 points, id = 4 j + i; block 3 j + i). Point supports at the
  // corners (0, 0) and (3, 0): the blocks there rest on piers. A supported edge (1, 3)-(2, 3) on
  // the top side: block 7 above it rests on it; blocks 6 and 8 only touch the edge's ends.
  Eigen::MatrixX3d P;
  const std::vector<std::vector<int>> blocks = grid_quads(3, 3, P);
  Eigen::MatrixX3d N = Eigen::MatrixX3d::Zero(16, 3);
  N.col(2).setOnes();
  std::vector<char> open(16, 0), sup(16, 0);
  sup[0] = sup[3] = 1;    // corner points
  sup[13] = sup[14] = 1;  // edge (1, 3)-(2, 3) of block 7
  const auto supported_blocks = [&] {
    const std::vector<BlockInfo> info = block_info(P, N, N, sup, blocks, open, false, 0.05);
    std::vector<int> out;
    for (int b = 0; b < int(info.size()); ++b)
      if (info[size_t(b)].supported) out.push_back(b);
    return out;
  };
  EXPECT_EQ(supported_blocks(), (std::vector<int>{0, 2, 7}));
  // A single supported point (2, 3) on the open top side is a pier under both blocks at it.
  sup[13] = 0;
  EXPECT_EQ(supported_blocks(), (std::vector<int>{0, 2, 7, 8}));
}

TEST(Solids, PrismsHaveBaseAreaTimesThicknessAlongTheNormal) {
  // Flat blocks on z = 0.7 with one normal tilted by 25° about y: prisms of volume A t cos 25°.
  auto S = make_expression_field("0.7");
  const double a = 25 * M_PI / 180, t = 0.1;
  const Eigen::MatrixX3d P = plan_points({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, 0.7);
  Eigen::MatrixX3d N(6, 3);
  for (int i = 0; i < 6; ++i) N.row(i) << std::sin(a), 0, std::cos(a);
  const ShellOffset shell{P, N, N, 0.5 * t};
  const ShellSolid sq = extrude_block(shell, {0, 1, 2, 3, 4, 5}, *S, 1.0);  // the L: not star-shaped
  EXPECT_EQ(sq.layout.corners, 6);
  // Its centre, the reflex corner (1, 1) moved along the tilted normal, is outside its kernel.
  EXPECT_EQ(sq.layout.extrados_centre, -1);
  EXPECT_EQ(sq.solid.vertices.rows(), 12);
  EXPECT_EQ(sq.layout.extrados_faces.size(), 4u);
  EXPECT_EQ(sq.layout.side_faces.size(), 12u);
  EXPECT_NEAR(mass_properties(sq.solid).volume, 3.0 * t * std::cos(a), 1e-14);
  EXPECT_TRUE(check_solid(sq.solid).ok());
  const Eigen::MatrixX3d Q = plan_points({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, 0.7);
  const Eigen::MatrixX3d N4 = N.topRows(4);
  const ShellOffset flat{Q, N4, N4, 0.5 * t};
  const ShellSolid box = extrude_block(flat, {0, 1, 2, 3}, *S, 1.0);
  EXPECT_EQ(box.layout.extrados_centre, 8);
  EXPECT_EQ(box.layout.intrados_centre, 9);
  EXPECT_NEAR(box.solid.vertices(8, 2), 0.7 + 0.5 * t * std::cos(a), 1e-15);
  const MassProperties mp = mass_properties(box.solid);
  EXPECT_NEAR(mp.volume, t * std::cos(a), 1e-14);
  EXPECT_NEAR((mp.centroid - Eigen::Vector3d(0.5, 0.5, 0.7)).norm(), 0.0, 1e-14);
  EXPECT_TRUE(check_solid(box.solid).ok());
  EXPECT_NEAR(concavity_by_diameter(box.solid), 0.0, 1e-14) << "a parallelepiped is convex";
}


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

namespace {
// Unique undirected edges of `faces` with a score per edge from `score_of(a, b)`.
void edges_of(const std::vector<std::vector<int>>& faces, const std::function<double(int, int)>& score_of,
              std::vector<std::array<int, 2>>& edges, std::vector<double>& score) {
  std::set<std::pair<int, int>> es;
  for (const auto& f : faces)
    for (size_t k = 0; k < f.size(); ++k) es.insert({std::min(f[k], f[(k + 1) % f.size()]), std::max(f[k], f[(k + 1) % f.size()])});
  for (const auto& [a, b] : es) edges.push_back({a, b}), score.push_back(score_of(a, b));
}
}  // namespace

// One course of four quads whose only first-colour interior joint (the middle one) is vetoed:
// the colouring alone leaves four half-size blocks; the completion pairs them by hand's count,
// {q0, q1} and {q2, q3}, two hexagons.
TEST(Stagger, CompletionPairsTheQuadsAVetoLeftSingle) {
  Eigen::MatrixX3d P;
  const std::vector<std::vector<int>> faces = grid_quads(4, 1, P);  // vertices (i, j) = 5 j + i
  std::vector<std::array<int, 2>> edges;
  std::vector<double> score;
  edges_of(faces, [](int a, int b) { return b - a == 1 ? 1.0 : 0.0; }, edges, score);
  const std::pair<int, int> middle{2, 7};
  auto veto_middle = [&](const std::vector<int>& loop) {
    const std::set<int> v(loop.begin(), loop.end());
    return !(v.count(1) && v.count(3) && !v.count(0) && !v.count(4));  // the block q1 + q2
  };
  const StaggerResult r = stagger(faces, edges, score, veto_middle);
  EXPECT_EQ(r.completed, 2);
  ASSERT_EQ(r.faces.size(), 2u);
  std::set<std::set<int>> got;
  for (const auto& f : r.faces) {
    EXPECT_EQ(f.size(), 6u);
    got.insert(std::set<int>(f.begin(), f.end()));
  }
  EXPECT_TRUE(got.count({0, 1, 2, 7, 6, 5}));
  EXPECT_TRUE(got.count({2, 3, 4, 9, 8, 7}));
  for (const auto& e : r.removed) EXPECT_NE(std::make_pair(std::min(e[0], e[1]), std::max(e[0], e[1])), middle);
}

// Property on jittered grids with random edge scores (G then has odd cycles: colouring
// conflicts): the result partitions the quads (each block the union of its quads, no quad in
// two blocks, area conserved), no block has more than six corners, and no two single quads
// remain across an edge that is a head joint (among the two lowest-score edges) of both —
// the completion's matching is maximal. Checked from the output faces alone.
TEST(Stagger, CompletionLeavesNoTwoSingleQuadsAcrossAHeadJoint) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int total_completed = 0, total_conflicts = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 3 + trial % 6, m = 2 + trial % 5;
    Eigen::MatrixX3d P;
    const std::vector<std::vector<int>> faces = grid_quads(n, m, P);
    for (Eigen::Index i = 0; i < P.rows(); ++i) P(i, 0) += 0.2 * (u(rng) - 0.5), P(i, 1) += 0.2 * (u(rng) - 0.5);
    std::vector<std::array<int, 2>> edges;
    std::vector<double> score;
    edges_of(faces, [&](int a, int b) { return (b - a == 1 ? 0.3 : 0.0) + 0.5 * u(rng); }, edges, score);
    const StaggerResult r = stagger(faces, edges, score);
    total_completed += r.completed;
    total_conflicts += r.conflicts;
    std::map<std::pair<int, int>, double> sc;
    for (size_t e = 0; e < edges.size(); ++e) sc[{edges[e][0], edges[e][1]}] = score[e];
    auto key = [](int a, int b) { return std::make_pair(std::min(a, b), std::max(a, b)); };
    double area_in = 0, area_out = 0;
    for (const auto& f : faces) area_in += plan_area(P, f);
    for (const auto& f : r.faces) {
      area_out += plan_area(P, f);
      EXPECT_LE(f.size(), 6u);
    }
    EXPECT_NEAR(area_out, area_in, 1e-9) << trial;
    EXPECT_EQ(r.faces.size() + r.removed.size(), faces.size()) << trial;
    // single quads of the output, and the head joints of each input quad
    std::set<std::set<int>> singles;
    for (const auto& f : r.faces)
      if (f.size() == 4) singles.insert(std::set<int>(f.begin(), f.end()));
    std::map<std::pair<int, int>, std::vector<int>> edge_faces;
    std::vector<std::set<std::pair<int, int>>> heads(faces.size());
    for (size_t f = 0; f < faces.size(); ++f) {
      std::vector<std::pair<int, int>> es;
      for (size_t k = 0; k < 4; ++k) es.push_back(key(faces[f][k], faces[f][(k + 1) % 4]));
      for (const auto& e : es) edge_faces[e].push_back(int(f));
      std::stable_sort(es.begin(), es.end(), [&](const auto& a, const auto& b) { return sc[a] < sc[b]; });
      heads[f] = {es[0], es[1]};
    }
    for (const auto& [e, fs] : edge_faces) {
      if (fs.size() != 2) continue;
      const auto& a = faces[size_t(fs[0])];
      const auto& b = faces[size_t(fs[1])];
      const bool both_single = singles.count(std::set<int>(a.begin(), a.end())) && singles.count(std::set<int>(b.begin(), b.end()));
      EXPECT_FALSE(both_single && heads[size_t(fs[0])].count(e) && heads[size_t(fs[1])].count(e))
          << "trial " << trial << ": quads " << fs[0] << " and " << fs[1] << " both single across their head joint";
    }
  }
  EXPECT_GT(total_conflicts, 0) << "the random scores should make the colouring conflict somewhere";
  EXPECT_GT(total_completed, 0) << "the completion should have had work to do";
}

// A course of five unit-height blocks of widths 1, 1, 0.1, 1.5, 1 (x from 0 to 4.6): the sliver
// (area 0.1, median 1) merges with its smaller neighbour (width 1, not 1.5) — by hand, blocks
// {[0,1], [1,2.1], [2.1,3.6], [3.6,4.6]}; with max_fraction 1 the merge (area 1.1) is refused;
// a veto is honoured.
TEST(Stagger, SliverMergesIntoItsSmallerNeighbour) {
  const std::vector<double> xs = {0, 1, 2, 2.1, 3.6, 4.6};
  std::vector<Eigen::Vector2d> pts;
  for (double y : {0.0, 1.0})
    for (double x : xs) pts.emplace_back(x, y);
  const Eigen::MatrixX3d P = plan_points(pts, 0.3);
  const int n = int(xs.size());
  std::vector<std::vector<int>> course;
  for (int i = 0; i + 1 < n; ++i) course.push_back({i, i + 1, n + i + 1, n + i});
  std::vector<std::vector<int>> blocks = course;
  EXPECT_EQ(merge_small_blocks(blocks, P, 0.4, 2.5, 10, nullptr), 1);
  ASSERT_EQ(blocks.size(), 4u);
  std::vector<double> areas;
  for (const auto& b : blocks) areas.push_back(plan_area(P, b));
  std::sort(areas.begin(), areas.end());
  EXPECT_NEAR(areas[0], 1.0, 1e-12);
  EXPECT_NEAR(areas[1], 1.0, 1e-12);
  EXPECT_NEAR(areas[2], 1.1, 1e-12);
  EXPECT_NEAR(areas[3], 1.5, 1e-12);
  bool merged_left = false;
  for (const auto& b : blocks) {
    const std::set<int> v(b.begin(), b.end());
    merged_left = merged_left || (v.count(1) && v.count(3) && v.count(n + 1) && v.count(n + 3) && !v.count(4));
  }
  EXPECT_TRUE(merged_left) << "the sliver joins the width-1 block, not the width-1.5 one";
  blocks = course;
  EXPECT_EQ(merge_small_blocks(blocks, P, 0.4, 1.05, 10, nullptr), 0) << "1.1 × median exceeds max_fraction";
  blocks = course;
  EXPECT_EQ(merge_small_blocks(blocks, P, 0.4, 2.5, 10, [](const std::vector<int>&) { return false; }), 0);
  EXPECT_EQ(blocks, course);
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
    // planar joints, measured on the solids themselves: every side quad that is a joint (shared
    // by two blocks, or against an abutment: both ends supported) has its fourth corner in the
    // plane of the other three (the paper's normals twist them by up to 0.35 t); free faces on
    // open edges touch nothing and are left free
    std::map<std::pair<int, int>, int> uses;
    for (const auto& inf : t.info)
      for (size_t i = 0; i < inf.polygon.size(); ++i) {
        const int u = inf.polygon[i], v = inf.polygon[(i + 1) % inf.polygon.size()];
        uses[{std::min(u, v), std::max(u, v)}]++;
      }
    double twist = 0;
    int joints = 0;
    for (size_t b = 0; b < t.solids.size(); ++b) {
      const int k = t.layout[b].corners;
      const auto& V = t.solids[b].vertices;
      const auto& poly = t.info[b].polygon;
      for (int i = 0; i < k; ++i) {
        const int j = (i + 1) % k;
        const int u = poly[size_t(i)], v = poly[size_t(j)];
        if (uses[{std::min(u, v), std::max(u, v)}] < 2 && !(t.point_supported[size_t(u)] && t.point_supported[size_t(v)])) continue;
        ++joints;
        const Eigen::Vector3d bi = V.row(k + i), bj = V.row(k + j), tj = V.row(j), ti = V.row(i);
        const Eigen::Vector3d n = (bj - bi).cross(tj - bi).normalized();
        twist = std::max(twist, std::abs(n.dot(ti - bi)) / o.thickness);
      }
    }
    EXPECT_GT(joints, int(t.solids.size())) << name;
    // pattern metrics: interior blocks are those without a boundary edge; areas over their median
    EXPECT_GT(t.metrics.interior_blocks, 0) << name;
    EXPECT_LE(t.metrics.interior_hexagons, std::min(t.metrics.interior_blocks, t.metrics.hexagons)) << name;
    EXPECT_GE(t.metrics.interior_area_max_over_median, 1.0) << name;
    EXPECT_GT(t.metrics.interior_area_min_over_median, 0.0) << name;
    EXPECT_LE(t.metrics.interior_area_min_over_median, 1.0) << name;
    EXPECT_LT(twist, 1e-9) << name;
    EXPECT_NEAR(t.metrics.joint_twist_max, twist, 1e-9) << name;
    std::printf("%-22s %d blocks, %d hexagons (interior %d of %d, areas %.2f-%.2f x median), volume ratio %.4f, chain %d (quads %d), joint twist %.2g t, axes off normals <= %.1f deg\n", name, t.metrics.blocks,
                t.metrics.hexagons, t.metrics.interior_hexagons, t.metrics.interior_blocks, t.metrics.interior_area_min_over_median,
                t.metrics.interior_area_max_over_median, t.metrics.volume_sum / t.metrics.shell_volume, t.metrics.max_sliding_chain,
                t.metrics.max_sliding_chain_quads, twist, t.metrics.joint_axis_deviation_deg);
  }
}

// Joint axes against differential geometry, on running-bond brick patterns (courses along u,
// head joints at alternate vertices): along the lines of curvature of a surface the normals form
// developables (Monge), so courses and head joints on a sphere's parallels and meridians need no
// correction — the axes stay the normals. Along the rulings of a hyperbolic paraboloid z = xy the
// normals twist (the rulings are asymptotic lines): the axes must move off the normals to make
// every edge's two axes coplanar with it, and do so exactly.
TEST(JointAxes, CurvatureLinesKeepTheNormalsTwistedNetsAreCorrected) {
  auto grid = [](int n, const std::function<Eigen::Vector3d(double, double)>& f, const std::function<Eigen::Vector3d(double, double)>& nf,
                 Eigen::MatrixX3d& P, Eigen::MatrixX3d& N, std::vector<std::array<int, 2>>& E) {
    P.resize((n + 1) * (n + 1), 3);
    N.resize(P.rows(), 3);
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j) {
        const double u = double(i) / n, v = double(j) / n;
        P.row(i * (n + 1) + j) = f(u, v).transpose();
        N.row(i * (n + 1) + j) = nf(u, v).normalized().transpose();
        // running bond: every course line (along u), head joints (along v) at alternate vertices
        if (i < n) E.push_back({i * (n + 1) + j, (i + 1) * (n + 1) + j});
        if (j < n && (i + j) % 2 == 0) E.push_back({i * (n + 1) + j, i * (n + 1) + j + 1});
      }
  };
  Eigen::MatrixX3d P, N;
  std::vector<std::array<int, 2>> E;
  auto sphere = [](double u, double v) {  // longitude u, latitude v on a cap
    const double lon = 0.2 + 1.0 * u, lat = 0.3 + 0.8 * v;
    return Eigen::Vector3d(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
  };
  grid(8, sphere, sphere, P, N, E);
  const JointAxesResult s = joint_axes(P, N, E);
  EXPECT_LT(s.max_residual, 1e-12);
  EXPECT_LT(s.max_deviation_deg, 1e-6);
  Eigen::MatrixX3d Q, M;
  std::vector<std::array<int, 2>> F;
  grid(8, [](double u, double v) { return Eigen::Vector3d(u, v, u * v); },
       [](double u, double v) { return Eigen::Vector3d(-v, -u, 1.0); }, Q, M, F);
  double twist0 = 0;  // the normals' own twist along the rulings
  for (const auto& e : F) {
    const Eigen::Vector3d a = M.row(e[0]), b = M.row(e[1]), d = (Q.row(e[1]) - Q.row(e[0])).normalized();
    twist0 = std::max(twist0, std::abs(a.cross(b).dot(d)));
  }
  EXPECT_GT(twist0, 0.05);
  const JointAxesResult h = joint_axes(Q, M, F);
  EXPECT_LT(h.max_residual, 1e-11);
  EXPECT_GT(h.max_deviation_deg, 0.1);
  EXPECT_LT(h.max_deviation_deg, 45.0);
  for (const auto& e : F) {  // the result checked on its own terms
    const Eigen::Vector3d a = h.axes.row(e[0]), b = h.axes.row(e[1]), d = (Q.row(e[1]) - Q.row(e[0])).normalized();
    EXPECT_LT(std::abs(a.cross(b).dot(d)), 1e-11);
  }
}

// Straight corners (the middles of running-bond bricks' long sides) on a spherical cap with
// courses along the parallels: a bed joint of two planar facets through the sphere's centre
// folds at the middle vertex, inward for the brick below the course line (a chord polyline seen
// from outside its circle) and outward for the brick above — so half the bricks are non-convex
// until their straight corners move. Checked on the offset corners themselves: every corner
// made flat has its six corner points (top and bottom of a, m, b) in one plane, the edges stay
// planar, the moved points stay on the sphere, the salient corners are not moved.
TEST(JointAxes, StraightCornersThatFoldInwardAreMadeFlatOnS) {
  const int n = 8;
  Eigen::MatrixX3d P((n + 1) * (n + 1), 3), N(P.rows(), 3);
  std::vector<std::array<int, 2>> E;
  auto id = [&](int i, int j) { return i * (n + 1) + j; };
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const double lon = 0.2 + 1.0 * i / n, lat = 0.3 + 0.8 * j / n;
      P.row(id(i, j)) << std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat);
      N.row(id(i, j)) = P.row(id(i, j));
      if (i < n) E.push_back({id(i, j), id(i + 1, j)});
      if (j < n && (i + j) % 2 == 0) E.push_back({id(i, j), id(i, j + 1)});
    }
  // each interior vertex is the middle of the brick on the side without its head joint; blocks
  // counter-clockwise in plan: a brick's inner (higher) course runs towards smaller longitude
  std::vector<StraightCorner> straights;
  for (int i = 1; i < n; ++i)
    for (int j = 1; j < n; ++j)
      straights.push_back((i + j) % 2 == 0 ? StraightCorner{id(i + 1, j), id(i, j), id(i - 1, j)}
                                           : StraightCorner{id(i - 1, j), id(i, j), id(i + 1, j)});
  const double h = 0.025;  // half thickness
  auto corner = [&](const JointAxesResult& r, int v, double side) {
    const Eigen::Vector3d p = r.points.row(v), d = r.axes.row(v), nv = N.row(v);
    return Eigen::Vector3d(p + side * h * d / d.dot(nv));
  };
  // inward fold of corner c, from the corner points: how far b's corners lie outside the plane
  // of the face a-m (outward: to the right of a → m in plan)
  auto inward = [&](const JointAxesResult& r, const StraightCorner& c) {
    const Eigen::Vector3d at = corner(r, c.a, 1), mt = corner(r, c.m, 1), mb = corner(r, c.m, -1);
    Eigen::Vector3d nrm = (mt - at).cross(mb - mt).normalized();
    if (nrm.dot(Eigen::Vector3d(0, 0, 1).cross(mt - at)) > 0) nrm = -nrm;  // (m − a) × up points inward
    return std::max(nrm.dot(corner(r, c.b, 1) - mt), nrm.dot(corner(r, c.b, -1) - mt));
  };
  const JointAxesResult before = joint_axes(P, N, E);
  int reflex = 0;
  for (const auto& c : straights) reflex += inward(before, c) > 1e-6;
  EXPECT_GT(reflex, 10);                        // the chord polylines below the course lines
  EXPECT_LT(reflex, int(straights.size()) - 10);  // not those above them
  const JointAxesResult r = joint_axes(P, N, E, straights, [](double x, double y) { return std::sqrt(1 - x * x - y * y); });
  EXPECT_LT(r.max_residual, 1e-11);
  EXPECT_GE(r.straight_corners, reflex);
  EXPECT_EQ(r.folded_corners, 0);
  EXPECT_LT(r.max_fold, 1e-11);
  int moved = 0;
  for (const auto& c : straights) {
    EXPECT_LT(inward(r, c), 1e-10) << c.m;
    const double shift = (r.points.row(c.m) - P.row(c.m)).norm();
    EXPECT_NEAR(r.points.row(c.m).norm(), 1.0, 1e-12) << c.m;  // on S
    EXPECT_LT(shift, 0.25 * (P.row(c.m) - P.row(c.a)).norm()) << c.m;
    if (shift == 0) continue;
    ++moved;  // flat: all six corner points in one plane
    const Eigen::Vector3d at = corner(r, c.a, 1), mt = corner(r, c.m, 1), mb = corner(r, c.m, -1);
    const Eigen::Vector3d nrm = (mt - at).cross(mb - mt).normalized();
    for (const Eigen::Vector3d& q : {corner(r, c.a, -1), corner(r, c.b, 1), corner(r, c.b, -1)}) EXPECT_LT(std::abs(nrm.dot(q - mt)), 1e-10) << c.m;
  }
  EXPECT_EQ(moved, r.straight_corners);
  EXPECT_LT(moved, int(straights.size()));  // salient corners stay where they are
  for (const auto& e : E) {                 // every joint still planar, on the corner points
    const Eigen::Vector3d bi = corner(r, e[0], -1), bj = corner(r, e[1], -1), tj = corner(r, e[1], 1), ti = corner(r, e[0], 1);
    EXPECT_LT(side_quad_twist(bi, bj, tj, ti), 1e-12);
  }
}
