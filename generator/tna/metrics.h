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

/// Triangulation of the loaded faces of Γ at plan positions V: ear clipping, best-shaped ear
/// first, the rest fanned when no ear is well shaped; a face whose ears fold or degenerate gets
/// its constrained Delaunay triangulation instead (polygon_cdt.h; never folded), without the
/// zero-area triangles a corner lying on another side leaves. #T x 3, counter-clockwise.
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
  double error_bound = 0.0;    // requested absolute error bound of the CGAL estimate [m]
  double sampling_error = 0.0; // estimated bound of the target's piecewise-linear sampling error [m]
  long long target_triangles = 0;  // triangles of the sampled target
  int max_refine = 0;              // largest subdivision used on one triangle
};

/// Largest subdivision of one triangle of S when sampling the target (adaptive or fixed).
inline constexpr int kMaxHausdorffRefine = 64;

/// Symmetric Hausdorff distance between S (triangles T over (V, z)) and the target H over the
/// same plan region, to within `rel_error` of the bounding-box diagonal. H is sampled as a
/// piecewise-linear surface on each triangle of S subdivided k times, and CGAL's bounded-error
/// Hausdorff estimates the distance between the two meshes.
/// - refine == 0 (default): k per triangle from the error bound. Half the bound goes to the
///   sampling: the deviation e of H at the edge midpoints and the centroid from the plane of the
///   corners estimates the linear-interpolation error, which falls as 1/k², so
///   k = ceil(sqrt(2 e / (bound/2))) (factor 2 of safety, capped at kMaxHausdorffRefine); the
///   other half is CGAL's error bound. A smooth target needs k = 1–3, so the cost follows the
///   size of S, not 64 times it.
/// - refine > 0: every triangle subdivided `refine` times (the earlier fixed sampling).
/// Non-finite heights of S (a diverged fit) give an infinite distance.
/// \throws InvalidInput when H is not finite at a sample.
HausdorffResult hausdorff_to_target(const Eigen::MatrixX2d& V, const Eigen::VectorXd& z,
                                    const Eigen::MatrixX3i& T, const HeightField& target,
                                    int refine = 0, double rel_error = 1e-4);

}  // namespace masonry::gen
