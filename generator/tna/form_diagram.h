#pragma once
// Form diagram Γ (paper §3): a planar straight-line graph given by its faces, plus the
// TNA topology derived from it: unsupported edges E_U, open-edge chains and the connectivity
// of the reciprocal diagram Γ* (paper Fig. 2).
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <array>
#include <string>
#include <vector>

#include "generator/core/domain.h"

namespace masonry::gen {

struct FormDiagram {
  Eigen::MatrixX2d vertices;            // #V x 2 plan positions [m]
  std::vector<std::vector<int>> faces;  // vertex loops; oriented counter-clockwise by prepare
  std::vector<char> face_loaded;        // #faces; 0 for unloaded faces (peer "unloaded_faces")
  std::vector<char> supported;          // #V; 1 = z fixed (V_B)
  std::vector<char> pinned;             // #V; 1 = plan position fixed (supports always are)
  Eigen::VectorXd support_z;            // #V; z of supported vertices [m] (others unused)
  Eigen::VectorXd load_factor;          // #V; multiplies the vertex load (peer thickness t)
};

/// Reads the neutral JSON of shared/peer-cases (vertices, faces, supports, fixed,
/// unloaded_faces, t). With `prepared: true` the unloaded closing faces are dropped: each is
/// one unsupported boundary run, i.e. one open-edge chain of TnaTopology.
/// \throws IoError, InvalidInput naming `path` and the JSON key.
FormDiagram read_form_diagram_json(const std::string& path);

/// Regular nx x ny grid over the bounding box of Ω, keeping the cells whose four corners lie
/// in Ω (staircase clip; holes removed). Vertices are then supported by `supports`
/// within `snap_tolerance` (0 = half a cell).
/// \throws InvalidInput when nothing of the grid lies inside Ω.
FormDiagram make_grid_form_diagram(const Domain& domain, int nx, int ny,
                                   const std::vector<SupportSpec>& supports,
                                   double snap_tolerance = 0.0);

/// Marks supported vertices of `form` from support specifications (boundary loops are taken
/// from the diagram's own boundary; polylines and points within `tol`).
/// \throws InvalidInput when a point support or polyline catches no vertex.
void apply_supports(FormDiagram& form, const std::vector<SupportSpec>& supports, double tol);

/// TNA topology derived from Γ. Dual (Γ*) vertices are the faces of Γ, followed by one
/// vertex per maximal chain of open edges (boundary edges in E_U joined through
/// unsupported vertices).
struct TnaTopology {
  int num_vertices = 0;
  std::vector<std::array<int, 2>> edges;       // E_U as (i, j); Γ edge vector e = v_j - v_i
  std::vector<std::array<int, 2>> dual_edges;  // (left, right) dual vertices of edge (i, j)
  std::vector<char> open_edge;                 // #E_U; boundary edge of Γ
  int num_faces = 0;
  int num_dual_vertices = 0;                   // num_faces + chains.size()
  std::vector<std::vector<int>> chains;        // E_U indices of each open-edge chain
  std::vector<int> unknown_of_vertex;          // #V -> index in V_U or -1 (supported)
  std::vector<int> unsupported;                // V_U vertex ids
  std::vector<int> dual_pins;                  // one dual vertex per dual component
  std::vector<std::vector<int>> vertex_edges;  // #V -> incident E_U edges
  /// Groups of supported vertices (joined by supported edges) around which Γ* closes: an
  /// interior point support or support polygon, or a boundary support between two runs of the
  /// same open chain. Γ* is single-valued, so the TNA model gives such a group no net
  /// horizontal reaction (paper §3); supports on the boundary between chains do take one.
  std::vector<std::vector<int>> closed_support_groups;
};

/// Orients faces counter-clockwise, checks the embedding and derives the topology.
/// Checks: finite coordinates, face indices in range, faces with >= 3 distinct vertices and
/// non-zero area, each directed edge used once (consistent, non-overlapping faces), no two
/// edges crossing, no zero-length edge, at least one support, every unsupported vertex on
/// an edge, every connected component of the unsupported graph reaching a support, manifold
/// boundary at unsupported vertices. \throws InvalidInput naming `where`.
TnaTopology prepare_form_diagram(FormDiagram& form, const std::string& where);

/// Connectivity C (|E_U| x |V|), +1 at i and -1 at j for e = (i, j) (paper Eq. 6).
Eigen::SparseMatrix<double> connectivity(const TnaTopology& topo);

/// Barycentres of the faces of Γ (and of each chain's edge midpoints, pushed outward),
/// rotated by -90° so that corresponding edges are parallel: the paper's initial Γ* (§5.1).
Eigen::MatrixX2d initial_dual(const FormDiagram& form, const TnaTopology& topo);

}  // namespace masonry::gen
