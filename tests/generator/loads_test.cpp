// generator/tna/loads.h: tributary areas and vertex loads p_i = ρ A_i (paper §3). Oracles:
// conservation (the shares of all vertices sum to the area of the loaded faces: the plan area,
// the area of an inclined plane A sqrt(1 + a² + b²), the polyhedral area of a cylinder strip as
// the sum of its chords), hand-computed shares of a rectangular cell (a quarter per corner) and
// the median theorem for a triangle (each vertex gets one third, whatever its shape).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <random>

#include "generator/tna/form_diagram.h"
#include "generator/tna/loads.h"

using namespace masonry::gen;

namespace {

constexpr double kRho = 2000.0 * 9.81 * 0.05;  // 981 N/m²

// (nx+1) x (ny+1) vertices, spacing dx, dy, origin (x0, y0), vertex id = j (nx+1) + i; CCW cells.
FormDiagram grid(int nx, int ny, double dx, double dy, double x0 = 0.0, double y0 = 0.0) {
  FormDiagram f;
  const int n = (nx + 1) * (ny + 1);
  f.vertices.resize(n, 2);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) f.vertices.row(j * (nx + 1) + i) << x0 + i * dx, y0 + j * dy;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i;
      f.faces.push_back({a, a + 1, a + nx + 2, a + nx + 1});
    }
  f.face_loaded.assign(f.faces.size(), 1);
  f.supported.assign(n, 0);
  f.pinned.assign(n, 0);
  f.support_z = Eigen::VectorXd::Zero(n);
  f.load_factor = Eigen::VectorXd::Ones(n);
  return f;
}

Eigen::VectorXd plane(const FormDiagram& f, double a, double b, double c) {
  return a * f.vertices.col(0) + b * f.vertices.col(1) + Eigen::VectorXd::Constant(f.vertices.rows(), c);
}

}  // namespace

TEST(Loads, ProjectedLoadsOfAGridSumToPlanAreaTimesRho) {
  const FormDiagram f = grid(6, 4, 0.5, 0.5);  // 3 x 2 m
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd z(f.vertices.rows());
  for (Eigen::Index i = 0; i < z.size(); ++i) z[i] = u(rng);  // ignored by the projected model
  const Eigen::VectorXd p = vertex_loads(f, z, LoadModel::Projected, kRho);
  EXPECT_NEAR(p.sum(), 3.0 * 2.0 * kRho, 1e-9 * kRho);
  EXPECT_NEAR(tributary_areas(f, z, LoadModel::Projected).sum(), 6.0, 1e-12);
  EXPECT_GT(p.minCoeff(), 0.0);
}

TEST(Loads, ProjectedLoadsOfAClippedGridSumToTheLShapeArea) {
  // L-shaped Ω aligned with the grid lines: the staircase clip is exact, area 3 m²
  const Domain L{{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, {}};
  const FormDiagram f = make_grid_form_diagram(L, 8, 8, {SupportSpec{SupportSpec::Kind::BoundaryOuter, {}}});
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(f.vertices.rows());
  EXPECT_NEAR(vertex_loads(f, z, LoadModel::Projected, kRho).sum(), 3.0 * kRho, 1e-9 * kRho);
  EXPECT_NEAR(vertex_loads(f, z, LoadModel::Surface, kRho).sum(), 3.0 * kRho, 1e-9 * kRho);  // flat: same
}

TEST(Loads, SurfaceLoadsOfAnInclinedPlaneSumToItsArea) {
  const FormDiagram f = grid(5, 4, 0.4, 0.5);  // 2 x 2 m
  // z = a x: area = plan area sqrt(1 + a²); a = 0.75 gives exactly 1.25
  {
    const Eigen::VectorXd z = plane(f, 0.75, 0.0, 0.3);
    EXPECT_NEAR(vertex_loads(f, z, LoadModel::Surface, kRho).sum(), 4.0 * 1.25 * kRho, 1e-9 * kRho);
    // the projected model ignores the slope
    EXPECT_NEAR(vertex_loads(f, z, LoadModel::Projected, kRho).sum(), 4.0 * kRho, 1e-9 * kRho);
  }
  for (double a : {0.1, 1.0, 3.0}) {
    const Eigen::VectorXd z = plane(f, a, 0.0, -1.0);
    EXPECT_NEAR(vertex_loads(f, z, LoadModel::Surface, kRho).sum(), 4.0 * std::sqrt(1 + a * a) * kRho, 1e-9 * kRho) << a;
  }
  // z = a x + b y: sqrt(1 + a² + b²) (a = 0.4, b = 0.8 → sqrt(1.8))
  const Eigen::VectorXd z = plane(f, 0.4, 0.8, 0.0);
  EXPECT_NEAR(tributary_areas(f, z, LoadModel::Surface).sum(), 4.0 * std::sqrt(1.8), 1e-12);
}

TEST(Loads, SharesOfARegularGridAreCellAreaTimesRho) {
  // cell 0.5 x 0.25 = 0.125 m²: interior vertices touch 4 cells and get a quarter of each, edge
  // vertices 2 cells (half a cell), corners 1 cell (a quarter)
  const int nx = 4, ny = 3;
  const double dx = 0.5, dy = 0.25, cell = dx * dy;
  const FormDiagram f = grid(nx, ny, dx, dy, -1.0, 2.0);
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(f.vertices.rows());
  const Eigen::VectorXd p = vertex_loads(f, z, LoadModel::Projected, kRho);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const int on_x = (i == 0 || i == nx), on_y = (j == 0 || j == ny);
      const double share = on_x && on_y ? cell / 4 : (on_x || on_y ? cell / 2 : cell);
      EXPECT_NEAR(p[j * (nx + 1) + i], share * kRho, 1e-10) << i << "," << j;
    }
  // on the plane z = 0.75 x every share is scaled by sqrt(1 + 0.75²) = 1.25
  const Eigen::VectorXd ps = vertex_loads(f, plane(f, 0.75, 0.0, 2.0), LoadModel::Surface, kRho);
  for (int j = 1; j < ny; ++j)
    for (int i = 1; i < nx; ++i) EXPECT_NEAR(ps[j * (nx + 1) + i], 1.25 * cell * kRho, 1e-10) << i << "," << j;
  EXPECT_NEAR(ps[0], 1.25 * cell / 4 * kRho, 1e-10);
}

