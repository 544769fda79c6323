#pragma once
// Stage 9 for target scenes: the solid blocks of the tessellation (paper §6) as a Bullet
// assembly — blocks on their supports and on a formwork, ready for the protocols.
#include <vector>

#include "masonry/generator/tessellation.h"
#include "masonry/sim/assemblies.h"

namespace masonry::sim {

struct GeneratedAssemblyOptions {
  double density_kg_m3 = 2000.0;
  double friction = 0.8;
  double formwork_depth = 0.0;  ///< [m] slab under each block's intrados (0: the shell thickness)
};

struct GeneratedAssembly {
  Assembly assembly;
  /// Block of the assembly → block of the tessellation (the dynamic ones; springers that rest
  /// on interior supports are fixed and become static supports).
  std::vector<int> tessellation_block;
  int fixed_springers = 0;      ///< supported blocks without an abutment (walls, pillars inside Ω)
  int abutments = 0;            ///< static abutments under supported boundary faces
  double max_concavity = 0.0;   ///< of the dynamic blocks (curvature of intrados/extrados)
  int compound_blocks = 0;      ///< dynamic blocks colliding as several convex pieces
  int collision_pieces = 0;     ///< convex shapes of all dynamic blocks
};

/// Blocks = the tessellation's solids; supports = its abutments plus every supported block
/// that has no supported boundary face (a springer on an interior wall or pillar, fixed);
/// formwork = one slab under each dynamic block's intrados, struck downward (−z). Lengths:
/// characteristic length = half the larger plan extent, span = the larger plan extent. Load
/// block: the block whose centroid is farthest in plan from every supported point.
/// \throws std::invalid_argument when nothing is supported or no block is free.
GeneratedAssembly assembly_from_tessellation(const gen::Tessellation& t, const GeneratedAssemblyOptions& o);

}  // namespace masonry::sim
