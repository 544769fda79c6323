#pragma once
// The force through each block, from the thrust network of the fit: every edge of the network
// belongs to the block whose plan polygon holds the edge's midpoint; a block's force is the mean
// (and the largest) axial force |w_e| · |e| of its edges, the membrane force the block carries
// in the designed equilibrium. Blocks that hold no midpoint (small blocks between edges) take
// the edge whose midpoint is nearest their plan centroid. Written to block_forces.json by
// `masonry run` and `masonry blocks` (the viewer's "force through the block" colouring).
#include <vector>

#include "generator/core/shell_blocks.h"
#include "generator/tna/best_fit.h"
#include "generator/tna/form_diagram.h"

namespace masonry::gen {

struct BlockForce {
  double mean_N = 0.0;   ///< mean axial force of the block's edges [N]
  double max_N = 0.0;    ///< largest axial force of the block's edges [N]
  int edges = 0;         ///< edges whose midpoint lies in the block (0: `nearest` used)
  int nearest = -1;      ///< edges == 0: the edge (E_U index) nearest the block's plan centroid
};

/// One entry per block of `t` (t.info order). Edges with a non-finite force are skipped; a
/// network without any finite edge gives zeros.
std::vector<BlockForce> block_thrust_forces(const ShellBlocks& t, const TnaTopology& topo, const ThrustNetwork& net);

}  // namespace masonry::gen
