#pragma once
// Loaders of user targets (scene key `target`): a muparser expression, a mesh file read with assimp.
#include <Eigen/Core>
#include <memory>
#include <string>

#include "generator/core/height_field.h"

namespace masonry::gen {

/// muparser expression in the variables x and y (e.g. "1 - 0.25*(x^2+y^2)").
/// \throws InvalidInput when the expression does not parse or uses other variables.
std::shared_ptr<HeightField> make_expression_field(const std::string& expression);

/// A triangle mesh read with assimp (any format it reads), polygons triangulated, coincident
/// vertices welded (closer than 1e-7 of the bounding-box diagonal), degenerate triangles dropped.
/// assimp runs in a child process, stopped after 10 s + 1 s per MB: a file that crashes or hangs
/// it is an input error. At most kMaxMeshVertices vertices. \throws IoError (missing file),
/// InvalidInput (not a regular file, too large, unreadable, crashed or hung the importer) naming `where`.
struct LoadedMesh {
  Eigen::MatrixX3d V;
  Eigen::MatrixX3i F;
};
LoadedMesh load_mesh(const std::string& path, const std::string& where);

}  // namespace masonry::gen
