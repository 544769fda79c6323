#pragma once
// Stage 8: exports of the block model — 3D printing (binary STL per block in millimetres, a
// parts manifest, a 3MF kit), game engines (one GLB: a node per block at its centroid with
// extras, supports as static nodes, OMI_physics_body/shape), OBJ, and pictures (plan SVG of
// the pattern, PNG render). Every function returns the file's bytes; nothing touches the disk
// except kit_3mf's temporary zip. `supports` are the static bodies of the physics (sim/
// abutments()), drawn and exported beside the blocks.
#include <string>
#include <vector>

#include "generator/core/domain.h"
#include "generator/blocks/tessellation.h"

namespace masonry::gen {

struct ExportOptions {
  double print_scale = 1.0;        ///< model length = real length × print_scale (1:10 → 0.1)
  double density_kg_m3 = 2000.0;   ///< for masses in the manifest and GLB extras (real scale)
  double friction = kDefaultFriction;  ///< Coulomb μ recorded in the GLB extras (the simulation's)
  bool omi_physics = true;         ///< OMI_physics_body / OMI_physics_shape (extensionsUsed only)
};

/// Binary STL of one block, coordinates in millimetres at print scale, 80-byte header naming it.
std::string block_stl(const Block& block, double print_scale, const std::string& name);
/// Parts manifest: id, name, course, mass, volume, centroid, neighbours, supported, convex,
/// suggested print orientation (intrados down: the block's mean normal as "up").
std::string parts_manifest_json(const ShellBlocks& t, const ExportOptions& o);
std::string parts_manifest_csv(const ShellBlocks& t, const ExportOptions& o);
/// 3MF kit: one named object per block (partnumber = name), vertices relative to the block's
/// centroid, a build item per block placing it in the assembled pose; millimetres.
/// \throws IoError when the zip cannot be written.
std::string kit_3mf(const ShellBlocks& t, const ExportOptions& o);
/// One GLB: node "B0000"… per block at its centroid (extras id, course, mass_kg, volume_m3,
/// friction, supported, neighbours, convex), supports as static nodes, course colours.
std::string blocks_glb(const ShellBlocks& t, const std::vector<Block>& supports, const ExportOptions& o);
/// All blocks (and supports) as one OBJ with a group per block.
std::string blocks_obj(const ShellBlocks& t, const std::vector<Block>& supports);
/// Plan view of the pattern: blocks coloured by course, ids, open edges and supports marked.
std::string blocks_plan_svg(const Domain& domain, const ShellBlocks& t);
/// Shaded render of the 3D model (software z-buffer), PNG bytes.
std::string blocks_render_png(const ShellBlocks& t, const std::vector<Block>& supports, int width = 960, int height = 720);

}  // namespace masonry::gen
