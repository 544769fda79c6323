#pragma once
// The documented resource limits of every input (README "Limits", scenes/README.md). Input beyond
// a limit is refused before any work with exit 3 and a one-line message naming the file and the
// key. Each maximum was run to the end on the reference machine (2 cores): the figures are in
// notes/bad-input.md.
#include <cstddef>
#include <cstdint>

namespace masonry {

/// Longest path accepted (Linux PATH_MAX less the terminating zero).
inline constexpr std::size_t kMaxPathLength = 4095;
/// Largest input files: JSON (scenes, form diagrams, reports) and binary inputs (meshes, images).
inline constexpr std::uintmax_t kMaxJsonFileBytes = 64ull << 20;
inline constexpr std::uintmax_t kMaxBinaryFileBytes = 512ull << 20;
/// Deepest nesting of objects and arrays in any JSON input (scene files need 6).
inline constexpr int kMaxJsonDepth = 64;
/// Decoded heightmap pixels (checked from the image header, before decoding).
inline constexpr double kMaxHeightmapPixels = 16.0 * 1024 * 1024;
/// Vertices of a target mesh.
inline constexpr int kMaxMeshVertices = 2000000;
/// Vertices of a form diagram Γ: a grid ((nx + 1)(ny + 1)), a generated one (`generate.vertices`)
/// or a file.
inline constexpr int kMaxFormVertices = 20000;
/// Samples of the domain meshes behind form generation and the block pattern (`domain_vertices`).
inline constexpr int kMaxDomainVertices = 200000;
/// Blocks of a generated tessellation (`blocks.count`) and of a validation assembly.
inline constexpr int kMaxBlocks = 2000;
/// Time steps of one simulated protocol (ramp + settle + load or tilt + aftermath) / time step.
inline constexpr double kMaxSimulationSteps = 2e6;
/// Recorded frames of one simulation (sample rate × simulated time).
inline constexpr double kMaxRecordedFrames = 20000;

}  // namespace masonry
