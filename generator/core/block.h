#pragma once
// Solid blocks as plain data, shared by the block generator (§6), the Bullet module and the
// static verifier. A block is a closed polyhedron with outward, counter-clockwise faces.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace masonry::gen {

/// Coulomb friction coefficient μ between any two bodies unless a scene sets
/// `simulation.friction` (dry stone joints; notes/bullet-module.md).
inline constexpr double kDefaultFriction = 0.8;

struct Block {
  Eigen::MatrixX3d vertices;            // #V x 3 [m]
  std::vector<std::vector<int>> faces;  // polygons, counter-clockwise seen from outside
};

struct MassProperties {
  double volume = 0.0;                         // [m^3]
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the centroid, per unit density [m^5]
};

/// Exact volume, centroid and inertia tensor of a closed polyhedron (divergence theorem over
/// a fan triangulation of each face; Mirtich 1996 / Eberly's polyhedral mass properties).
/// Negative volume means inward-oriented faces.
MassProperties mass_properties(const Block& block);

/// Newell normal of polygon `face` over the vertex rows V (#V x 3): its length is twice the
/// polygon's area, its direction the outward normal of a counter-clockwise face.
Eigen::Vector3d newell_normal(const Eigen::MatrixX3d& V, const std::vector<int>& face);

/// Largest distance of a vertex outside the plane of a face (Newell normal), over the
/// bounding-box diagonal: 0 for a convex block (INFINITY for a degenerate face).
double concavity(const Block& block);

/// True when every vertex lies on the inner side of every face plane within `tol` (relative
/// to the block's size): the block may be simulated as its convex hull.
bool is_convex(const Block& block, double tol = 1e-9);

/// Axis-aligned box [lo, hi] as a block.
Block box_block(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

/// Prism: a counter-clockwise planar polygon in the (x, z) plane (points as (x, z)) extruded
/// along y from y0 to y1.
Block prism_xz(const std::vector<Eigen::Vector2d>& polygon_xz, double y0, double y1);

/// A validation or generated assembly: dynamic blocks, static supports, removable formwork.
struct BlockAssembly {
  std::string name;
  std::vector<Block> blocks;
  std::vector<std::vector<Block>> block_pieces;  // per block: convex pieces it collides as
                                                 // (empty or missing: its own convex hull)
  std::vector<Block> supports;   // static (ground, pillars, walls)
  std::vector<Block> formwork;   // static/kinematic, removed by the formwork protocol
  double density_kg_m3 = 2000.0;
  double friction = kDefaultFriction;  // Coulomb μ between any two bodies
  double characteristic_length_m = 1.0;  // R of an arch, span scale: displacement reference
  double span_m = 1.0;           // report displacements over this
  int load_block = -1;           // default block for the point-load protocol (-1: middle)
  /// Ids the exports name bodies by (collapse.glb, frames), so every file of a run numbers a
  /// block the same way (parts.json, blocks.glb, STL names): block b is block_ids[b] (empty:
  /// b); support s is the model's block support_ids[s] (a fixed springer, possibly one of its
  /// pieces) or -1 (an abutment or the ground; empty: all -1).
  std::vector<int> block_ids, support_ids;
  int block_id(size_t b) const { return b < block_ids.size() ? block_ids[b] : static_cast<int>(b); }
  int support_id(size_t s) const { return s < support_ids.size() ? support_ids[s] : -1; }
};

/// The one name of block `id` in every export: "B0000", "B0001", ...
std::string block_name(int id);

}  // namespace masonry::gen
