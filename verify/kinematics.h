#pragma once
// Blocks that can drop out: a block whose joints all open or slide for some downward translation
// (its neighbours and supports held where they are) is held up by friction alone, and only as
// long as its neighbours clamp it. Such a block stands in the contact verdict, whose elastic
// joints keep the clamping the shell's thrust gives them, and may fall in Bullet, where the
// rigid, statically indeterminate shell can route its thrust around the block (hall_10x6's
// block 86; notes/static-verdicts.md). Geometry only, no forces: a translation d with
// d_z < 0 and n_k · d >= 0 for every interface k of the block (n_k pointing from the other body
// into the block), within `max_angle_deg` of straight down. Rotations are not tried: a block
// listed here can certainly drop out; one not listed might still, by turning.
#include <vector>

#include "generator/core/block.h"
#include "verify/rbe.h"

namespace masonry::verify {

struct DropOut {
  int block = -1;             ///< index in the assembly
  Eigen::Vector3d direction;  ///< the steepest unit translation that opens or slides every joint of it
  int joints = 0;             ///< its interfaces
};

/// The blocks of `a` that can translate out of their joints downward (see above), each with the
/// steepest such direction, in block order. Blocks without any interface are listed too (they fall).
std::vector<DropOut> drop_out_blocks(const gen::BlockAssembly& a, const std::vector<Interface>& interfaces,
                                     double max_angle_deg = 60.0);

}  // namespace masonry::verify
