// generator/tna/metrics.h: Table 1 metrics. Oracles: hand-solved equilibria of small grids
// (uniform and anisotropic force densities, unequal support heights) and the residual a known
// perturbation adds (4 q δ at the moved vertex); the diagonal of known boxes; triangulations
// checked by shoelace areas and by point sampling (every interior point covered exactly once);
// Hausdorff distances of parallel planar patches (0 for S = H, exactly c for S = H + c).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "generator/core/domain.h"
#include "generator/core/errors.h"
#include "generator/core/height_field.h"
#include "generator/io/targets.h"
#include "generator/tna/form_diagram.h"
#include "generator/tna/metrics.h"

using namespace masonry::gen;

namespace {

// (nx+1) x (ny+1) vertices with unit spacing, id = j (nx+1) + i, boundary supported at z = 0.
FormDiagram grid(int nx, int ny, double h = 1.0) {
  FormDiagram f;
  const int n = (nx + 1) * (ny + 1);
  f.vertices.resize(n, 2);
  f.supported.assign(n, 0);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      f.vertices.row(j * (nx + 1) + i) << i * h, j * h;
      f.supported[j * (nx + 1) + i] = (i == 0 || j == 0 || i == nx || j == ny);
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i;
      f.faces.push_back({a, a + 1, a + nx + 2, a + nx + 1});
    }
  f.face_loaded.assign(f.faces.size(), 1);
  f.pinned = f.supported;
  f.support_z = Eigen::VectorXd::Zero(n);
  f.load_factor = Eigen::VectorXd::Ones(n);
  return f;
}

// Symmetric 3 x 3-cell grid, 4 interior vertices (5, 6, 9, 10), all force densities q and
// loads p: each interior vertex has two supported neighbours (z = 0) and two interior ones at
// the same height, so vertical equilibrium 2 q (0 - z) = -p gives z = p / (2 q); the
// horizontal sums vanish by symmetry of the stencil.
struct Symmetric {
  FormDiagram form = grid(3, 3);
  TnaTopology topo;
  Eigen::VectorXd z, w, loads;
  static constexpr double q = 2.0, p = 3.0;
  Symmetric() {
    topo = prepare_form_diagram(form, "symmetric grid");
    z = Eigen::VectorXd::Zero(16);
    for (int v : {5, 6, 9, 10}) z[v] = p / (2 * q);
    w = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(topo.edges.size()), q);
    loads = Eigen::VectorXd::Constant(16, p);
  }
};

double shoelace(const Eigen::MatrixX2d& V, const std::vector<int>& loop) {
  double a = 0;
  for (size_t k = 0; k < loop.size(); ++k) {
    const int i = loop[k], j = loop[(k + 1) % loop.size()];
    a += V(i, 0) * V(j, 1) - V(j, 0) * V(i, 1);
  }
  return 0.5 * a;
}

