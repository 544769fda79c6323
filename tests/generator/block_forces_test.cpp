// The force through each block (generator/blocks/block_forces.h) on a network whose answer is
// known in closed form: straight chains along x with one force density per edge, blocks that
// each hold one edge midpoint, a block holding none, and a non-convex block whose bounding box
// holds a midpoint its polygon does not.
#include <gtest/gtest.h>

#include <cmath>

#include "generator/blocks/block_forces.h"

namespace masonry::gen {
namespace {

TEST(BlockForces, MeanAxialForceOfTheEdgesWhoseMidpointTheBlockHolds) {
  // vertices (i, j), i = 0..3, j = 0..2, on z = 0.1 i²; edges (i, j)–(i+1, j)
  ThrustNetwork net;
  TnaTopology topo;
  const int nx = 4, ny = 3;
  net.form.resize(nx * ny, 2);
  net.z.resize(nx * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      net.form.row(j * nx + i) << i, j;
      net.z[j * nx + i] = 0.1 * i * i;
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) topo.edges.push_back({j * nx + i, j * nx + i + 1});
  net.w.resize(Eigen::Index(topo.edges.size()));
  for (Eigen::Index e = 0; e < net.w.size(); ++e) net.w[e] = 10.0 + 3.0 * double(e);
  auto axial = [&](size_t e) {
    const auto [a, b] = topo.edges[e];
    return net.w[Eigen::Index(e)] * std::sqrt(1.0 + std::pow(net.z[b] - net.z[a], 2));
  };
  // blocks: [i, i+1] × [j - 0.5, j + 0.5] (holding midpoint (i + ½, j)), then a small block
  // beyond the network, then an L-shaped block (overlapping the others: each block is judged alone)
  ShellBlocks t;
  std::vector<Eigen::Vector2d> pts;
  auto block = [&](std::vector<Eigen::Vector2d> poly) {
    BlockInfo inf;
    inf.id = int(t.info.size());
    for (const auto& p : poly) inf.polygon.push_back(int(pts.size())), pts.push_back(p);
    t.info.push_back(inf);
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) block({{i, j - 0.5}, {i + 1, j - 0.5}, {i + 1, j + 0.5}, {i, j + 0.5}});
  block({{3.2, 0.9}, {3.4, 0.9}, {3.4, 1.1}, {3.2, 1.1}});  // nearest midpoint: (2.5, 1)
  // L over x ∈ [0, 2], y ∈ [1.7, 2.4] without its notch [1, 2] × [1.7, 2.1]: holds (0.5, 2);
  // (1.5, 2) lies in its bounding box but in the notch
  block({{0, 1.7}, {1, 1.7}, {1, 2.1}, {2, 2.1}, {2, 2.4}, {0, 2.4}});
  t.points.resize(Eigen::Index(pts.size()), 3);
  for (size_t k = 0; k < pts.size(); ++k) t.points.row(Eigen::Index(k)) << pts[k].x(), pts[k].y(), 0.0;

  const auto f = block_thrust_forces(t, topo, net);
  ASSERT_EQ(f.size(), t.info.size());
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const size_t b = size_t(j * (nx - 1) + i);
      EXPECT_EQ(f[b].edges, 1) << b;
      EXPECT_NEAR(f[b].mean_N, axial(b), 1e-12 * axial(b)) << b;
      EXPECT_NEAR(f[b].max_N, axial(b), 1e-12 * axial(b)) << b;
    }
  const size_t lone = size_t(ny * (nx - 1));
  EXPECT_EQ(f[lone].edges, 0);
  EXPECT_EQ(f[lone].nearest, 1 * (nx - 1) + 2);  // edge (2, 1)–(3, 1)
  EXPECT_NEAR(f[lone].mean_N, axial(size_t(f[lone].nearest)), 1e-12);
  // the L holds (0.5, 2) only: (1.5, 2) lies in its bounding box but in the notch below y = 2.1
  EXPECT_EQ(f[lone + 1].edges, 1);
  EXPECT_NEAR(f[lone + 1].mean_N, axial(2 * (nx - 1) + 0), 1e-12 * axial(2 * (nx - 1)));
}

TEST(BlockForces, NonFiniteForcesAreSkippedAndAnEmptyNetworkGivesZeros) {
  ThrustNetwork net;
  TnaTopology topo;
  net.form.resize(2, 2);
  net.form << 0, 0, 1, 0;
  net.z = Eigen::Vector2d(0, 0);
  topo.edges.push_back({0, 1});
  net.w = Eigen::VectorXd::Constant(1, std::nan(""));
  ShellBlocks t;
  t.points.resize(4, 3);
  t.points << -1, -1, 0, 2, -1, 0, 2, 1, 0, -1, 1, 0;
  BlockInfo inf;
  inf.polygon = {0, 1, 2, 3};
  t.info.push_back(inf);
  const auto f = block_thrust_forces(t, topo, net);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].edges, 0);
  EXPECT_EQ(f[0].mean_N, 0.0);
}

}  // namespace
}  // namespace masonry::gen
