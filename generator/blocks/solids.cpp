#include "generator/blocks/solids.h"

#include <Eigen/Geometry>
#include <algorithm>

#include "generator/blocks/polygons.h"

namespace masonry::gen {
namespace {

constexpr double kStarTolerance = 1e-9;  // doubled corner-triangle area / length_scale² (degenerate below)

// Rows 2k and 2k+1: the extrados and intrados centres (the corners' plan mean lifted onto S,
// ± t/2 along the normalised sum of the corner normals).
void add_centres(const ShellOffset& shell, const std::vector<int>& f, const HeightField& surface, Block& blk) {
  const int k = int(f.size());
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (int v : f) c += shell.points.row(v).head<2>().transpose(), n += shell.normals.row(v).transpose();
  c /= double(k);
  n.normalize();
  const Eigen::Vector3d pc(c.x(), c.y(), surface.height(c.x(), c.y()));
  blk.vertices.row(2 * k) = (pc + shell.half_thickness * n).transpose();
  blk.vertices.row(2 * k + 1) = (pc - shell.half_thickness * n).transpose();
}

// Star-shaped in plan from the extrados centre (row 2k of `blk`).
bool star_shaped(const ShellOffset& shell, const std::vector<int>& f, const Block& blk, double length_scale) {
  const int k = int(f.size());
  const Eigen::Vector2d c = blk.vertices.row(2 * k).head<2>();
  bool star = true;
  for (int i = 0; i < k && star; ++i) {
    const Eigen::Vector2d a = shell.points.row(f[size_t(i)]).head<2>(), bq = shell.points.row(f[size_t((i + 1) % k)]).head<2>();
    star = (a - c).x() * (bq - c).y() - (a - c).y() * (bq - c).x() > kStarTolerance * length_scale * length_scale;
  }
  return star;
}

void add_face(Block& blk, std::vector<int>& role, std::vector<int> face) {
  role.push_back(int(blk.faces.size()));
  blk.faces.push_back(std::move(face));
}

// Extrados and intrados: fans about the centres, or (not star-shaped) ear clipping in plan
// with the centre rows dropped.
void add_caps(const ShellOffset& shell, const std::vector<int>& f, bool star, ShellSolid& s) {
  const int k = int(f.size());
  Block& blk = s.solid;
  ShellBlockLayout& lay = s.layout;
  if (star) {
    lay.extrados_centre = 2 * k, lay.intrados_centre = 2 * k + 1;
    for (int i = 0; i < k; ++i) add_face(blk, lay.extrados_faces, {2 * k, i, (i + 1) % k});
    for (int i = 0; i < k; ++i) add_face(blk, lay.intrados_faces, {2 * k + 1, k + (i + 1) % k, k + i});
    return;
  }
  std::vector<Eigen::Vector2d> q2;
  for (int v : f) q2.push_back(shell.points.row(v).head<2>().transpose());
  for (const auto& tri : ear_clip(q2)) {
    add_face(blk, lay.extrados_faces, {tri[0], tri[1], tri[2]});
    add_face(blk, lay.intrados_faces, {k + tri[0], k + tri[2], k + tri[1]});
  }
  blk.vertices.conservativeResize(2 * k, 3);
}

// Side quad (b_i, b_j, t_j, t_i) of each pattern edge as two triangles; the diagonal joins the
// bottom of the smaller global vertex id to the top of the larger.
void add_sides(const std::vector<int>& f, ShellSolid& s) {
  const int k = int(f.size());
  for (int i = 0; i < k; ++i) {
    const int j = (i + 1) % k;
    if (f[size_t(i)] < f[size_t(j)]) {
      add_face(s.solid, s.layout.side_faces, {k + i, k + j, j});
      add_face(s.solid, s.layout.side_faces, {k + i, j, i});
    } else {
      add_face(s.solid, s.layout.side_faces, {k + i, k + j, i});
      add_face(s.solid, s.layout.side_faces, {k + j, j, i});
    }
  }
}

}  // namespace

ShellSolid extrude_block(const ShellOffset& shell, const std::vector<int>& f, const HeightField& surface, double length_scale) {
  const int k = int(f.size());
  ShellSolid s;
  Block& blk = s.solid;
  blk.vertices.resize(2 * k + 2, 3);
  // Corners on the joint axes (or the vertex normals): neighbours share their side faces exactly
  // (planar with planar joints; twisted where the normals along an edge turn about it without).
  for (int i = 0; i < k; ++i) {
    const int v = f[size_t(i)];
    blk.vertices.row(i) = shell.top(v).transpose();
    blk.vertices.row(k + i) = shell.bot(v).transpose();
  }
  // Caps about the block's centre lifted onto S ± t/2 (a fan from a corner would make
  // degenerate triangles at the straight corners of a merged hexagon).
  add_centres(shell, f, surface, blk);
  const bool star = star_shaped(shell, f, blk, length_scale);
  s.layout.corners = k;
  add_caps(shell, f, star, s);
  add_sides(f, s);
  return s;
}

double concavity_by_diameter(const Block& blk) {
  double diam = 0, depth = 0;
  const int nvb = int(blk.vertices.rows());
  for (int i = 0; i < nvb; ++i)
    for (int j = i + 1; j < nvb; ++j) diam = std::max(diam, (blk.vertices.row(i) - blk.vertices.row(j)).norm());
  for (const auto& face : blk.faces) {
    const Eigen::Vector3d a = blk.vertices.row(face[0]), bb = blk.vertices.row(face[1]), c = blk.vertices.row(face[2]);
    const Eigen::Vector3d n = (bb - a).cross(c - a).normalized();
    for (int i = 0; i < nvb; ++i) depth = std::max(depth, n.dot(Eigen::Vector3d(blk.vertices.row(i)) - a));
  }
  return diam > 0 ? depth / diam : 0.0;
}

void build_solids(ShellBlocks& T, const HeightField& surface, double thickness, double length_scale,
                  double convex_tolerance) {
  const size_t nb = T.info.size();
  T.solids.resize(nb);
  T.checks.resize(nb);
  T.layout.resize(nb);
  T.thickness = thickness;
  const ShellOffset shell{T.points, T.normals, T.axes, 0.5 * thickness};
  for (size_t b = 0; b < nb; ++b) {
    BlockInfo& inf = T.info[b];
    ShellSolid s = extrude_block(shell, inf.polygon, surface, length_scale);
    T.layout[b] = std::move(s.layout);
    inf.mass = mass_properties(s.solid);
    inf.concavity = concavity_by_diameter(s.solid);
    inf.convex = inf.concavity <= convex_tolerance;
    T.metrics.non_convex_blocks += !inf.convex;
    T.metrics.volume_sum += inf.mass.volume;
    T.checks[b] = check_solid(s.solid);
    T.metrics.invalid_solids += !T.checks[b].ok() || inf.mass.volume <= 0;
    T.solids[b] = std::move(s.solid);
  }
}

}  // namespace masonry::gen
