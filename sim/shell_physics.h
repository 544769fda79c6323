#pragma once
// Physics data of generated shells (paper §6 blocks → a physics engine or the static LP): the
// convex pieces a block collides as, the static abutments behind supported boundary faces and
// the formwork slabs under the intrados. Built from gen::ShellBlocks' explicit vertex layout
// (ShellBlockLayout), pure geometry (no Bullet type), shared by the simulation (sim/), the
// blocks.glb physics extras (pipeline/) and the static verifier.
#include <Eigen/Geometry>
#include <vector>

#include "generator/core/shell_blocks.h"

namespace masonry::sim {

struct ShellPhysicsOptions {
  /// A block's own convex hull is used when every vertex lies inside each of its joint planes
  /// within this fraction of the thickness; otherwise it collides as convex pieces. The hull
  /// reaches into a neighbour by up to this much, and Bullet pushes the overlap apart at the
  /// first step: 1 % of t (0.8 mm at t = 8 cm) gave start-up pushes of 0.03 mm on Stairs (b),
  /// 1e-4 (8 µm) gives 0.0016 mm (goal 0.01 mm) for 14 % more Bullet time (74 compounds, was 65).
  double piece_tolerance = 1e-4;
  /// Abutment depth behind a supported boundary face, in thicknesses.
  double abutment_depth = 1.0;
  /// Abutments stop this fraction of the face short of each end that another block shares: at
  /// a corner of the boundary the abutment of one face would otherwise reach into the
  /// neighbouring block. An end at a corner of the face's own block (a corner block between two
  /// abutments) is not trimmed: trimming both of its faces there took the support from under
  /// the corner, and Spiral stairs' top corner block tipped out (it stood with 0.0).
  double abutment_end_trim = 0.1;
};

/// #B: convex pieces each block collides as (empty: its own convex hull stays inside its joint
/// planes within piece_tolerance x t). Star-shaped blocks: runs of consecutive fan sectors about
/// the centres, grown while the run's vertices stay inside the planes of the joints it carries
/// and inside its two radial cuts (through the centres and its end corners), fewest runs over
/// all starts; others: one prism per extrados triangle. Pieces share the block's vertices.
std::vector<std::vector<gen::Block>> collision_pieces(const gen::ShellBlocks& s, const ShellPhysicsOptions& o = {});

/// Static abutments: each supported boundary side face (a pattern edge of one block with both
/// ends supported) pushed outward in plan by abutment_depth x t, in ascending edge order. At an
/// end where the boundary turns right by more than 90° (a sharp reflex corner: a notch, a hole
/// of few pattern edges) the outer end follows the bisector of the exterior wedge (a mitre), so
/// the abutment stays out of the block across the corner; the depth shrinks where the mitres of
/// both ends would leave less than a tenth of the face. `mitred_ends`: how many ends were mitred.
std::vector<gen::Block> abutments(const gen::ShellBlocks& s, const ShellPhysicsOptions& o = {}, int* mitred_ends = nullptr);

/// Slab under the intrados of block `b`, `depth` deep along −z (formwork, struck downward).
gen::Block formwork_slab(const gen::ShellBlocks& s, int b, double depth);

}  // namespace masonry::sim