// Even-odd point in polygon (the sample points below never lie on an edge).
bool inside(const Eigen::MatrixX2d& V, const std::vector<int>& loop, const Eigen::Vector2d& p) {
  bool in = false;
  for (size_t k = 0, m = loop.size() - 1; k < loop.size(); m = k++) {
    const Eigen::Vector2d a = V.row(loop[k]), b = V.row(loop[m]);
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

struct PlaneField : HeightField {
  double a, b, c;
  PlaneField(double a_, double b_, double c_) : a(a_), b(b_), c(c_) {}
  double height(double x, double y) const override { return a * x + b * y + c; }
};

}  // namespace

// ---- max_relative_residual ---------------------------------------------------------------

TEST(Metrics, ResidualIsZeroForTheHandSolvedSymmetricGrid) {
  const Symmetric s;
  ASSERT_EQ(s.topo.unsupported.size(), 4u);
  EXPECT_LT(max_relative_residual(s.form.vertices, s.z, s.w, s.loads, s.topo), 1e-14);
}

TEST(Metrics, ResidualGrowsAsFourQDeltaOverPWhenAHeightMoves) {
  // moving vertex 5 by δ changes its own residual by 4 q δ (four edges) and each interior
  // neighbour's by q δ: the max relative residual is 4 q δ / p, linear in δ
  const Symmetric s;
  for (double delta : {1e-3, 1e-2, 0.1, -0.05}) {
    Eigen::VectorXd z = s.z;
    z[5] += delta;
    EXPECT_NEAR(max_relative_residual(s.form.vertices, z, s.w, s.loads, s.topo), 4 * s.q * std::abs(delta) / s.p, 1e-13)
        << delta;
  }
}

TEST(Metrics, ResidualGrowsWhenAPlanPositionMoves) {
  // horizontal: moving vertex 5 by ε along x leaves Σ q (x_j - x_i) = -4 q ε there
  const Symmetric s;
  Eigen::MatrixX2d V = s.form.vertices;
  V(5, 0) += 0.02;
  EXPECT_NEAR(max_relative_residual(V, s.z, s.w, s.loads, s.topo), 4 * s.q * 0.02 / s.p, 1e-13);
}

TEST(Metrics, ResidualIsZeroForAnAnisotropicHandSolvedNode) {
  // one interior vertex (4) of a 2 x 2-cell grid: qx on its x edges, qy on its y edges,
  // supports at unequal heights zW, zE, zS, zN. Horizontal: qx (-1 + 1) = qy (-1 + 1) = 0.
  // Vertical: qx (zW + zE - 2 z) + qy (zS + zN - 2 z) = -p
  //   → z = (p + qx (zW + zE) + qy (zS + zN)) / (2 (qx + qy)).
  FormDiagram f = grid(2, 2);
  const double zW = 0.1, zE = 0.3, zS = -0.2, zN = 0.05, qx = 1.5, qy = 4.0, p = 2.5;
  Eigen::VectorXd z = Eigen::VectorXd::Zero(9);
  z[3] = zW, z[5] = zE, z[1] = zS, z[7] = zN;
  f.support_z = z;
  const TnaTopology topo = prepare_form_diagram(f, "anisotropic node");
  z[4] = (p + qx * (zW + zE) + qy * (zS + zN)) / (2 * (qx + qy));
  Eigen::VectorXd w(static_cast<Eigen::Index>(topo.edges.size()));
  for (size_t e = 0; e < topo.edges.size(); ++e) {
    const auto [i, j] = topo.edges[e];
    const bool along_x = f.vertices(i, 1) == f.vertices(j, 1);
    w[static_cast<Eigen::Index>(e)] = along_x ? qx : qy;
  }
  const Eigen::VectorXd loads = Eigen::VectorXd::Constant(9, p);
  EXPECT_LT(max_relative_residual(f.vertices, z, w, loads, topo), 1e-14);
  // a wrong force density breaks it: qy → 1.1 qy leaves 0.1 qy (2 z - zS - zN) unbalanced
  Eigen::VectorXd w2 = w;
  for (Eigen::Index e = 0; e < w2.size(); ++e)
    if (w2[e] == qy) w2[e] *= 1.1;
  EXPECT_NEAR(max_relative_residual(f.vertices, z, w2, loads, topo), 0.1 * qy * std::abs(2 * z[4] - zS - zN) / p, 1e-13);
}

TEST(Metrics, ZeroLoadVerticesAreMeasuredAgainstTheMeanLoad) {
  // vertex 6 carries no load but the geometry still pulls 3 N down there: |r| = 3, the mean
  // load over V_U is (3 + 0 + 3 + 3) / 4 = 2.25, so the error is 3 / 2.25 = 4/3
  const Symmetric s;
  Eigen::VectorXd loads = s.loads;
  loads[6] = 0.0;
  EXPECT_NEAR(max_relative_residual(s.form.vertices, s.z, s.w, loads, s.topo), 4.0 / 3.0, 1e-13);
}

// ---- bounding_box_diagonal -----------------------------------------------------------------

TEST(Metrics, BoundingBoxDiagonalOfAKnownBox) {
  // extents 3, 4, 12: sqrt(9 + 16 + 144) = 13
  Eigen::MatrixX2d V(4, 2);
  V << 1, 2, 4, 6, 2, 3, 3, 5;
  Eigen::VectorXd z(4);
  z << -1, 11, 0, 5;
  EXPECT_NEAR(bounding_box_diagonal(V, z), 13.0, 1e-14);
  // a flat unit square: sqrt 2
  Eigen::MatrixX2d S(4, 2);
  S << 0, 0, 1, 0, 1, 1, 0, 1;
  EXPECT_NEAR(bounding_box_diagonal(S, Eigen::VectorXd::Constant(4, 7.0)), std::sqrt(2.0), 1e-15);
  EXPECT_EQ(bounding_box_diagonal(Eigen::MatrixX2d(0, 2), Eigen::VectorXd(0)), 0.0);
}

// ---- triangulate_faces ---------------------------------------------------------------------

TEST(Metrics, TriangulationCoversEveryLoadedFaceExactly) {
  FormDiagram f;
  std::vector<Eigen::Vector2d> pts;
  auto face = [&](std::vector<Eigen::Vector2d> loop, Eigen::Vector2d shift) {
    std::vector<int> ids;
    for (const auto& p : loop) ids.push_back(static_cast<int>(pts.size())), pts.push_back(p + shift);
    f.faces.push_back(ids);
  };
  // L hexagon (area 3), U octagon (6 - 1 = 5), square with collinear edge midpoints (4),
  // a five-pointed star (10 vertices, five reflex), an unloaded triangle
  face({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, {0, 0});
  face({{0, 0}, {3, 0}, {3, 2}, {2, 2}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, {5, 0});
  face({{0, 0}, {1, 0}, {2, 0}, {2, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}}, {0, 5});
  std::vector<Eigen::Vector2d> star;
  for (int k = 0; k < 10; ++k) {
    const double r = k % 2 ? 0.4 : 1.0, a = M_PI / 2 + k * M_PI / 5;
    star.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  face(star, {6.5, 6.0});
  face({{0, 0}, {1, 0}, {0, 1}}, {10, 10});
  f.vertices.resize(static_cast<Eigen::Index>(pts.size()), 2);
  for (size_t i = 0; i < pts.size(); ++i) f.vertices.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
  f.face_loaded = {1, 1, 1, 1, 0};
  const double hand[] = {3.0, 5.0, 4.0};
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(shoelace(f.vertices, f.faces[k]), hand[k], 1e-14);

  const Eigen::MatrixX3i T = triangulate_faces(f, f.vertices);
  // k - 2 triangles per loaded face
  EXPECT_EQ(T.rows(), (6 - 2) + (8 - 2) + (8 - 2) + (10 - 2));
  double total = 0;
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    const double a = shoelace(f.vertices, {T(t, 0), T(t, 1), T(t, 2)});
    EXPECT_GT(a, 1e-9) << "triangle " << t << " is not counter-clockwise or degenerate";
    total += a;
    for (int c = 0; c < 3; ++c) EXPECT_LT(T(t, c), 6 + 8 + 8 + 10) << "a vertex of the unloaded face";
  }
  double faces = 0;
  for (int k = 0; k < 4; ++k) faces += shoelace(f.vertices, f.faces[k]);
  EXPECT_NEAR(total, faces, 1e-12);
  // every sample point inside a loaded face is covered by exactly one triangle, none outside
  int samples = 0;
  for (double x = -1.013; x < 10.0; x += 0.0517)
    for (double y = -1.007; y < 8.0; y += 0.0531) {
      const Eigen::Vector2d p(x, y);
      int in_faces = 0, in_tris = 0;
      for (int k = 0; k < 4; ++k) in_faces += inside(f.vertices, f.faces[k], p);
      for (Eigen::Index t = 0; t < T.rows(); ++t) in_tris += inside(f.vertices, {T(t, 0), T(t, 1), T(t, 2)}, p);
      ASSERT_EQ(in_tris, in_faces) << "at (" << x << ", " << y << ")";
      samples += in_faces;
    }
  EXPECT_GT(samples, 1000);
}

TEST(Metrics, TriangulationOfAFaceTouchingAHoleCornerNeitherFoldsNorDegenerates) {
  // A real face of a fitted hall (8 m x 6 m, every boundary supported, two 0.3 m square pillar
  // holes): it wraps around three sides of a hole, and the fit brought its side between the 4th
  // and 5th corners within 7e-17 m² of the hole corner (-1.579, -0.15), its 8th corner. Greedy
  // ears ended on a reflex quad and fanned it (a folded triangle: "the fitted surface is not a
  // height field"); the constrained Delaunay triangulation does not fold, and the zero-area
  // triangle at the touching corner is left out.
  FormDiagram f;
  const std::vector<Eigen::Vector2d> pts = {
      {-1.7817082097092833, -0.663361390828141}, {-1.6910994694606152, -0.5869124559521477},
      {-1.6521556525386385, -0.5470294521413542}, {-1.6076288215912862, -0.44949918104540165},
      {-1.5692789991891556, -0.043328049329948354}, {-1.5734636985072654, -0.019292620257971477},
      {-1.57935074, -0.014640520491285315}, {-1.57935074, -0.15}, {-1.87935074, -0.15}, {-1.87935074, 0.15},
      {-1.7076527439526192, 0.15}, {-1.7703046546192884, 0.19951040525099117}, {-1.8123112297130535, 0.22205488781019989},
      {-2.2344537283245023, 0.30725563895429436}, {-2.352336293928005, 0.2566659782575508},
      {-2.567286577404623, 0.07030185152035147}, {-2.3021916236775137, -0.8414543629477631}};
  f.vertices.resize(Eigen::Index(pts.size()), 2);
  std::vector<int> loop;
  for (size_t i = 0; i < pts.size(); ++i) f.vertices.row(Eigen::Index(i)) = pts[i].transpose(), loop.push_back(int(i));
  f.faces = {loop};
  f.face_loaded = {1};
  const Eigen::MatrixX3i T = triangulate_faces(f, f.vertices);
  EXPECT_GE(T.rows(), 14);
  EXPECT_LE(T.rows(), 15);
  const Eigen::Vector2d ext = f.vertices.colwise().maxCoeff() - f.vertices.colwise().minCoeff();
  double total = 0;
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    const double a = shoelace(f.vertices, {T(t, 0), T(t, 1), T(t, 2)});
    EXPECT_GT(a, 1e-13 * ext.x() * ext.y()) << "triangle " << t;
    total += a;
  }
  EXPECT_NEAR(total, shoelace(f.vertices, loop), 1e-15);
  Eigen::MatrixX3d P = Eigen::MatrixX3d::Zero(f.vertices.rows(), 3);
  P.leftCols<2>() = f.vertices;
  EXPECT_NO_THROW(make_mesh_field(P, T));
}

TEST(Metrics, TriangulationOfAGridHasTwoTrianglesPerCell) {
  FormDiagram f = grid(4, 3, 0.25);
  const Eigen::MatrixX3i T = triangulate_faces(f, f.vertices);
  ASSERT_EQ(T.rows(), 2 * 12);
  double total = 0;
  for (Eigen::Index t = 0; t < T.rows(); ++t) total += shoelace(f.vertices, {T(t, 0), T(t, 1), T(t, 2)});
  EXPECT_NEAR(total, 1.0 * 0.75, 1e-14);
}

// ---- hausdorff_to_target -----------------------------------------------------------------

namespace {

struct Patch {
  FormDiagram form = grid(4, 4, 0.25);  // [0, 1]²
  Eigen::MatrixX3i T;
  Patch() { T = triangulate_faces(form, form.vertices); }
  Eigen::VectorXd lift(const HeightField& H, double offset) const {
    Eigen::VectorXd z(form.vertices.rows());
    for (Eigen::Index v = 0; v < z.size(); ++v) z[v] = H.height(form.vertices(v, 0), form.vertices(v, 1)) + offset;
    return z;
  }
};

}  // namespace

TEST(Metrics, HausdorffOfSEqualToHIsZero) {
  const Patch P;
  const PlaneField H(0.3, 0.2, 1.0);  // planar: S (piecewise linear) is H exactly
  const Eigen::VectorXd z = P.lift(H, 0.0);
  const HausdorffResult r = hausdorff_to_target(P.form.vertices, z, P.T, H);
  // half the default bound (1e-4 of the diagonal) for CGAL, the rest for the sampling, which is
  // exact on a plane: one piece per triangle
  EXPECT_NEAR(r.error_bound, 0.5e-4 * bounding_box_diagonal(P.form.vertices, z), 1e-15);
  EXPECT_NEAR(r.sampling_error, 0.0, 1e-15);
  EXPECT_EQ(r.max_refine, 1);
  EXPECT_EQ(r.target_triangles, P.T.rows());
  EXPECT_LE(r.distance, r.error_bound + 1e-12);
  EXPECT_GE(r.distance, 0.0);
  EXPECT_EQ(r.distance, std::max(r.s_to_h, r.h_to_s));
}

// S interpolates H = 0.2 (x² + y²) at the vertices of the grid of 0.25 cells (two right triangles
// per cell). The vertical misfit of a linear interpolant of a quadratic with Hessian 0.4 I is
// 0.2 (R² - |p - c|²) on a triangle with circumcentre c and radius R: its maximum is 0.2 R², at the
// hypotenuse midpoint, R = 0.25 √2 / 2, so 0.00625. For height fields over one plan region the
// vertical gap bounds the distance from above, and times the cosine of the steepest slope
// (|∇H| ≤ 0.4 √2) from below. The adaptive sampling lands inside that bracket, agrees with a fixed
// 64-fold sampling within both estimates' bounds, keeps its total bound, and uses far fewer target
// triangles than the fixed sampling.
TEST(Metrics, HausdorffAdaptiveSamplingMeetsTheAnalyticBracket) {
  const Patch P;
  const auto H = make_expression_field("0.2*(x^2 + y^2)");
  const Eigen::VectorXd z = P.lift(*H, 0.0);
  const double diag = bounding_box_diagonal(P.form.vertices, z);
  const HausdorffResult a = hausdorff_to_target(P.form.vertices, z, P.T, *H);
  const HausdorffResult f = hausdorff_to_target(P.form.vertices, z, P.T, *H, 64, 1e-5);
  const double vertical = 0.2 * 0.03125;  // 0.2 R², R² = (0.25 √2 / 2)²
  const double cos_slope = 1.0 / std::sqrt(1.0 + 0.32);
  const double ba = a.error_bound + a.sampling_error, bf = f.error_bound + f.sampling_error;
  EXPECT_LE(ba, 1e-4 * diag * (1 + 1e-12));
  EXPECT_LE(a.distance, vertical + ba);
  EXPECT_GE(a.distance, vertical * cos_slope - ba);
  EXPECT_NEAR(a.distance, f.distance, ba + bf);
  EXPECT_GT(a.max_refine, 1);
  EXPECT_LT(a.target_triangles * 10, f.target_triangles);
}

TEST(Metrics, HausdorffOfAConstantOffsetIsTheOffset) {
  // Two horizontal patches c apart over the same square: every point is exactly c away.
  // For z = a x + d the interior distance is c / sqrt(1 + a²), but the edge of S over x = 1
  // (a > 0) has its nearest point of H straight below it: the Hausdorff distance is still c.
  const Patch P;
  const double c = 0.05;
  for (double a : {0.0, 0.6}) {
    const PlaneField H(a, 0.0, 0.2);
    const Eigen::VectorXd z = P.lift(H, c);
    const HausdorffResult r = hausdorff_to_target(P.form.vertices, z, P.T, H, 4, 1e-6);
    EXPECT_NEAR(r.distance, c, r.error_bound + 1e-12) << a;
    EXPECT_NEAR(r.s_to_h, c, r.error_bound + 1e-12) << a;
    EXPECT_NEAR(r.h_to_s, c, r.error_bound + 1e-12) << a;
    EXPECT_LT(r.error_bound, 1e-3 * c);  // the bound is tight enough to tell
  }
}

TEST(Metrics, HausdorffOfADivergedFitIsInfiniteAndOfNothingZero) {
  const Patch P;
  const PlaneField H(0.0, 0.0, 0.0);
  Eigen::VectorXd z = P.lift(H, 0.0);
  z[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isinf(hausdorff_to_target(P.form.vertices, z, P.T, H).distance));
  EXPECT_EQ(hausdorff_to_target(P.form.vertices, P.lift(H, 1.0), Eigen::MatrixX3i(0, 3), H).distance, 0.0);
}

namespace masonry::gen {
namespace {

// Issue 19 regressions of the generality suite (scenes/generality):
// heptagon_obj_domain_from_mesh — a mesh boundary with collinear points (a point on the line of
// a non-adjacent edge but outside it) is a simple polygon, not a self-intersection;
TEST(Generality, CollinearPointsOutsideAnEdgeAreNoCrossing) {
  Domain d;
  // an L-like outline: (3, 0) lies on the line y = 0 of the edge (0,0)-(1,0) but outside it
  d.outer = {{0, 0}, {1, 0}, {1, 1}, {2, 1}, {2, -1}, {3, -1}, {3, 0}, {3, 2}, {0, 2}};
  EXPECT_NO_THROW(validate_and_normalise(d, "collinear"));
  // the generated mesh of the suite scene: its xy boundary has runs of collinear points
  const LoadedMesh m = load_mesh(std::string(MASONRY_TEST_DATA_DIR) + "/generality/heptagon_mesh_boundary.obj", "heptagon");
  Domain h = mesh_xy_domain(m.V, m.F);
  EXPECT_NO_THROW(validate_and_normalise(h, "heptagon mesh boundary"));
  Domain bad;
  bad.outer = {{0, 0}, {2, 0}, {0, 1}, {2, 1}};  // a bow tie still is one
  EXPECT_THROW(validate_and_normalise(bad, "bow tie"), masonry::InvalidInput);
}

// quad_wall_and_two_piers / cloister_vault — a face whose corner is straight (a valence-2 vertex
// in horizontal equilibrium lies on the line of its neighbours) must not leave a zero-area
// triangle as the last cut of the ear clipping: the thrust surface stays a height field.
TEST(Generality, StraightCornerLeavesNoSliverTriangle) {
  FormDiagram f;
  // quad with a (just reflex) straight corner at vertex 1: the best-shaped ear is (2, 3, 0),
  // which would leave (0, 1, 2) of area 1e-12 as the last triangle
  f.vertices.resize(4, 2);
  f.vertices << 0, 0, 1, -1e-12, 2, 0, 1, 1.7;
  f.faces = {{0, 1, 2, 3}};
  f.face_loaded = {1};
  const Eigen::MatrixX3i T = triangulate_faces(f, f.vertices);
  ASSERT_EQ(T.rows(), 2);
  for (int t = 0; t < T.rows(); ++t) {
    const Eigen::Vector2d a = f.vertices.row(T(t, 0)), b = f.vertices.row(T(t, 1)), c = f.vertices.row(T(t, 2));
    const double area2 = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    EXPECT_GT(area2, 1e-6) << "triangle " << t;
  }
}

}  // namespace
}  // namespace masonry::gen
