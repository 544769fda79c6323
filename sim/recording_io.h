#pragma once
// Recorded sequences as files: CSV and JSON (block transforms per frame, the toolkit's Z-up
// frame) and a GLB (glTF's +Y-up frame, metres, see gltf_util.h) with one node per block
// named and numbered as in parts.json/blocks.glb (Assembly::block_ids: "B0007", extras.id 7),
// fixed springers as static nodes under their own ids, abutments/ground as support_N, and one
// animation "collapse" with translation + rotation channels per block (three.js and Blender
// play it); a point-load run adds a "point_load" arrow node that follows the loaded block,
// its length growing with the load, its extras holding the load [N] per frame.
#include <string>
#include <vector>

#include "sim/protocols.h"

namespace masonry::sim {

/// time_s, block, x, y, z, qx, qy, qz, qw (centroid and rotation from the initial pose).
std::string recording_csv(const Recording& rec);
/// {"frames": [{"t": ..., "blocks": [[x, y, z, qx, qy, qz, qw], ...]}, ...]}
std::string recording_json(const Recording& rec);
/// Binary glTF 2.0 of the assembly with the recording as an animation ("collapse").
/// Node extras carry the block id, mass and volume. \throws std::runtime_error on failure.
std::string recording_glb(const Assembly& a, const Recording& rec);

/// `count` PNG frames (evenly spaced over the recording, the last one included; with an
/// aftermath (Recording::collapse_frame), half up to the collapse criterion, half after) of the blocks
/// and supports: orthographic elevation from -y, slightly raised, flat shaded, z-buffered,
/// joints and outlines drawn as lines, the point load as a red arrow scaled by its magnitude.
std::vector<std::string> recording_png_frames(const Assembly& a, const Recording& rec, int count = 6,
                                              int width_px = 1280);

}  // namespace masonry::sim
