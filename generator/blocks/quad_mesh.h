#pragma once
// The quad-dominant mesh Q of the fitted surface S at block resolution (paper §6, "Initial quad
// mesh"), once lifted onto S: short-edge collapse, vertex normals, edges and open vertices, and
// the smallest radius of curvature that bounds the shell thickness. Q itself is the form-diagram
// generator's output (generate_form_diagram) with S as the target.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "generator/core/height_field.h"

namespace masonry::gen {

/// Collapses the edges of the polygon mesh `faces` on `points` shorter than `min_length` (two
/// streamlines meeting the boundary almost at one point would make slivers of blocks). Edges
/// (u, v) are visited in (min, max) vertex order; one shorter than `min_length` (between the
/// current positions of u and v) whose ends lie in different merged groups a = root(u),
/// b = root(v) is collapsed. When a and b differ in being on the boundary or in being
/// supported, one survives unmoved: a if it is on the boundary or supported, else b (so a
/// boundary vertex a absorbs a supported b). Otherwise a moves to the midpoint of a and b,
/// lifted back onto `surface`, and absorbs b. Faces left with fewer than three vertices are
/// dropped, a face left meeting a vertex twice is split there into loops that do not (two-corner
/// spikes dropped); vertex ids are kept (absorbed vertices become unused). Returns the number of edges
/// collapsed.
int collapse_short_edges(Eigen::MatrixX3d& points, std::vector<std::vector<int>>& faces,
                         const std::vector<char>& supported, double min_length, const HeightField& surface);

struct VertexNormals {
  Eigen::MatrixX3d normals;  ///< #P x 3, unit, upward (z >= 0); (0, 0, 1) at unused vertices
  double area = 0.0;         ///< Σ face areas (Newell)
};

/// Vertex normals of the polygon mesh `faces` on `points`: the sum of the Newell normals of
/// the incident faces (area weighted), turned upward and normalised.
VertexNormals vertex_normals(const Eigen::MatrixX3d& points, const std::vector<std::vector<int>>& faces);

struct MeshEdges {
  std::vector<std::array<int, 2>> edges;  ///< unique edges (i < j), ascending
  std::vector<char> on_open;              ///< per vertex: on a boundary edge that is not supported at both ends
};

/// Edges of `faces` (over `vertices` points) and the vertices on open (unsupported) boundary edges.
MeshEdges mesh_edges(const std::vector<std::vector<int>>& faces, const std::vector<char>& supported, int vertices);

/// Smallest radius of curvature of the surface sampled by `points` and unit `normals`, from
/// the normal turn along every edge (R = |e| / (2 sin(angle / 2))); edges shorter than
/// `min_edge_length` or turning by `crease_deg` or more (creases) are ignored. Infinity when
/// no edge turns.
double min_radius_of_curvature(const Eigen::MatrixX3d& points, const Eigen::MatrixX3d& normals,
                               const std::vector<std::array<int, 2>>& edges, double min_edge_length, double crease_deg);

}  // namespace masonry::gen
