#pragma once
// Stage 9 for target scenes: the solid blocks of the tessellation (paper §6) as a Bullet
// assembly — blocks on their supports and on a formwork, ready for the protocols.
#include <vector>

#include "generator/core/shell_blocks.h"
#include "sim/assemblies.h"

namespace masonry::sim {

struct GeneratedAssemblyOptions {
  double density_kg_m3 = 2000.0;
  double friction = gen::kDefaultFriction;
  double formwork_depth = 0.0;  ///< [m] slab under each block's intrados (0: the shell thickness)
  /// false (default): blocks with a supported boundary face rest on static abutment prisms and
  /// may slide or rock on them; blocks on interior supports are fixed. true (the paper's
  /// printed models: "a wooden base ... to hold the supported blocks in place"): every block
  /// touching a support is fixed.
  bool fix_supported = false;
  /// A fixed block becomes a support as its convex collision pieces (Bullet) or, false, as its
  /// own solid (the static verdicts: only its outer faces touch anything, and the cuts between
  /// pieces need not be planar).
  bool fixed_as_pieces = true;
};

struct GeneratedAssembly {
  Assembly assembly;
  /// Block of the assembly → block of the tessellation (the dynamic ones; springers that rest
  /// on interior supports are fixed and become static supports).
  std::vector<int> tessellation_block;
  int fixed_springers = 0;      ///< supported blocks fixed in place
  int abutments = 0;            ///< static abutments behind supported boundary faces (fix_supported off)
  int mitred_abutment_ends = 0; ///< abutment ends mitred at sharp reflex corners of the boundary (sim::abutments)
  double max_concavity = 0.0;   ///< of the dynamic blocks (curvature of intrados/extrados)
  int compound_blocks = 0;      ///< dynamic blocks colliding as several convex pieces
  int collision_pieces = 0;     ///< convex shapes of all dynamic blocks
};

/// Per block of the tessellation: true when it is fixed in place (a static body): every
/// supported block (fix_supported), or the supported blocks without a supported boundary face
/// (springers on interior walls or pillars; the others rest on abutments).
std::vector<bool> fixed_blocks(const gen::ShellBlocks& t, bool fix_supported);

/// Blocks = the tessellation's solids; supports = every supported block (fix_supported), or
/// the abutments plus the supported blocks without a supported boundary face (springers on
/// interior walls or pillars);
/// formwork = one slab under each dynamic block's intrados, struck downward (−z). Lengths:
/// characteristic length = half the larger plan extent, span = the larger plan extent. Load
/// block: the block whose centroid is farthest in plan from every supported point.
/// \throws std::invalid_argument when nothing is supported or no block is free.
GeneratedAssembly assembly_from_tessellation(const gen::ShellBlocks& t, const GeneratedAssemblyOptions& o);

}  // namespace masonry::sim
