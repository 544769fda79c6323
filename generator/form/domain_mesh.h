#pragma once
// Stage 1 (paper §4.2): constrained Delaunay mesh M of the plan domain Ω (CGAL Mesh_2).
// Outer boundary, holes and interior polylines (supports, creases) are constraints; the mesh
// is refined to a size bound chosen for the requested vertex count and to the quality bound
// below. No CGAL type appears here.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "generator/core/domain.h"

namespace masonry::gen {

using Polyline2 = std::vector<Eigen::Vector2d>;

struct DomainMeshOptions {
  int min_vertices = 10000;  ///< refinement stops at the first size bound giving at least this
  /// CGAL Delaunay_mesh_size_criteria_2 shape bound B = 1/(4 sin² θ_min); 0.125 → θ_min ≈ 20.7°
  /// (the largest bound for which Ruppert-type refinement terminates).
  double shape_bound = 0.125;
  // Size-bound search (V = vertex count, N = min_vertices).
  double size_factor = 1.05;       ///< first size bound: this × the edge of 2N equilateral triangles covering Ω
  int max_refine_passes = 8;       ///< passes that may shrink the bound while V < N
  double refine_shrink = 0.98;     ///< shrinking multiplies the bound by sqrt(V/N) × this
  double max_vertices_factor = 1.3;  ///< V above this × N is too fine ...
  int max_coarsen_passes = 2;      ///< ... and the bound is grown during the first this many passes
  double coarsen_target = 1.1;     ///< growing multiplies the bound by sqrt(V/(this × N))
};

/// Labels of constrained edges and vertices.
enum class MeshCurve : int { None = -1, Boundary = 0, Interior = 1 };

struct DomainMesh {
  Eigen::MatrixX2d V;                       ///< #V x 2
  Eigen::MatrixX3i F;                       ///< #F x 3, counter-clockwise
  /// Per vertex: -1, or the index of the boundary loop it lies on (0 = outer, 1+h = hole h).
  std::vector<int> boundary_loop;
  /// Per vertex: -1, or the index of the interior polyline it lies on (first match).
  std::vector<int> interior_curve;
  /// Constrained edges (i < j) with their curve: loop index for boundary edges,
  /// or 1000000 + polyline index for interior polylines.
  std::vector<std::array<int, 2>> constrained_edges;
  std::vector<int> constrained_edge_curve;
  double size_bound = 0.0;       ///< max edge length used by the refinement [m]
  double min_angle_deg = 0.0;    ///< smallest triangle angle in the mesh
  double mean_edge_length = 0.0;
  int refinements = 0;           ///< meshing passes needed to reach min_vertices
  double time_s = 0.0;
};

constexpr int kInteriorCurveBase = 1000000;

/// Meshes Ω with `interior` polylines as constraints (they may touch the boundary and each
/// other; crossings are split exactly). Polylines must lie inside Ω (tolerance 1e-9 · diag).
/// \throws InvalidInput naming `where` (polyline outside Ω, zero-length polyline).
/// `points` (point supports) become mesh vertices.
DomainMesh mesh_domain(const Domain& domain, const std::vector<Polyline2>& interior,
                       const std::vector<Eigen::Vector2d>& points, const DomainMeshOptions& options,
                       const std::string& where);

/// A point strictly inside a simple polygon (used as a hole seed).
Eigen::Vector2d interior_point(const Polygon2& poly);

}  // namespace masonry::gen
