#pragma once
// The course field F of the block pattern (paper §6): a smooth 2-RoSy field on the domain mesh,
// parallel to the open edges (else to the whole boundary), sampled at the vertices of Q, and the
// alignment scores s(e) = |ê·F(e)| of Q's edges (Eq. 21).
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "generator/form/domain_mesh.h"

namespace masonry::gen {

struct CourseConstraints {
  std::vector<char> aligned;  ///< per constrained edge of the domain mesh: F is parallel to it
  bool any_open = false;      ///< some boundary edge is open (not supported at both ends)
};

/// The domain-mesh edges F must follow: the open boundary edges (a boundary edge is open unless
/// both its ends are in `mesh_supported`); when there is none, every boundary edge.
CourseConstraints course_constraints(const DomainMesh& mesh, const std::vector<char>& mesh_supported);

/// Unit course directions (#points x 2) at `points` (plan): the direction arg(F2)/2 of the 2-RoSy
/// field `F2` (per domain-mesh vertex, the field's square) at the domain-mesh vertex nearest to
/// each point, searched in a bucket grid of the mesh's mean edge length first (growing
/// square rings, up to 63 cells; the first ring holding any vertex decides), else (nothing in
/// the rings, or coordinates beyond 2^30 cells) among all vertices.
/// \throws InvalidInput naming `where`: the mesh has no vertices, `F2` does not match it, or a
/// point or mesh vertex is not finite.
Eigen::MatrixX2d course_directions(const DomainMesh& mesh, const Eigen::VectorXcd& F2, const Eigen::MatrixX2d& points,
                                   const std::string& where);

/// Alignment score s(e) = |ê·F(e)| of each edge (Eq. 21; ê the unit edge in plan, so scores
/// compare across lengths; F(e) the mean of the 2-RoSy field at its ends, as a line field):
/// 1 along the courses, 0 across them.
std::vector<double> edge_scores(const Eigen::MatrixX2d& points, const std::vector<std::array<int, 2>>& edges,
                                const Eigen::MatrixX2d& field_dir);

}  // namespace masonry::gen
