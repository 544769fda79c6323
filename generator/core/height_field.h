#pragma once
// Height fields z = H(x, y) as plain data: the interface, a triangle mesh taken as a height field, a
// heightmap image (already decoded). Loaders of user targets (muparser, assimp) are in io/targets.h.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "generator/core/domain.h"

namespace masonry::gen {

/// A height field z = H(x, y). Implementations are immutable after construction, but
/// height() is not required to be thread-safe (muparser keeps state).
class HeightField {
 public:
  virtual ~HeightField() = default;
  /// Height at (x, y). Outside its support a field extrapolates (mesh: nearest triangle
  /// plane; image: clamped border). Never returns NaN for finite input.
  virtual double height(double x, double y) const = 0;
  /// Heights for many points (#P x 2) -> #P.
  Eigen::VectorXd heights(const Eigen::MatrixX2d& xy) const;
};

/// Largest distance along z of `points` (#P x 3) from their least-squares plane z = a x + b y + c
/// (0 for fewer than 3 points). A planar target (any tilt) cannot be a vault under vertical
/// loads: the thrust network would lie in the plane, with infinite horizontal forces.
double plane_deviation(const Eigen::MatrixX3d& points);

/// A triangle mesh (#V x 3 vertices, #F x 3 triangles) taken as z(x, y).
/// \throws InvalidInput when it is not a height field (overlapping xy projections, vertical
/// or degenerate triangles, non-finite coordinates); `what` names the first offending triangle.
std::shared_ptr<HeightField> make_mesh_field(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F);

/// xy boundary of a height-field mesh: the longest boundary loop is the outer polygon
/// (counter-clockwise), the others are holes (clockwise-agnostic, stored CCW).
Domain mesh_xy_domain(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F);

/// Grayscale image (row-major, row 0 = top), pixel values in [0, 1], covering
/// [0, size_x] x [0, size_y] with y up; bilinear between pixel centres, heights scaled by
/// `height`.
std::shared_ptr<HeightField> make_image_field(std::vector<double> pixels, int width, int height_px,
                                              double size_x, double size_y, double height);

}  // namespace masonry::gen
