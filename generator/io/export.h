#pragma once
// Stage 8: exports of the block model for game engines and viewers (one GLB: a node per block
// at its centroid with extras and physics, supports as static nodes), OBJ, and pictures (plan
// SVG of the pattern, PNG render); 3D printing is in print_kit.h. glTF and OBJ are +Y up,
// metres (gltf_util.h's to_gltf); the toolkit computes Z up. Every function returns the file's
// bytes. `supports` are the static bodies of the physics (sim/abutments()), drawn and exported
// beside the blocks.
#include <string>
#include <vector>

#include "generator/core/domain.h"
#include "generator/blocks/tessellation.h"

namespace masonry::gen {

struct ExportOptions {
  double print_scale = 1.0;        ///< model length = real length × print_scale (1:10 → 0.1)
  double density_kg_m3 = 2000.0;   ///< for masses in the manifest and GLB extras (real scale)
  double friction = kDefaultFriction;  ///< Coulomb μ recorded in the GLB extras (the simulation's)
  double restitution = 0.0;        ///< recorded in the GLB physics material (the simulation's: 0)
  bool omi_physics = true;         ///< physics in blocks.glb: OMI_physics_body/shape and KHR_physics_rigid_bodies
  /// Physics as the simulation runs it (the pipeline fills these from sim/): per block its convex
  /// collision pieces (empty: its own convex hull) and whether it is fixed (a static body).
  std::vector<std::vector<Block>> collision_pieces;
  std::vector<bool> fixed;
};

/// One GLB (+Y up, metres): node "B0000"… per block at its centroid (extras id, course,
/// mass_kg, volume_m3, friction, restitution, supported, fixed, neighbours, convex, collision),
/// supports as static nodes, course colours; physics (OMI_physics_body/shape and
/// KHR_physics_rigid_bodies): dynamic blocks with their mass, fixed blocks and supports static,
/// colliders = convex hulls of the block (or of each of its collision pieces, child nodes
/// "B0007_piece_0"…, the pieces the simulation used), friction and restitution in one material.
std::string blocks_glb(const ShellBlocks& t, const std::vector<Block>& supports, const ExportOptions& o);
/// All blocks (and supports) as one OBJ with an object per block, +Y up (OBJ tools' convention).
std::string blocks_obj(const ShellBlocks& t, const std::vector<Block>& supports);
/// Plan view of the pattern: blocks coloured by course, ids, open edges and supports marked.
std::string blocks_plan_svg(const Domain& domain, const ShellBlocks& t);
/// Shaded render of the 3D model (software z-buffer), PNG bytes.
std::string blocks_render_png(const ShellBlocks& t, const std::vector<Block>& supports, int width = 960, int height = 720);

}  // namespace masonry::gen
