#pragma once
// Recorded sequences as files: CSV and JSON (block transforms per frame) and a GLB with one
// node per block (origin at its centroid), supports as static nodes, and one animation with
// translation + rotation channels per block (three.js and Blender play it).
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

/// `count` PNG frames (evenly spaced over the recording, the last one included) of the blocks
/// and supports: orthographic elevation from -y, slightly raised, flat shaded, z-buffered.
std::vector<std::string> recording_png_frames(const Assembly& a, const Recording& rec, int count = 6,
                                              int width_px = 640);

}  // namespace masonry::sim
