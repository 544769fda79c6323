#include "sim/shell_physics.h"

#include "generator/core/pattern_edges.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <map>
#include <optional>
#include <set>
#include <utility>

namespace masonry::sim {
namespace {

// Convex pieces a block collides as (empty: the block's hull is already inside every joint
// plane within `tol`). Blocks have k corners (top rows 0..k-1, bottom k..2k-1) and, when star
// shaped, the extrados/intrados centres (rows 2k, 2k+1): pieces are runs of consecutive fan
// sectors (a straight corner whose two joint planes differ makes a crease a single hull would
// bridge into the neighbour). A run grows while its vertices stay inside the planes of the
// joints it carries and on the inner side of its two radial cuts (the planes through the
// centres and its first and last corner). That is what keeps its hull off every neighbour: a
// neighbour across one of its joints lies beyond that joint's plane; the block's other joints
// lie beyond the radial cuts, in other pieces. (Checking every vertex of the run against
// every joint plane of the block, as until 2026-12-24, also refused a run for the plane of a
// joint on the far side of a reflex crease, which it does not carry: 124 of the Teaser's 232
// dynamic blocks became compounds of 716 pieces in all.)
// Not star shaped: one prism per ear-clip triangle.
std::vector<gen::Block> block_pieces(const gen::Block& blk, int k, bool star, const std::vector<std::array<int, 3>>& tris,
                                     const std::vector<char>& joint, double tol) {
  // joint plane of side face i (corners i, i+1), outward normal; a degenerate face has none, nor
  // has a free face on an open edge (it touches nothing, and need not be planar: joint_axes.h)
  std::vector<std::optional<std::pair<Eigen::Vector3d, double>>> planes(static_cast<size_t>(k));
  for (int i = 0; i < k; ++i) {
    if (!joint[size_t(i)]) continue;
    const int j = (i + 1) % k;
    const int q[4] = {k + i, k + j, j, i};
    Eigen::Vector3d n = Eigen::Vector3d::Zero(), c = Eigen::Vector3d::Zero();
    for (int a = 0; a < 4; ++a) {
      n += Eigen::Vector3d(blk.vertices.row(q[a])).cross(Eigen::Vector3d(blk.vertices.row(q[(a + 1) % 4])));
      c += blk.vertices.row(q[a]).transpose() / 4.0;
    }
    if (n.norm() <= 0) continue;
    n.normalize();
    planes[size_t(i)] = std::make_pair(n, n.dot(c));
  }
  auto v = [&](int r) { return Eigen::Vector3d(blk.vertices.row(r).transpose()); };
  auto inside_plane = [&](const Eigen::Vector3d& n, double d, const std::vector<int>& rows) {
    for (int r : rows)
      if (n.dot(v(r)) - d > tol) return false;
    return true;
  };
  auto inside_faces = [&](int first, int count, const std::vector<int>& rows) {
    for (int i = 0; i < count; ++i)
      if (const auto& p = planes[size_t((first + i) % k)]; p && !inside_plane(p->first, p->second, rows)) return false;
    return true;
  };
  std::vector<int> all(static_cast<size_t>(blk.vertices.rows()));
  for (size_t r = 0; r < all.size(); ++r) all[r] = int(r);
  if (inside_faces(0, k, all)) return {};
  auto prism = [&](const std::vector<int>& rows_top, const std::vector<int>& rows_bot) {
    gen::Block p;  // convex by construction of the check; faces only for the record (hull in Bullet)
    const int m = int(rows_top.size());
    p.vertices.resize(2 * m, 3);
    for (int i = 0; i < m; ++i) p.vertices.row(i) = blk.vertices.row(rows_top[size_t(i)]), p.vertices.row(m + i) = blk.vertices.row(rows_bot[size_t(i)]);
    std::vector<int> top, bottom;
    // both caps start at row 0 / m (the centre of a fan run), so that a fan triangulation of the
    // caps is the block's own fan about its centres
    top.push_back(0), bottom.push_back(m);
    for (int i = 1; i < m; ++i) top.push_back(i), bottom.push_back(2 * m - i);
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
  // a run of `len` sectors from corner s0: inside its own joints and its two radial cuts (the
  // plane through both centres and a corner, oriented towards the run's next corner inward)
  auto run_fits = [&](int s0, int len) {
    const std::vector<int> rows = rows_of(s0, len);
    if (!inside_faces(s0, len, rows)) return false;
    const Eigen::Vector3d axis = v(2 * k) - v(2 * k + 1);
    for (const auto& [corner, inward] : {std::pair{s0, (s0 + 1) % k}, std::pair{(s0 + len) % k, (s0 + len - 1) % k}}) {
      Eigen::Vector3d n = axis.cross(v(corner) - v(2 * k + 1));
      if (n.norm() <= 0) return false;
      n.normalize();
      if (n.dot(v(inward) - v(corner)) > 0) n = -n;  // outward: away from the run
      std::vector<int> others;  // the cut's own corner rows define it (top and bottom need not
      for (int r : rows)        // be coplanar with the centres: a slight twist is no crossing)
        if (r != corner && r != k + corner) others.push_back(r);
      if (!inside_plane(n, n.dot(v(corner)), others)) return false;
    }
    return true;
  };
  std::vector<std::pair<int, int>> best;
  for (int start = 0; start < k; ++start) {
    std::vector<std::pair<int, int>> runs;
    int s0 = start, done = 0;
    while (done < k) {
      int len = 1;
      while (done + len < k && run_fits(s0, len + 1)) ++len;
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
  // joints: interfaces and faces against an abutment (generator/core/pattern_edges.h)
  const gen::PatternEdges pattern = gen::pattern_edges(s);
  for (size_t b = 0; b < s.solids.size(); ++b) {
    const std::vector<int>& poly = s.info[b].polygon;
    std::vector<char> joint(poly.size(), 1);
    for (size_t i = 0; i < poly.size(); ++i) joint[i] = pattern.joint(poly[i], poly[(i + 1) % poly.size()]);
    const gen::ShellBlockLayout& lay = s.layout[b];
    const bool star = lay.extrados_centre >= 0;
    std::vector<std::array<int, 3>> tris;
    if (!star)
      for (int f : lay.extrados_faces) {
        const auto& face = s.solids[b].faces[size_t(f)];
        tris.push_back({face[0], face[1], face[2]});
      }
    out[b] = block_pieces(s.solids[b], lay.corners, star, tris, joint, o.piece_tolerance * s.thickness);
  }
  return out;
}

std::vector<gen::Block> abutments(const gen::ShellBlocks& s, const ShellPhysicsOptions& o, int* mitred_ends) {
  int mitred = 0;
  // the extrados/intrados corner of each pattern vertex
  std::map<int, std::pair<Eigen::Vector3d, Eigen::Vector3d>> corner;  // vertex -> (top, bottom)
  std::map<int, int> vertex_blocks;                                    // vertex -> blocks with that corner
  for (size_t b = 0; b < s.info.size(); ++b) {
    const auto& f = s.info[b].polygon;
    for (size_t k = 0; k < f.size(); ++k) {
      const int u = f[k];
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
  const gen::PatternEdges pattern = gen::pattern_edges(s);
  // The boundary of the pattern, oriented as in its blocks (the shell on the left): the next
  // and previous boundary vertex of each (none where the boundary touches itself at a vertex).
  std::map<int, int> next_v, prev_v;
  std::set<int> pinched;
  for (const auto& [e, bs] : pattern.all()) {
    if (bs.size() != 1) continue;
    const auto& f = s.info[size_t(bs[0])].polygon;
    int u = e[0], v = e[1];
    for (size_t k = 0; k < f.size(); ++k)
      if (f[k] == e[1] && f[(k + 1) % f.size()] == e[0]) std::swap(u, v);
    if (!next_v.emplace(u, v).second) pinched.insert(u);
    if (!prev_v.emplace(v, u).second) pinched.insert(v);
  }
  auto plan = [&](int v) { return Eigen::Vector2d(s.points(v, 0), s.points(v, 1)); };
  auto right = [](const Eigen::Vector2d& d) { return Eigen::Vector2d(d.y(), -d.x()); };
  for (const auto& [e, bs] : pattern.all()) {
    if (pattern.role(e[0], e[1]) != gen::EdgeRole::Abutment) continue;  // pattern_edges.h
    // orient (a, b) as in the block (counter-clockwise), outward = right of a -> b
    const auto& f = s.info[size_t(bs[0])].polygon;
    int a = e[0], bq = e[1];
    for (size_t k = 0; k < f.size(); ++k)
      if (f[k] == e[1] && f[(k + 1) % f.size()] == e[0]) std::swap(a, bq);
    const Eigen::Vector2d dir = (s.points.row(bq).head<2>() - s.points.row(a).head<2>()).normalized();
    const Eigen::Vector3d out_dir(dir.y(), -dir.x(), 0.0);
    double w = o.abutment_depth * s.thickness;
    // Mitre at a sharp reflex corner of the boundary: where the boundary turns right by more
    // than 90° at an end (a notch, a small hole), the face's end pushed straight outward would
    // reach into the block across the corner; there the outer end follows the bisector of the
    // exterior wedge instead, which the neighbouring face's abutment mirrors. Returns how far
    // (per unit depth) the outer end moves along the face towards its other end.
    auto mitre = [&](int end, const Eigen::Vector2d& along_in, bool at_start) {
      if (pinched.count(end)) return 0.0;
      const auto& nb = at_start ? prev_v : next_v;
      const auto it = nb.find(end);
      if (it == nb.end()) return 0.0;
      // the other boundary edge at `end`, in boundary order
      const Eigen::Vector2d other = at_start ? (plan(end) - plan(it->second)) : (plan(it->second) - plan(end));
      if (!(other.norm() > 0)) return 0.0;
      const Eigen::Vector2d d0 = at_start ? other.normalized() : dir, d1 = at_start ? dir : other.normalized();
      const double turn = d0.x() * d1.y() - d0.y() * d1.x(), cosine = d0.dot(d1);
      if (!(turn < 0 && cosine < 0)) return 0.0;  // not a right turn of more than 90°
      const Eigen::Vector2d n = right(dir), n_other = right(other.normalized());
      const Eigen::Vector2d m = n + n_other;
      if (m.norm() < 1e-12) return 1e12;  // a slit: no room at all
      const Eigen::Vector2d mh = m.normalized();
      ++mitred;
      return mh.dot(along_in) / mh.dot(n);
    };
    const double pull_a = mitre(a, dir, true), pull_b = mitre(bq, -dir, false);  // towards the other end
    const double length = (s.points.row(bq).head<2>() - s.points.row(a).head<2>()).norm() * (1.0 - 2 * trim);
    if (pull_a + pull_b > 0 && w * (pull_a + pull_b) > 0.9 * length) w = 0.9 * length / (pull_a + pull_b);
    gen::Block ab;
    ab.vertices.resize(8, 3);
    const Eigen::Vector3d ba = bot(a), bb = bot(bq), ta = top(a), tb = top(bq);
    // trimmed only at an end another block shares: where the face ends at a corner of its own
    // block (a corner block between two abutments), the support reaches the corner
    const double trim_a = vertex_blocks.at(a) > 1 ? trim : 0.0, trim_b = vertex_blocks.at(bq) > 1 ? trim : 0.0;
    ab.vertices.row(0) = (ba + trim_a * (bb - ba)).transpose(), ab.vertices.row(1) = (bb + trim_b * (ba - bb)).transpose();
    ab.vertices.row(2) = (tb + trim_b * (ta - tb)).transpose(), ab.vertices.row(3) = (ta + trim_a * (tb - ta)).transpose();
    const Eigen::Vector3d along(dir.x(), dir.y(), 0.0);
    for (int i = 0; i < 4; ++i) {
      const double pull = (i == 0 || i == 3) ? pull_a : -pull_b;  // rows 0, 3 at a; 1, 2 at b
      ab.vertices.row(4 + i) = ab.vertices.row(i) + w * (out_dir + pull * along).transpose();
    }
    // the end faces stay parallelograms (planar); with a mitre the outer, bottom and top faces
    // join edges moved by different offsets, so they are split into planar triangles
    if (pull_a == 0.0 && pull_b == 0.0)
      ab.faces = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    else
      ab.faces = {{0, 3, 2, 1}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4}, {1, 2, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4, 7}};
    if (gen::mass_properties(ab).volume < 0)
      for (auto& face : ab.faces) std::reverse(face.begin(), face.end());
    out.push_back(std::move(ab));
  }
  if (mitred_ends) *mitred_ends = mitred;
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
  // reversed about each face's first vertex: the same fan triangles turned over, so the volume
  // changes sign exactly (the top face, the intrados corners, need not be planar; reversing the
  // whole list fans from another vertex, and a folded intrados kept a negative volume)
  if (gen::mass_properties(f).volume < 0)
    for (auto& face : f.faces) std::reverse(face.begin() + 1, face.end());
  return f;
}

}  // namespace masonry::sim
