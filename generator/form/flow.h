#pragma once
// Stage 2 (paper §4.1): force-flow heuristics turned into direction constraints for the
// cross field: open edges (hard), sharp creases of the target (hard, inserted into the domain
// mesh as constraint polylines), anticlastic regions (soft, minimal-curvature direction).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "generator/core/domain.h"
#include "generator/form/domain_mesh.h"
#include "generator/core/height_field.h"

namespace masonry::gen {

struct FlowOptions {
  bool open_edges = true;          ///< hard alignment to unsupported boundary edges
  bool creases = true;             ///< detect creases, constrain the mesh and the field
  double crease_angle_deg = 10.0;  ///< dihedral angle of the lifted target above which an edge is sharp
  int crease_probe_vertices = 4000;  ///< size of the coarse lifted mesh that finds crease candidates
  // Crease detection details; h = mean edge length of the probe mesh.
  double crease_probe_angle_factor = 0.5;  ///< probe-mesh edges above this × crease_angle_deg are candidates
  double crease_min_band_length = 2.0;     ///< candidate bands shorter than this × h are ignored
  double crease_profile_halfwidth = 2.0;   ///< height profiles across a band span ± this × h
  int crease_profile_samples = 41;         ///< samples per profile
  int crease_min_profile_samples = 9;      ///< profiles with fewer samples inside Ω are skipped
  double crease_hinge_ratio = 0.25;        ///< a kink: hinge residual below this × parabola residual
  double crease_max_offset = 0.95;         ///< the kink lies within this × the profile half-width
  double crease_end_reach = 1.5;           ///< ends within this × max(min_spacing, h) of the boundary are extended
  double crease_end_gap = 0.05;            ///< ... to this × h short of it (CGAL's mesher needs the gap)
  double crease_boundary_clearance = 0.04; ///< crease samples closer than this × h to the boundary are dropped
  double crease_simplify_tolerance = 0.05; ///< Douglas–Peucker tolerance of the crease polyline × h
  double crease_near_boundary_distance = 0.5;  ///< × min_spacing: a crease sample this close is near the boundary
  double crease_near_boundary_fraction = 0.5;  ///< creases with more than this fraction of samples near it are dropped
  bool anticlastic = true;         ///< soft alignment to the minimal-curvature direction where K < 0
  double alpha = 0.5;              ///< paper §4.2: E = (1-α) E_smooth + α E_soft
  double omega = 0.05;             ///< paper §4.2: per-sample weight of the soft term
  /// K·L² below -this counts as anticlastic (L = bounding-box diagonal of Ω).
  double anticlastic_threshold = 1e-2;
};

struct Crease {
  Polyline2 points;            ///< plan polyline on the crease
  double dihedral_deg = 0.0;   ///< mean dihedral angle measured across it
};

struct CreaseDetection {
  std::vector<Crease> creases;
  int probe_sharp_edges = 0;   ///< edges above half the threshold on the coarse mesh
  int rejected_smooth = 0;     ///< candidate samples rejected as smooth curvature
  std::vector<std::string> warnings;  ///< creases dropped or shortened (too close, too short)
  double time_s = 0.0;
};

/// Finds sharp creases of `target` over Ω: candidate edges on a coarse lifted mesh, one
/// polyline per connected band, each sample moved onto the kink by a hinge fit of the height
/// profile across it (accepted when the hinge explains the profile better than a parabola
/// and the dihedral exceeds the threshold). Creases shorter than `min_length`, or running
/// along the boundary (more than crease_near_boundary_fraction of them within
/// crease_near_boundary_distance × `min_spacing`), are dropped with a warning; ends within
/// crease_end_reach × max(`min_spacing`, h) of the boundary are extended to just short of it.
CreaseDetection detect_creases(const Domain& domain, const HeightField& target, const FlowOptions& options,
                               double min_length, double min_spacing);

/// Principal curvatures of the lifted target at the domain-mesh vertices (CGAL
/// Monge_via_jet_fitting, degree 2 on the 2-ring; normal oriented to +z).
struct Curvature {
  Eigen::VectorXd k_min, k_max;  ///< #V principal curvatures (k_min <= k_max) [1/m]
  Eigen::MatrixX2d dir_min;      ///< #V unit plan direction of minimal curvature
  Eigen::VectorXd gaussian() const { return k_min.cwiseProduct(k_max); }
  double time_s = 0.0;
};
Curvature principal_curvatures(const DomainMesh& mesh, const HeightField& target);

}  // namespace masonry::gen
