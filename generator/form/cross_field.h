#pragma once
// Stage 3 (paper §4.2, Eq. 8-10): 4-RoSy cross field on the domain mesh.
// Solve: complex representation u = e^{4iθ} per vertex (cotan Dirichlet energy, hard
// constraints as Dirichlet values, soft term α ω |u - q|²), MBO renormalisation steps so that
// cones separate, then the paper's per-face energy Σ (θ_f - θ_g + π/2 p_fg)² with the period
// jumps p fixed from that initialiser and the real angles re-solved (CHOLMOD). Both energies
// are reported.
#include <Eigen/Core>
#include <complex>
#include <vector>

#include "generator/form/domain_mesh.h"

namespace masonry::gen {

/// Per-vertex constraints of the field. Values are unit complex numbers e^{4iφ}.
struct FieldConstraints {
  std::vector<char> aligned_edge;  ///< per constrained mesh edge: imposes its direction
  std::vector<char> hard;          ///< #V
  Eigen::VectorXcd hard_value;     ///< #V (used where hard)
  Eigen::VectorXd soft_weight;     ///< #V, ω · mask (0 = no soft term)
  Eigen::VectorXcd soft_value;     ///< #V
  int free_corners = 0;            ///< constrained vertices left free (directions disagree)
  bool boundary_fully_aligned = true;  ///< every boundary vertex hard or a free corner
};

struct CrossFieldOptions {
  double alpha = 0.5;        ///< weight of the soft term (paper α)
  int mbo_iterations = 40;   ///< 0 = plain linear complex solve
  double mbo_tau = 0.0;      ///< diffusion time [m²]; 0 = 0.5 h² with h = `spacing`
  double spacing = 0.0;      ///< output edge length h [m] (sets τ)
  bool miq_refine = true;    ///< re-solve the paper's per-face energy with jumps fixed
  int miq_rounds = 4;        ///< at most this many re-solves (each re-fixes the jumps; stops when f stops falling)
};

struct Singularity {
  int vertex = -1;
  int index_quarters = 0;      ///< index × 4 (+1 = +1/4, valence-3 cone)
  Eigen::Vector2d position;
};

struct CrossField {
  Eigen::VectorXd face_angle;       ///< #F representative angle θ_f [rad]
  Eigen::VectorXcd vertex_u;        ///< #V unit e^{4iθ} at vertices (for interpolation)
  std::vector<Singularity> singularities;
  double energy_smooth_complex = 0.0;  ///< paper energy of the complex initialiser (jumps optimal)
  double energy_smooth_miq = 0.0;      ///< after the per-face re-solve
  double energy_total_complex = 0.0, energy_total_miq = 0.0;  ///< incl. the soft term
  int index_sum_quarters = 0;
  /// Poincaré–Hopf: Σ index = χ − ¼ Σ_corners round(2·turn/π) (boundary-aligned fields).
  bool poincare_hopf_applicable = false;
  bool poincare_hopf_holds = false;
  int expected_index_sum_quarters = 0;
  double time_s = 0.0;
};

/// Hard constraints from constrained mesh edges: `aligned_edge[i]` says whether constrained
/// edge i of `mesh` imposes its direction. Soft terms from (direction, weight) per vertex.
FieldConstraints make_field_constraints(const DomainMesh& mesh, const std::vector<char>& aligned_edge,
                                        const Eigen::MatrixX2d& soft_dir, const Eigen::VectorXd& soft_weight);

CrossField solve_cross_field(const DomainMesh& mesh, const Domain& domain, const FieldConstraints& c,
                             const CrossFieldOptions& options);

/// Direction angle of the cross (one of its 4 representatives) interpolated at barycentric
/// coordinates of triangle t; returns |interpolated u| (small near a singularity).
double interpolate_cross(const DomainMesh& mesh, const CrossField& field, int t, const Eigen::Vector3d& bary,
                         double* angle);

/// Smooth n-RoSy field (n = 2: a line field) per vertex as unit e^{n i θ}: cotan Dirichlet
/// energy with the directions of the aligned constrained edges as Dirichlet values (vertices
/// where they disagree are left free); without any constraint the field is constant e^{0}.
Eigen::VectorXcd solve_rosy_field(const DomainMesh& mesh, const std::vector<char>& aligned_edge, int n);

/// Angle between a direction and the nearest cross direction, in [0, π/4].
double cross_deviation(double direction_angle, double cross_angle);

}  // namespace masonry::gen
