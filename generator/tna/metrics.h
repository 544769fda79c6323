#pragma once
// Table 1 metrics of a thrust network.
#include <Eigen/Core>
#include <memory>

#include "generator/tna/form_diagram.h"
#include "generator/core/height_field.h"

namespace masonry::gen {

/// Table 1 "Err": max over V_U of |Σ_j w_ij (v_j - v_i) - p_i| / |p_i| with 3D v and
/// p_i = (0, 0, -load_i). Vertices with zero load are measured against the mean load.
double max_relative_residual(const Eigen::MatrixX2d& V, const Eigen::VectorXd& z,
                             const Eigen::VectorXd& w, const Eigen::VectorXd& loads,
                             const TnaTopology& topo);

/// Triangulation of the loaded faces of Γ lifted to z (fan from the face's first vertex for
/// convex faces, ear clipping otherwise). #T x 3.
Eigen::MatrixX3i triangulate_faces(const FormDiagram& form, const Eigen::MatrixX2d& V);

/// The thrust surface S (plan positions V, heights z, Γ's loaded faces triangulated) as a
/// height field, e.g. the target of the block remesh (§6).
/// \throws InvalidInput when S is not a height field (folded plan).
std::shared_ptr<HeightField> thrust_surface_field(const FormDiagram& form, const Eigen::MatrixX2d& V,
                                                  const Eigen::VectorXd& z);

/// Diagonal of the 3D bounding box of (V, z).
double bounding_box_diagonal(const Eigen::MatrixX2d& V, const Eigen::VectorXd& z);

struct HausdorffResult {
  double distance = 0.0;       // symmetric, absolute [m]
  double s_to_h = 0.0, h_to_s = 0.0;
  double error_bound = 0.0;    // requested absolute error bound of the CGAL estimate
};

/// Symmetric Hausdorff distance between S (triangles T over (V, z)) and the target H over
/// the same plan region, sampled on each triangle refined `refine` times (CGAL bounded-error
/// Hausdorff, relative error bound `rel_error` of the bounding-box diagonal). Non-finite
/// heights (a diverged fit) give an infinite distance.
HausdorffResult hausdorff_to_target(const Eigen::MatrixX2d& V, const Eigen::VectorXd& z,
                                    const Eigen::MatrixX3i& T, const HeightField& target,
                                    int refine = 8, double rel_error = 1e-4);

}  // namespace masonry::gen