TEST(Loads, EachTriangleVertexGetsOneThird) {
  // the three medians cut any triangle into six triangles of equal area (an obtuse one here)
  FormDiagram f;
  f.vertices.resize(3, 2);
  f.vertices << 0, 0, 4, 0, 5, 1;  // area 2, obtuse at (4, 0)
  f.faces = {{0, 1, 2}};
  f.face_loaded = {1};
  f.load_factor = Eigen::VectorXd::Ones(3);
  const Eigen::VectorXd A = tributary_areas(f, Eigen::VectorXd::Zero(3), LoadModel::Projected);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(A[i], 2.0 / 3.0, 1e-14) << i;
  // lifted: one third of the 3D area |(b - a) x (c - a)| / 2
  const Eigen::Vector3d z(0.0, 1.0, -2.0);
  const Eigen::Vector3d a(0, 0, z[0]), b(4, 0, z[1]), c(5, 1, z[2]);
  const double area3 = 0.5 * (b - a).cross(c - a).norm();
  const Eigen::VectorXd As = tributary_areas(f, z, LoadModel::Surface);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(As[i], area3 / 3.0, 1e-13) << i;
}

TEST(Loads, CylinderStripSumsToItsPolyhedralArea) {
  // z = sqrt(R² - x²): the quads are planar (ruled along y), so the total is L · Σ chords
  const double R = 1.5, L = 0.8;
  const int nx = 12, ny = 3;
  const double x0 = -1.2, dx = 2.4 / nx;
  const FormDiagram f = grid(nx, ny, dx, L / ny, x0, 0.0);
  Eigen::VectorXd z(f.vertices.rows());
  for (Eigen::Index v = 0; v < z.size(); ++v) z[v] = std::sqrt(R * R - f.vertices(v, 0) * f.vertices(v, 0));
  double chords = 0;
  for (int i = 0; i < nx; ++i) {
    const double xa = x0 + i * dx, xb = xa + dx;
    chords += std::hypot(xb - xa, std::sqrt(R * R - xb * xb) - std::sqrt(R * R - xa * xa));
  }
  EXPECT_NEAR(tributary_areas(f, z, LoadModel::Surface).sum(), L * chords, 1e-12);
  // which is below the exact cylinder area 2 R asin(1.2 / R) L by the chord error only
  const double exact = 2 * R * std::asin(1.2 / R) * L;
  EXPECT_LT(L * chords, exact);
  EXPECT_GT(L * chords, exact * (1 - 2e-3));  // 1.06e-3 for 12 chords
}

TEST(Loads, LoadFactorScalesAndUnloadedFacesGiveNothing) {
  FormDiagram f = grid(2, 1, 1.0, 1.0);  // two unit cells: vertices 0 1 2 / 3 4 5
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(6);
  f.load_factor[4] = 2.0;
  Eigen::VectorXd p = vertex_loads(f, z, LoadModel::Projected, kRho);
  // vertex 4 (top middle) touches both cells: 2 · 0.25 m² · 2
  EXPECT_NEAR(p[4], 2 * 0.25 * 2.0 * kRho, 1e-12);
  EXPECT_NEAR(p[1], 2 * 0.25 * kRho, 1e-12);
  f.face_loaded[1] = 0;  // the right cell (vertices 1 2 5 4)
  p = vertex_loads(f, z, LoadModel::Projected, kRho);
  EXPECT_NEAR(p[2], 0.0, 1e-15);
  EXPECT_NEAR(p[5], 0.0, 1e-15);
  EXPECT_NEAR(p[1], 0.25 * kRho, 1e-12);
  EXPECT_NEAR(p[4], 0.25 * 2.0 * kRho, 1e-12);
  EXPECT_NEAR(tributary_areas(f, z, LoadModel::Projected).sum(), 1.0, 1e-14);
}
