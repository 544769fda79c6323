// Γ topology (paper §3, Fig. 2): E_U, open-edge chains, Γ* connectivity and orientation.
#include <gtest/gtest.h>

#include "generator/core/errors.h"
#include "generator/tna/form_diagram.h"
#include "generator/tna/reciprocal.h"
#include "test_util.h"

namespace masonry::gen {
namespace {

Domain unit_square() {
  Domain d;
  d.outer = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  return d;
}

TEST(Topology, GridWithCornerSupportsHasFourChains) {
  std::vector<SupportSpec> corners;
  for (auto p : {Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0), Eigen::Vector2d(1, 1), Eigen::Vector2d(0, 1)})
    corners.push_back({SupportSpec::Kind::Point, {p}});
  FormDiagram f = make_grid_form_diagram(unit_square(), 4, 4, corners);
  const TnaTopology t = prepare_form_diagram(f, "grid");
  EXPECT_EQ(t.edges.size(), 40u);  // no edge has two supported ends
  ASSERT_EQ(t.chains.size(), 4u);  // one per side, split at the supported corners
  for (const auto& c : t.chains) EXPECT_EQ(c.size(), 4u);
  EXPECT_EQ(t.num_dual_vertices, 16 + 4);
  // Γ* orientation (Fig. 2): the face on the left of (i, j) is dual_edges[e][0]
  for (size_t e = 0; e < t.edges.size(); ++e) {
    const int l = t.dual_edges[e][0];
    ASSERT_LT(l, t.num_faces);
    const auto& face = f.faces[l];
    bool found = false;
    for (size_t k = 0; k < face.size(); ++k)
      found = found || (face[k] == t.edges[e][0] && face[(k + 1) % face.size()] == t.edges[e][1]);
    EXPECT_TRUE(found) << "edge " << e << " must run counter-clockwise along its left face";
  }
}

TEST(Topology, FullySupportedBoundaryHasNoChains) {
  FormDiagram f = make_grid_form_diagram(unit_square(), 5, 5, {{SupportSpec::Kind::BoundaryOuter, {}}});
  const TnaTopology t = prepare_form_diagram(f, "grid");
  EXPECT_EQ(t.chains.size(), 0u);
  EXPECT_EQ(t.unsupported.size(), 16u);
  EXPECT_EQ(t.edges.size(), 2u * 5 * 6 - 20);  // all edges minus the 20 boundary edges
}

TEST(Topology, HoleWithFreeEdgeIsOneClosedChain) {
  Domain d;
  d.outer = {{0, 0}, {6, 0}, {6, 6}, {0, 6}};
  d.holes = {{{2.5, 2.5}, {3.5, 2.5}, {3.5, 3.5}, {2.5, 3.5}}};
  FormDiagram f = make_grid_form_diagram(d, 6, 6, {{SupportSpec::Kind::BoundaryOuter, {}}});
  const TnaTopology t = prepare_form_diagram(f, "hole");
  EXPECT_EQ(f.faces.size(), 32u);  // the 4 cells around the node (3, 3) in the hole
  ASSERT_EQ(t.chains.size(), 1u);
  EXPECT_EQ(t.chains[0].size(), 8u);
}

TEST(Topology, InitialDualOfRegularGridIsParallel) {
  FormDiagram f = make_grid_form_diagram(unit_square(), 6, 6, {{SupportSpec::Kind::BoundaryOuter, {}}});
  const TnaTopology t = prepare_form_diagram(f, "grid");
  const Eigen::MatrixX2d U = initial_dual(f, t);
  EXPECT_LT(edge_angles_deg(f.vertices, U, t).maxCoeff(), 1e-10);
  EXPECT_GT(force_densities(f.vertices, U, t).minCoeff(), 0.0) << "compression orientation";
}

TEST(Topology, RejectsInvalidEmbeddings) {
  FormDiagram f;
  f.vertices.resize(4, 2);
  f.vertices << 0, 0, 1, 0, 1, 1, 0, 1;
  f.faces = {{0, 1, 2, 3}, {0, 1, 2}};  // overlapping faces
  f.supported = {1, 1, 1, 1};
  EXPECT_THROW(prepare_form_diagram(f, "overlap"), InvalidInput);
  f.faces = {{0, 1, 2, 3}};
  f.supported = {0, 0, 0, 0};
  EXPECT_THROW(prepare_form_diagram(f, "no supports"), InvalidInput);
  f.vertices(2, 0) = NAN;
  f.supported = {1, 0, 0, 0};
  EXPECT_THROW(prepare_form_diagram(f, "nan"), InvalidInput);
}

TEST(Domain, ValidatesPolygons) {
  Domain d;
  d.outer = {{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  EXPECT_THROW(validate_and_normalise(d, "bowtie"), InvalidInput);
  d.outer = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  d.holes = {{{2, 2}, {3, 2}, {3, 3}}};
  EXPECT_THROW(validate_and_normalise(d, "hole outside"), InvalidInput);
  d.holes = {{{0.2, 0.2}, {0.5, 0.2}, {0.5, 0.5}}, {{0.5, 0.5}, {0.8, 0.5}, {0.8, 0.8}}};
  EXPECT_THROW(validate_and_normalise(d, "touching holes"), InvalidInput);
  d.holes = {{{0.2, 0.2}, {0.2, 0.4}, {0.4, 0.4}}};  // clockwise: normalised
  validate_and_normalise(d, "ok");
  EXPECT_GT(signed_area(d.holes[0]), 0.0);
}

}  // namespace
}  // namespace masonry::gen
