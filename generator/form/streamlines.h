#pragma once
// Stage 4, first half (paper §4.2): evenly spaced streamlines of the cross field, seeded
// Jobard–Lefer style from the boundary, the constraint curves, the point supports and every
// accepted streamline, traced (midpoint rule) through the domain mesh. The second half, the
// planar graph of these lines, is remesh.h. Internal to the form stage.
#include <Eigen/Core>
#include <utility>
#include <vector>

#include "generator/form/cross_field.h"
#include "generator/form/domain_mesh.h"
#include "generator/form/remesh.h"

namespace masonry::gen::detail {

/// Point location in the domain mesh: walk from a hint, uniform grid as fallback.
class MeshLocator {
 public:
  explicit MeshLocator(const DomainMesh& mesh);
  /// Barycentric coordinates of p in triangle f.
  Eigen::Vector3d bary(int f, const Eigen::Vector2d& p) const;
  /// Triangle containing p (or -1), its barycentric coordinates in `w`; `hint` is updated.
  int locate(const Eigen::Vector2d& p, int& hint, Eigen::Vector3d* w) const;

 private:
  std::pair<int, int> cell(const Eigen::Vector2d& p) const;
  const DomainMesh& m_;
  std::vector<int> nbr_;
  Eigen::Vector2d lo_, hi_, cell_;
  int n_ = 1;
  std::vector<std::vector<int>> cells_;
};

/// Streamlines of `field` at spacing d [m]: seeds on both sides of the boundary loops and of
/// `curves.polylines`, four lines leaving each of `curves.points` along the cross and four
/// leaving each hole whose bounding box diagonal is below 2 d (it could fall between the
/// lines and end up an island inside a face), then seeds
/// beside every accepted line. A line stops at the boundary (options.boundary_overshoot
/// beyond it), near a cone (options.singular_stop), or at options.stop_separation × d from a
/// parallel line; a seed needs options.seed_separation × d.
std::vector<Polyline2> trace_streamlines(const DomainMesh& mesh, const CrossField& field, const Domain& domain,
                                         const RemeshCurves& curves, const RemeshOptions& options,
                                         const MeshLocator& locator, double d);

}  // namespace masonry::gen::detail
