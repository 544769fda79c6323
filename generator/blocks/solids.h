#pragma once
// Solid blocks of the staggered pattern (paper §6): each block polygon lifted to S and extruded
// ± thickness/2 along the joint axes of its corners (joint_axes.h: planar side faces; the
// paper's vertex normals when planar joints are off); side faces of neighbouring blocks use the
// same points and the same diagonal, so interfaces coincide exactly. The vertex layout and face roles
// of every solid are explicit (ShellBlockLayout, generator/core/shell_blocks.h). CGAL checks of
// the solids are in solid_check_cgal.cpp.
#include <Eigen/Core>
#include <vector>

#include "generator/core/block.h"
#include "generator/core/height_field.h"
#include "generator/core/shell_blocks.h"

namespace masonry::gen {

/// The block corners of the pattern vertices: on each vertex's joint axis (joint_axes.h; the
/// normal itself without planar joints), at ± t/2 from S measured along the normal.
struct ShellOffset {
  const Eigen::MatrixX3d& points;   ///< pattern vertices on S (#P x 3)
  const Eigen::MatrixX3d& normals;  ///< unit vertex normals (#P x 3)
  const Eigen::MatrixX3d& axes;     ///< unit joint axes, axes·normals > 0 (#P x 3)
  double half_thickness = 0.0;      ///< t/2 [m]
  Eigen::Vector3d offset(int v) const {
    return Eigen::Vector3d(axes.row(v) * (half_thickness / axes.row(v).dot(normals.row(v))));
  }
  Eigen::Vector3d top(int v) const { return Eigen::Vector3d(points.row(v).transpose() + offset(v)); }
  Eigen::Vector3d bot(int v) const { return Eigen::Vector3d(points.row(v).transpose() - offset(v)); }
};

struct ShellSolid {
  Block solid;
  ShellBlockLayout layout;
};

/// The solid of one block polygon (pattern vertex ids, counter-clockwise in plan): extrados and
/// intrados corners at S ± t/2 (shell.top / shell.bot); caps fanned about the block's centre
/// (the mean of its corners in plan, lifted onto `surface`, ± t/2 along the mean normal) when
/// the polygon is star-shaped in plan from the extrados centre (every corner triangle's doubled
/// area above 1e-9 × `length_scale`²), else ear-clipped in plan without centre vertices; two triangles
/// per side quad, split along the diagonal from the intrados corner of the smaller vertex id
/// to the extrados corner of the larger, so both neighbours split it alike.
ShellSolid extrude_block(const ShellOffset& shell, const std::vector<int>& polygon, const HeightField& surface,
                         double length_scale);

/// BlockInfo::concavity of a solid: the largest distance of a vertex outside the plane of one
/// of its faces (through the face's first three vertices), over the solid's diameter (largest
/// vertex distance); 0 for a point. (core's concavity() uses Newell planes and the bounding-box
/// diagonal instead.)
double concavity_by_diameter(const Block& block);

/// Solids of all blocks of `T` (polygons in T.info, vertices in T.points and T.normals): fills
/// T.solids, T.layout, T.checks, T.thickness, each block's mass, concavity and convexity
/// (concavity_by_diameter <= `convex_tolerance`), and the metrics non_convex_blocks, volume_sum and
/// invalid_solids (failed checks or volume <= 0). `length_scale`: see extrude_block.
void build_solids(ShellBlocks& T, const HeightField& surface, double thickness, double length_scale,
                  double convex_tolerance);

/// CGAL checks of one solid (closed, manifold, outward, no self-intersection).
SolidCheck check_solid(const Block& b);
/// True when `a`, shrunk about its centroid by the factor (1 - shrink), still touches or
/// penetrates `b` (CGAL do_intersect on the closed triangle meshes, exact predicates): two
/// blocks that only share an interface return false for any shrink > 0.
bool solids_overlap(const Block& a, const Block& b, double shrink = 1e-6);

}  // namespace masonry::gen
