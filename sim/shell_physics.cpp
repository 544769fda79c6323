#include "sim/shell_physics.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <map>
#include <utility>

namespace masonry::sim {
namespace {

// Convex pieces a block collides as (empty: the block's hull is already inside every joint
// plane within `tol`). Blocks have k corners (top rows 0..k-1, bottom k..2k-1) and, when star
// shaped, the extrados/intrados centres (rows 2k, 2k+1): pieces are runs of consecutive fan
// sectors, grown while every vertex stays inside all joint planes (a straight corner whose
// two joint planes differ makes a crease a single hull would bridge into the neighbour).
// Not star shaped: one prism per ear-clip triangle.
std::vector<gen::Block> block_pieces(const gen::Block& blk, int k, bool star, const std::vector<std::array<int, 3>>& tris, double tol) {
  std::vector<std::pair<Eigen::Vector3d, double>> planes;  // joint planes, outward normal
  for (int i = 0; i < k; ++i) {
    const int j = (i + 1) % k;
    const int q[4] = {k + i, k + j, j, i};
    Eigen::Vector3d n = Eigen::Vector3d::Zero(), c = Eigen::Vector3d::Zero();
    for (int a = 0; a < 4; ++a) {
      n += Eigen::Vector3d(blk.vertices.row(q[a])).cross(Eigen::Vector3d(blk.vertices.row(q[(a + 1) % 4])));
      c += blk.vertices.row(q[a]).transpose() / 4.0;
    }
    if (n.norm() <= 0) continue;
    n.normalize();
    planes.emplace_back(n, n.dot(c));
  }
  auto inside = [&](const std::vector<int>& rows) {
    for (const auto& [n, d] : planes)
      for (int r : rows)
        if (n.dot(blk.vertices.row(r).transpose()) - d > tol) return false;
    return true;
  };
  std::vector<int> all(static_cast<size_t>(blk.vertices.rows()));
  for (size_t r = 0; r < all.size(); ++r) all[r] = int(r);
  if (inside(all)) return {};
  auto prism = [&](const std::vector<int>& rows_top, const std::vector<int>& rows_bot) {
    gen::Block p;  // convex by construction of the check; faces only for the record (hull in Bullet)
    const int m = int(rows_top.size());
    p.vertices.resize(2 * m, 3);
    for (int i = 0; i < m; ++i) p.vertices.row(i) = blk.vertices.row(rows_top[size_t(i)]), p.vertices.row(m + i) = blk.vertices.row(rows_bot[size_t(i)]);
    std::vector<int> top, bottom;
    for (int i = 0; i < m; ++i) top.push_back(i), bottom.push_back(2 * m - 1 - i);
    p.faces = {top, bottom};
    for (int i = 0; i < m; ++i) p.faces.push_back({m + i, m + (i + 1) % m, (i + 1) % m, i});
    return p;
  };
  std::vector<gen::Block> out;
  if (!star) {
    for (const auto& t : tris) out.push_back(prism({t[0], t[1], t[2]}, {k + t[0], k + t[1], k + t[2]}));
    return out;
  }
  // runs of sectors [s, e): corners s..e (mod k) plus the two centres
  auto rows_of = [&](int s0, int len) {
    std::vector<int> r = {2 * k, 2 * k + 1};
    for (int i = 0; i <= len; ++i) r.push_back((s0 + i) % k), r.push_back(k + (s0 + i) % k);
    return r;
  };
  std::vector<std::pair<int, int>> best;
  for (int start = 0; start < k; ++start) {
    std::vector<std::pair<int, int>> runs;
    int s0 = start, done = 0;
    while (done < k) {
      int len = 1;
      while (done + len < k && inside(rows_of(s0, len + 1))) ++len;
      runs.emplace_back(s0, len);
      s0 = (s0 + len) % k;
      done += len;
    }
    if (best.empty() || runs.size() < best.size()) best = runs;
  }
  for (const auto& [s0, len] : best) {
    std::vector<int> top = {2 * k}, bot = {2 * k + 1};
    for (int i = 0; i <= len; ++i) top.push_back((s0 + i) % k), bot.push_back(k + (s0 + i) % k);
    out.push_back(prism(top, bot));
  }
  return out;
}

}  // namespace

std::vector<std::vector<gen::Block>> collision_pieces(const gen::ShellBlocks& s, const ShellPhysicsOptions& o) {
  std::vector<std::vector<gen::Block>> out(s.solids.size());
  for (size_t b = 0; b < s.solids.size(); ++b) {
    const gen::ShellBlockLayout& lay = s.layout[b];
    const bool star = lay.extrados_centre >= 0;
    std::vector<std::array<int, 3>> tris;
    if (!star)
      for (int f : lay.extrados_faces) {
        const auto& face = s.solids[b].faces[size_t(f)];
        tris.push_back({face[0], face[1], face[2]});
      }
    out[b] = block_pieces(s.solids[b], lay.corners, star, tris, o.piece_tolerance * s.thickness);
  }
  return out;
}

std::vector<gen::Block> abutments(const gen::ShellBlocks& s, const ShellPhysicsOptions& o) {
  // pattern edge -> blocks, and the extrados/intrados corner of each pattern vertex
  std::map<std::pair<int, int>, std::vector<int>> edge_blocks;
  std::map<int, std::pair<Eigen::Vector3d, Eigen::Vector3d>> corner;  // vertex -> (top, bottom)
  std::map<int, int> vertex_blocks;                                    // vertex -> blocks with that corner
  for (size_t b = 0; b < s.info.size(); ++b) {
    const auto& f = s.info[b].polygon;
    for (size_t k = 0; k < f.size(); ++k) {
      const int u = f[k], v = f[(k + 1) % f.size()];
      edge_blocks[{std::min(u, v), std::max(u, v)}].push_back(int(b));
      ++vertex_blocks[u];
      const auto& lay = s.layout[b];
      corner[u] = {s.solids[b].vertices.row(lay.extrados_corner(int(k))).transpose(),
                   s.solids[b].vertices.row(lay.intrados_corner(int(k))).transpose()};
    }
  }
  auto top = [&](int v) { return corner.at(v).first; };
  auto bot = [&](int v) { return corner.at(v).second; };
  const double trim = o.abutment_end_trim;
  std::vector<gen::Block> out;
  for (const auto& [e, bs] : edge_blocks) {
    if (bs.size() != 1 || !(s.point_supported[size_t(e.first)] && s.point_supported[size_t(e.second)])) continue;
    // orient (a, b) as in the block (counter-clockwise), outward = right of a -> b
    const auto& f = s.info[size_t(bs[0])].polygon;
    int a = e.first, bq = e.second;
    for (size_t k = 0; k < f.size(); ++k)
      if (f[k] == e.second && f[(k + 1) % f.size()] == e.first) std::swap(a, bq);
    const Eigen::Vector2d dir = (s.points.row(bq).head<2>() - s.points.row(a).head<2>()).normalized();
    const Eigen::Vector3d out_dir(dir.y(), -dir.x(), 0.0);
    const double w = o.abutment_depth * s.thickness;
    gen::Block ab;
    ab.vertices.resize(8, 3);
    const Eigen::Vector3d ba = bot(a), bb = bot(bq), ta = top(a), tb = top(bq);
    // trimmed only at an end another block shares: where the face ends at a corner of its own
    // block (a corner block between two abutments), the support reaches the corner
    const double trim_a = vertex_blocks.at(a) > 1 ? trim : 0.0, trim_b = vertex_blocks.at(bq) > 1 ? trim : 0.0;
    ab.vertices.row(0) = (ba + trim_a * (bb - ba)).transpose(), ab.vertices.row(1) = (bb + trim_b * (ba - bb)).transpose();
    ab.vertices.row(2) = (tb + trim_b * (ta - tb)).transpose(), ab.vertices.row(3) = (ta + trim_a * (tb - ta)).transpose();
    for (int i = 0; i < 4; ++i) ab.vertices.row(4 + i) = ab.vertices.row(i) + w * out_dir.transpose();
    ab.faces = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    if (gen::mass_properties(ab).volume < 0)
      for (auto& face : ab.faces) std::reverse(face.begin(), face.end());
    out.push_back(std::move(ab));
  }
  return out;
}

gen::Block formwork_slab(const gen::ShellBlocks& s, int b, double depth) {
  const gen::Block& solid = s.solids[size_t(b)];
  const gen::ShellBlockLayout& lay = s.layout[size_t(b)];
  const int k = lay.corners;
  gen::Block f;
  f.vertices.resize(2 * k, 3);
  for (int i = 0; i < k; ++i) {
    f.vertices.row(i) = solid.vertices.row(lay.intrados_corner(i));
    f.vertices.row(k + i) = solid.vertices.row(lay.intrados_corner(i)) - Eigen::RowVector3d(0, 0, depth);
  }
  std::vector<int> top, bottom;
  for (int i = 0; i < k; ++i) top.push_back(i), bottom.push_back(2 * k - 1 - i);
  f.faces = {top, bottom};
  for (int i = 0; i < k; ++i) {
    const int j = (i + 1) % k;
    f.faces.push_back({i, k + i, k + j, j});
  }
  if (gen::mass_properties(f).volume < 0)
    for (auto& face : f.faces) std::reverse(face.begin(), face.end());
  return f;
}

}  // namespace masonry::sim
