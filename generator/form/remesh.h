#pragma once
// Stage 4 (paper §4.2): field-aligned quad-dominant planar graph Γ+ from the cross field.
// Method: evenly spaced streamlines of the cross field (Jobard–Lefer seeding from the boundary,
// the constraint curves and every accepted streamline), traced through the domain mesh, then
// the exact planar arrangement (CGAL Arrangement_2, exact constructions) of streamlines,
// boundary loops, support polylines and creases. Cleanup: outside stubs and dangling ends
// removed, faces below a minimum area merged, degree-2 vertices dropped (kept at domain
// corners, curve ends and bends), chains straightened and re-checked for crossings. Boundary
// and curve chains therefore lie exactly on the input polylines. The spacing is adjusted
// until the vertex count is within the tolerance of the target. Tracing: streamlines.h;
// arrangement and cleanup: remesh_cgal.cpp.
#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "generator/form/cross_field.h"
#include "generator/form/domain_mesh.h"
#include "generator/tna/form_diagram.h"

namespace masonry::gen {

struct RemeshOptions {
  int target_vertices = 500;
  double tolerance = 0.05;      ///< accepted relative deviation from target_vertices
  int max_attempts = 10;        ///< spacing adjustments
  double spacing = 0.0;         ///< fixed streamline spacing d [m] (0 = from target_vertices)
  double seed_separation = 0.9; ///< a seed needs this × d to parallel lines
  double stop_separation = 0.5; ///< a streamline stops at this × d from parallel lines
  double step = 0.2;            ///< integration step / d
  double singular_stop = 0.3;   ///< stop where |interpolated u| drops below this (cones)
  double min_face_area = 0.15;  ///< faces below this × d² are merged into a neighbour
  double bend_keep_deg = 25.0;  ///< degree-2 vertices turning more than this are kept
  // Streamline tracing (all lengths relative to d).
  double curve_sample_spacing = 0.25;  ///< boundary and curve tangents are sampled every this × d
  double min_streamline_length = 1.0;  ///< shorter streamlines are discarded (× d; point-support lines kept)
  double self_gap = 3.0;        ///< a streamline ignores its own samples within this × d of arc length
  double boundary_overshoot = 0.02;  ///< a streamline leaving Ω ends this × d beyond the boundary
  double parallel_cos = 0.7071;      ///< |cos| above which a streamline sample counts as parallel (45°)
  double curve_parallel_cos = 0.866; ///< the same for boundary and curve samples (30°)
  // Planar graph and spacing search.
  double simplify_tolerance = 0.01;  ///< streamlines are simplified to this × d before the arrangement
  int max_straighten_iterations = 200;  ///< rounds of chain straightening and crossing fixes
  double failure_shrink = 0.85; ///< spacing factor after an attempt that gave no valid graph
  // T-junction relaxation of the accepted graph.
  double t_junction_collinear_deg = 20.0;  ///< two edges within this of collinear make a valence-3 vertex a T
  double t_junction_move = 0.3; ///< fraction of the way to the neighbours' centroid (halved once if invalid)
};

struct AlignmentStats {
  double mean_deg = 0.0, p95_deg = 0.0, max_deg = 0.0;
  int edges = 0;
};

struct RemeshMetrics {
  int vertices = 0, faces = 0, edges = 0;
  double quad_fraction = 0.0;
  std::map<int, int> face_degree_histogram;
  int irregular_vertices = 0;      ///< interior valence != 4, boundary valence != 3 (corners excluded)
  AlignmentStats alignment;        ///< interior edges vs the cross field at their midpoints
  double min_corner_angle_deg = 0.0;
  double min_edge_length_rel = 0.0;  ///< shortest edge / d
  int crossings = 0;               ///< after straightening (must be 0)
  int streamlines = 0;
  int dangling_removed = 0, faces_merged = 0, bends_kept = 0;
  int t_junctions_relaxed = 0;     ///< interior T-junctions moved into Y shape
  double spacing = 0.0;            ///< d [m]
  int attempts = 0;
  double time_trace_s = 0.0, time_arrangement_s = 0.0, time_s = 0.0;
};

/// Input curves of the remesher (besides the domain boundary): support polylines and creases
/// are kept as exact edge chains; `points` (point supports) become vertices with four
/// streamlines leaving them along the cross.
struct RemeshCurves {
  std::vector<Polyline2> polylines;
  std::vector<Eigen::Vector2d> points;
};

struct RemeshResult {
  FormDiagram form;   ///< faces CCW, all loaded, no supports applied yet
  RemeshMetrics metrics;
  std::vector<Polyline2> streamlines;  ///< traced lines of the accepted attempt (for pictures)
};

/// \throws InvalidInput naming `where` when no valid graph is found (e.g. the domain is too
/// thin for the requested resolution).
RemeshResult remesh_field_aligned(const DomainMesh& mesh, const CrossField& field, const Domain& domain,
                                  const RemeshCurves& curves, const RemeshOptions& options, const std::string& where);

namespace detail {
/// Planar graph from an arrangement of polylines (implemented with CGAL). Exposed for tests.
struct GraphExtraction {
  FormDiagram form;
  int crossings = 0, dangling_removed = 0, faces_merged = 0, bends_kept = 0;
  bool ok = false;
  std::string failure;
};
/// Uses options.min_face_area, bend_keep_deg, simplify_tolerance and max_straighten_iterations.
GraphExtraction extract_planar_graph(const Domain& domain, const std::vector<Polyline2>& lines,
                                     const std::vector<Polyline2>& keep_curves,
                                     const std::vector<Eigen::Vector2d>& keep_points, double spacing,
                                     const RemeshOptions& options);
}  // namespace detail

}  // namespace masonry::gen
