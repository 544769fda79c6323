#include <gtest/gtest.h>

#include "generator/core/errors.h"
#include "generator/core/height_field.h"
#include "generator/io/targets.h"

namespace masonry::gen {
namespace {

TEST(HeightField, ExpressionEvaluates) {
  const auto h = make_expression_field("1 - 0.25*(x^2 + y^2) + sin(pi*x)*0");
  EXPECT_DOUBLE_EQ(h->height(1.0, 1.0), 0.5);
  EXPECT_THROW(make_expression_field("x +"), InvalidInput);
  EXPECT_THROW(make_expression_field("x + t"), InvalidInput);
}

TEST(HeightField, MeshInterpolatesLinearly) {
  Eigen::MatrixX3d V(4, 3);
  V << 0, 0, 0, 1, 0, 1, 1, 1, 2, 0, 1, 1;  // plane z = x + y
  Eigen::MatrixX3i F(2, 3);
  F << 0, 1, 2, 0, 2, 3;
  const auto h = make_mesh_field(V, F);
  EXPECT_NEAR(h->height(0.3, 0.6), 0.9, 1e-14);
  EXPECT_NEAR(h->height(0.9, 0.1), 1.0, 1e-14);
  const Domain d = mesh_xy_domain(V, F);
  EXPECT_EQ(d.outer.size(), 4u);
  EXPECT_TRUE(d.holes.empty());
}

TEST(HeightField, MeshRejectsFoldsAndVerticalTriangles) {
  Eigen::MatrixX3d V(5, 3);
  V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5, 0.5, 1;
  Eigen::MatrixX3i F(3, 3);
  F << 0, 1, 2, 0, 2, 3, 1, 2, 4;  // third overlaps the first
  EXPECT_THROW(make_mesh_field(V, F), InvalidInput);
  Eigen::MatrixX3d W(3, 3);
  W << 0, 0, 0, 1, 0, 0, 0.5, 0, 1;  // vertical
  Eigen::MatrixX3i G(1, 3);
  G << 0, 1, 2;
  EXPECT_THROW(make_mesh_field(W, G), InvalidInput);
}

TEST(HeightField, ImageBilinear) {
  // 2x1 image: left pixel 0, right pixel 1, over [0,2] x [0,1]
  const auto h = make_image_field({0.0, 1.0}, 2, 1, 2.0, 1.0, 3.0);
  EXPECT_NEAR(h->height(0.5, 0.5), 0.0, 1e-14);
  EXPECT_NEAR(h->height(1.0, 0.5), 1.5, 1e-14);
  EXPECT_NEAR(h->height(1.5, 0.5), 3.0, 1e-14);
}

}  // namespace
}  // namespace masonry::gen
