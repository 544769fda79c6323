// Physics data of generated shells (sim/shell_physics.h) built from gen::ShellBlocks' explicit
// layout. Oracles: the solids span exactly ±t/2 along the normals (so corner pairs are t apart),
// convex pieces partition the block (Σ piece volumes = block volume) using only block vertices,
// abutments are prisms of (1 − trim per shared end) × face length × t depth behind supported
// boundary faces,
// formwork slabs hang exactly under the intrados corners.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>

#include "generator/blocks/tessellation.h"
#include "generator/io/targets.h"
#include "sim/generated_assembly.h"
#include "sim/protocols.h"
#include "sim/shell_physics.h"

using namespace masonry;

namespace {

// Barrel vault over [-1.5, 1.5] x [-1, 1], the long edges supported, open ends.
const gen::ShellBlocks& barrel() {
  static const gen::ShellBlocks t = [] {
    gen::Domain d{{{-1.5, -1}, {1.5, -1}, {1.5, 1}, {-1.5, 1}}, {}};
    auto S = gen::make_expression_field("0.8*(1 - y^2) + 0.05");
    const std::vector<gen::SupportSpec> sup = {{gen::SupportSpec::Kind::Polyline, {{-1.5, -1}, {1.5, -1}}},
                                               {gen::SupportSpec::Kind::Polyline, {{-1.5, 1}, {1.5, 1}}}};
    gen::TessellationOptions o;
    o.count = 120;
    o.thickness = 0.06;
    o.domain_vertices = 4000;
    return gen::tessellate(d, *S, sup, o, "barrel");
  }();
  return t;
}

// Doubly curved cap on the unit square, supported all round: merged hexagons whose straight
// corners crease (the two joint planes of a long side differ) unless they are made flat
// (`straight_deg`, TessellationOptions::straight_corner_deg; 0: folded). `planar`: planar joints
// (the default) or the paper's extrusion along the normals (twisted side quads).
gen::ShellBlocks make_cap(bool planar, double straight_deg = gen::TessellationOptions{}.straight_corner_deg) {
  gen::Domain d{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}, {}};
  auto S = gen::make_expression_field("0.9*(1 - 0.5*x^2 - 0.3*y^2 - 0.2*x*y) + 0.05");
  std::vector<gen::SupportSpec> sup;
  const std::vector<Eigen::Vector2d> c = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  for (int i = 0; i < 4; ++i) sup.push_back({gen::SupportSpec::Kind::Polyline, {c[size_t(i)], c[size_t((i + 1) % 4)]}});
  gen::TessellationOptions o;
  o.count = 80;
  o.thickness = 0.08;
  o.domain_vertices = 3000;
  o.planar_joints = planar;
  o.straight_corner_deg = straight_deg;
  return gen::tessellate(d, *S, sup, o, "cap");
}
const gen::ShellBlocks& cap() {
  static const gen::ShellBlocks t = make_cap(true);
  return t;
}

// Winding number of closed, outward-oriented polygon mesh `b` about p (1 inside, 0 outside):
// the solid angles of its faces, fan-triangulated (van Oosterom–Strackee).
double winding(const gen::Block& b, const Eigen::Vector3d& p) {
  double w = 0;
  for (const auto& f : b.faces)
    for (size_t i = 1; i + 1 < f.size(); ++i) {
      const Eigen::Vector3d a = b.vertices.row(f[0]).transpose() - p, c = b.vertices.row(f[i]).transpose() - p,
                            d = b.vertices.row(f[i + 1]).transpose() - p;
      const double la = a.norm(), lc = c.norm(), ld = d.norm();
      w += 2 * std::atan2(a.dot(c.cross(d)), la * lc * ld + a.dot(c) * ld + a.dot(d) * lc + c.dot(d) * la);
    }
  return w / (4 * M_PI);
}

// Points of the convex hull of `rows` of `v` (random convex combinations of two or three of its
// vertices: on the hull's edges, diagonals and faces, where a hull bridging a crease reaches out)
// that lie inside block `nb` shrunk by `shrink` about its centroid.
int points_inside(const Eigen::MatrixX3d& v, const gen::Block& nb, double shrink, std::mt19937& rng, int samples) {
  gen::Block s = nb;
  const Eigen::RowVector3d c = nb.vertices.colwise().mean();
  for (Eigen::Index r = 0; r < s.vertices.rows(); ++r) s.vertices.row(r) = c + (1 - shrink) * (nb.vertices.row(r) - c);
  std::uniform_int_distribution<Eigen::Index> pick(0, v.rows() - 1);
  std::uniform_real_distribution<double> u(0, 1);
  int inside = 0;
  for (int k = 0; k < samples; ++k) {
    double a = u(rng), b = u(rng) * (1 - a);
    const Eigen::RowVector3d p = a * v.row(pick(rng)) + b * v.row(pick(rng)) + (1 - a - b) * v.row(pick(rng));
    if (winding(s, p.transpose()) > 0.5) ++inside;
  }
  return inside;
}

struct PieceOracle {
  int split = 0, shapes = 0, piece_hits = 0, hull_hits = 0, blocks_hull_overlaps = 0;
};

// Sampled points of every shape a block collides as (its pieces, or its own hull) tested
// against the neighbours' true solids, and each side face checked to lie whole in one shape.
PieceOracle piece_oracle(const gen::ShellBlocks& t, const char* name) {
  const auto pieces = sim::collision_pieces(t);
  std::map<std::pair<int, int>, std::vector<int>> edge_blocks;
  for (size_t b = 0; b < t.info.size(); ++b)
    for (size_t k = 0; k < t.info[b].polygon.size(); ++k) {
      const int u = t.info[b].polygon[k], w = t.info[b].polygon[(k + 1) % t.info[b].polygon.size()];
      edge_blocks[{std::min(u, w), std::max(u, w)}].push_back(int(b));
    }
  std::vector<std::set<int>> nbrs(t.info.size());
  for (const auto& [e, bs] : edge_blocks)
    if (bs.size() == 2) nbrs[size_t(bs[0])].insert(bs[1]), nbrs[size_t(bs[1])].insert(bs[0]);
  std::mt19937 rng(7);
  PieceOracle o;
  for (size_t b = 0; b < t.solids.size(); ++b) {
    std::vector<Eigen::MatrixX3d> shapes;
    for (const auto& p : pieces[b]) shapes.push_back(p.vertices);
    if (shapes.empty()) shapes.push_back(t.solids[b].vertices);
    else ++o.split;
    // and every side face (its four corners) is carried whole by one shape: no joint is split
    const auto& lay = t.layout[b];
    for (int i = 0; i < lay.corners; ++i) {
      const int j = (i + 1) % lay.corners;
      bool carried = false;
      for (const auto& v : shapes) {
        int found = 0;
        for (int r : {lay.extrados_corner(i), lay.extrados_corner(j), lay.intrados_corner(i), lay.intrados_corner(j)})
          for (Eigen::Index q = 0; q < v.rows(); ++q)
            if (v.row(q) == t.solids[b].vertices.row(r)) { ++found; break; }
        carried = carried || found == 4;
      }
      EXPECT_TRUE(carried) << name << " block " << b << " face " << i;
    }
    o.shapes += int(shapes.size());
    int own_hull = 0;
    for (int nb : nbrs[b]) {
      for (const auto& v : shapes) o.piece_hits += points_inside(v, t.solids[size_t(nb)], 1e-3, rng, 400);
      if (!pieces[b].empty()) own_hull += points_inside(t.solids[b].vertices, t.solids[size_t(nb)], 1e-3, rng, 400);
    }
    o.hull_hits += own_hull;
    o.blocks_hull_overlaps += own_hull > 0;
  }
  std::printf("%s: %zu blocks, %d split into %d shapes in all; sampled points inside a neighbour: shapes %d, whole hulls of the split blocks %d (%d blocks)\n",
              name, t.solids.size(), o.split, o.shapes, o.piece_hits, o.hull_hits, o.blocks_hull_overlaps);
  return o;
}

}  // namespace

// The convex shapes a block collides as must stay out of every neighbour: sampled points of
// each piece's hull are tested against the neighbours' true solids (winding number, shrunk by
// 1e-3 of their size) — an oracle that knows nothing of joint planes or radial cuts — and each
// side face must lie whole in one shape (a joint split between pieces would rock). On the cap
// with its straight corners left folded, control: the same samples of a split block's own hull
// do reach into a neighbour, so the oracle sees the overlap the pieces avoid. With the straight
// corners made flat (the default) the blocks' own hulls are used far more often, and stay out.
TEST(ShellPhysics, CollisionPiecesStayOutOfEveryNeighbour) {
  const gen::ShellBlocks folded = make_cap(true, 0.0);
  const PieceOracle f = piece_oracle(folded, "cap, straight corners folded");
  EXPECT_EQ(f.piece_hits, 0);
  ASSERT_GT(f.split, 0) << "the cap has creased blocks";
  EXPECT_GT(f.blocks_hull_overlaps, 0) << "the oracle sees a hull bridging a crease";
  const PieceOracle d = piece_oracle(cap(), "cap, straight corners flat");
  EXPECT_EQ(d.piece_hits, 0);
  EXPECT_GT(cap().metrics.straight_corners, 10);
  EXPECT_LT(d.split, f.split / 2);
  EXPECT_LT(d.shapes, f.shapes);
}

TEST(ShellLayout, FaceRolesPartitionEveryBlockAndCornersAreThicknessApart) {
  const auto& t = barrel();
  ASSERT_GT(t.solids.size(), 50u);
  ASSERT_EQ(t.layout.size(), t.solids.size());
  EXPECT_DOUBLE_EQ(t.thickness, 0.06);
  for (size_t b = 0; b < t.solids.size(); ++b) {
    const auto& lay = t.layout[b];
    const auto& blk = t.solids[b];
    EXPECT_EQ(lay.corners, int(t.info[b].polygon.size()));
    EXPECT_EQ(lay.side_faces.size(), size_t(2 * lay.corners)) << b;
    EXPECT_EQ(lay.extrados_faces.size() + lay.intrados_faces.size() + lay.side_faces.size(), blk.faces.size()) << b;
    for (int i = 0; i < lay.corners; ++i) {
      const int v = t.info[b].polygon[size_t(i)];
      const Eigen::Vector3d top = blk.vertices.row(lay.extrados_corner(i)), bot = blk.vertices.row(lay.intrados_corner(i));
      // on the joint axis, thickness t measured along the normal of S
      const Eigen::Vector3d axis = t.axes.row(v).transpose(), n = t.normals.row(v).transpose();
      EXPECT_NEAR((top - bot).dot(n), t.thickness, 1e-12) << b;
      EXPECT_NEAR((top - bot).cross(axis).norm(), 0.0, 1e-12) << b;
      const Eigen::Vector3d mid = 0.5 * (top + bot);
      EXPECT_NEAR((mid - t.points.row(v).transpose()).norm(), 0.0, 1e-12) << "corners straddle S";
      EXPECT_GT((top - bot).dot(t.normals.row(v).transpose()), 0.0) << "extrados on the outside";
    }
    // extrados faces use only extrados rows (corners or centre), intrados faces only intrados rows
    for (int f : lay.extrados_faces)
      for (int r : blk.faces[size_t(f)]) EXPECT_TRUE(r < lay.corners || r == lay.extrados_centre) << b;
    for (int f : lay.intrados_faces)
      for (int r : blk.faces[size_t(f)]) EXPECT_TRUE((r >= lay.corners && r < 2 * lay.corners) || r == lay.intrados_centre) << b;
  }
}

TEST(ShellPhysics, CollisionPiecesPartitionTheBlockFromItsOwnVertices) {
  const auto& t = barrel();
  const auto pieces = sim::collision_pieces(t);
  ASSERT_EQ(pieces.size(), t.solids.size());
  int split = 0;
  for (size_t b = 0; b < t.solids.size(); ++b) {
    if (pieces[b].empty()) continue;
    ++split;
    double vol = 0;
    for (const auto& p : pieces[b]) {
      vol += std::abs(gen::mass_properties(p).volume);
      for (Eigen::Index v = 0; v < p.vertices.rows(); ++v) {
        double dmin = INFINITY;
        for (Eigen::Index w = 0; w < t.solids[b].vertices.rows(); ++w)
          dmin = std::min(dmin, (p.vertices.row(v) - t.solids[b].vertices.row(w)).norm());
        ASSERT_EQ(dmin, 0.0) << "block " << b;
      }
    }
    // twisted side quads are triangulated on another diagonal in a piece: a small difference
    EXPECT_NEAR(vol / t.info[b].mass.volume, 1.0, 2e-3) << "block " << b;
  }
  std::printf("barrel: %zu blocks, %d collide as several convex pieces\n", t.solids.size(), split);
}

TEST(ShellPhysics, AbutmentsSitBehindEverySupportedBoundaryFace) {
  const auto& t = barrel();
  // supported boundary pattern edges, counted independently from the polygons
  std::map<std::pair<int, int>, int> count;
  for (const auto& inf : t.info)
    for (size_t k = 0; k < inf.polygon.size(); ++k) {
      const int u = inf.polygon[k], v = inf.polygon[(k + 1) % inf.polygon.size()];
      count[{std::min(u, v), std::max(u, v)}]++;
    }
  std::map<int, int> corner_of;  // pattern vertex -> blocks with that corner
  for (const auto& inf : t.info)
    for (int v : inf.polygon) corner_of[v]++;
  int expected = 0, untrimmed_ends = 0;
  double expected_volume = 0;
  for (const auto& [e, n] : count)
    if (n == 1 && t.point_supported[size_t(e.first)] && t.point_supported[size_t(e.second)]) {
      ++expected;
      // face ≈ a planar quad of length |e| (plan, on y = ±1 the normals are in the x-z... plane)
      // and height t; the prism is t deep and short by 10 % of it at each end another block
      // shares (not at a corner of its own block: the barrel's four corners)
      const double len = (t.points.row(e.first) - t.points.row(e.second)).norm();
      const int shared = (corner_of[e.first] > 1) + (corner_of[e.second] > 1);
      untrimmed_ends += 2 - shared;
      expected_volume += (1 - 0.1 * shared) * len * t.thickness * t.thickness;
    }
  EXPECT_GE(untrimmed_ends, 4) << "the corner blocks' faces reach their corners";
  sim::ShellPhysicsOptions o;
  const auto ab = sim::abutments(t, o);
  ASSERT_EQ(int(ab.size()), expected);
  ASSERT_GT(expected, 10);
  double vol = 0;
  for (const auto& a : ab) {
    const double v = gen::mass_properties(a).volume;
    EXPECT_GT(v, 0.0) << "outward faces";
    vol += v;
  }
  // the supported faces stand on y = ±1 with normals tilted from vertical: the prism's section is
  // the face's plan-normal projection, so the volume is at most the upright estimate
  EXPECT_LE(vol, expected_volume * (1 + 1e-9));
  EXPECT_GT(vol, 0.3 * expected_volume);
  // where the face ends: an abutment corner sits on the block's extrados and intrados corners at
  // its own-corner ends (the support reaches the corner) and on none at ends shared with another
  // block (trimmed back from the neighbour)
  auto touches = [&](const Eigen::Vector3d& p) {
    for (const auto& a : ab)
      for (Eigen::Index v = 0; v < a.vertices.rows(); ++v)
        if ((a.vertices.row(v).transpose() - p).norm() < 1e-12) return true;
    return false;
  };
  int reached = 0, kept_back = 0;
  for (size_t b = 0; b < t.info.size(); ++b) {
    const auto& f = t.info[b].polygon;
    for (size_t k = 0; k < f.size(); ++k) {
      const int v = f[k], next = f[(k + 1) % f.size()], prev = f[(k + f.size() - 1) % f.size()];
      auto supported_face = [&](int w) {
        return count[{std::min(v, w), std::max(v, w)}] == 1 && t.point_supported[size_t(v)] && t.point_supported[size_t(w)];
      };
      if (!supported_face(next) && !supported_face(prev)) continue;
      const Eigen::Vector3d top = t.solids[b].vertices.row(t.layout[b].extrados_corner(int(k))).transpose();
      const Eigen::Vector3d bot = t.solids[b].vertices.row(t.layout[b].intrados_corner(int(k))).transpose();
      if (corner_of[v] == 1) {
        EXPECT_TRUE(touches(top) && touches(bot)) << "block " << b << " corner " << v;
        ++reached;
      } else {
        EXPECT_FALSE(touches(top) || touches(bot)) << "block " << b << " shared end " << v;
        ++kept_back;
      }
    }
  }
  EXPECT_GE(reached, 4);
  EXPECT_GT(kept_back, 10);
  // every abutment lies outside the domain (|y| >= 1 - tolerance)
  for (const auto& a : ab)
    for (Eigen::Index v = 0; v < a.vertices.rows(); ++v) EXPECT_GT(std::abs(a.vertices(v, 1)), 1.0 - 0.05);
}

// A notch with a sharp reflex corner: two flat blocks around a 39° wedge cut into the shell at
// vertex R, both notch faces supported. A face's abutment pushed straight outward (the plain
// extrusion, built here as the control) reaches across the wedge into the other block; the
// mitred abutments stay out of both blocks — checked by sampling each abutment's hull against
// the blocks' plan polygons (flat blocks: vertical prisms), an oracle that knows nothing of
// mitres — and still carry the supported faces.
TEST(ShellPhysics, AbutmentsAtASharpReflexCornerStayOutOfTheBlockAcross) {
  gen::ShellBlocks s;
  const double t = 0.3;
  s.thickness = t;
  // R, P, Q: the notch (R its tip, P and Q on the right edge); U, V, W, X, Y: the rest
  const std::vector<Eigen::Vector2d> plan = {{0, 0}, {1, 0.35}, {1, -0.35}, {1, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {1, -1}};
  enum { R, P, Q, U, V, W, X, Y };
  s.points.resize(8, 3);
  for (int i = 0; i < 8; ++i) s.points.row(i) << plan[size_t(i)].x(), plan[size_t(i)].y(), 0.0;
  s.normals = Eigen::MatrixX3d::Zero(8, 3);
  s.normals.col(2).setOnes();
  s.axes = s.normals;
  s.point_supported = {1, 1, 1, 0, 0, 0, 0, 0};
  const std::vector<std::vector<int>> polys = {{R, P, U, V, W}, {Q, R, W, X, Y}};  // counter-clockwise
  for (size_t b = 0; b < polys.size(); ++b) {
    gen::BlockInfo inf;
    inf.id = int(b);
    inf.polygon = polys[b];
    s.info.push_back(inf);
    const int k = int(polys[b].size());
    gen::ShellBlockLayout lay;
    lay.corners = k;
    s.layout.push_back(lay);
    gen::Block blk;
    blk.vertices.resize(2 * k, 3);
    for (int i = 0; i < k; ++i) {
      blk.vertices.row(i) = s.points.row(polys[b][size_t(i)]) + Eigen::RowVector3d(0, 0, 0.5 * t);
      blk.vertices.row(k + i) = s.points.row(polys[b][size_t(i)]) - Eigen::RowVector3d(0, 0, 0.5 * t);
    }
    s.solids.push_back(blk);
  }
  // sampled points of a convex hull (its vertices' random convex combinations, pulled 1e-3
  // towards the centre) strictly inside a block: in its plan polygon and within ± t/2
  std::mt19937 rng(3);
  auto hits = [&](const Eigen::MatrixX3d& hull) {
    const Eigen::RowVector3d c = hull.colwise().mean();
    int n = 0;
    for (int sample = 0; sample < 4000; ++sample) {
      Eigen::VectorXd wgt(hull.rows());
      for (Eigen::Index i = 0; i < wgt.size(); ++i) wgt[i] = -std::log(std::uniform_real_distribution<double>(1e-12, 1.0)(rng));
      wgt /= wgt.sum();
      const Eigen::RowVector3d x = c + (1 - 1e-3) * (wgt.transpose() * hull - c);
      if (std::abs(x.z()) >= 0.5 * t) continue;
      for (const auto& poly : polys) {
        bool inside = true;
        for (size_t i = 0; i < poly.size() && inside; ++i) {
          const Eigen::Vector2d a = plan[size_t(poly[i])], b = plan[size_t(poly[(i + 1) % poly.size()])];
          inside = (b - a).x() * (x.y() - a.y()) - (b - a).y() * (x.x() - a.x()) > 1e-9;
        }
        n += inside;
      }
    }
    return n;
  };
  // control: the notch faces extruded straight outward by t reach into the block across
  int control = 0;
  for (const auto& [a, b] : {std::pair<int, int>{R, P}, {Q, R}}) {
    const Eigen::Vector2d d = (plan[size_t(b)] - plan[size_t(a)]).normalized(), n(d.y(), -d.x());
    Eigen::MatrixX3d hull(8, 3);
    int r = 0;
    for (int end : {a, b})
      for (double z : {-0.5 * t, 0.5 * t})
        for (double depth : {0.0, t}) hull.row(r++) << plan[size_t(end)].x() + depth * n.x(), plan[size_t(end)].y() + depth * n.y(), z;
    control += hits(hull);
  }
  EXPECT_GT(control, 100) << "the plain extrusion overlaps the block across the notch";
  int mitred = 0;
  const auto ab = sim::abutments(s, {}, &mitred);
  ASSERT_EQ(ab.size(), 2u);
  EXPECT_EQ(mitred, 2) << "both faces' ends at R";
  for (const auto& a : ab) {
    EXPECT_EQ(hits(a.vertices), 0);
    EXPECT_GT(gen::mass_properties(a).volume, 0.0);
    // still the face's support: the corners at P or Q (not shared) sit on the block's corners
    int on_corner = 0;
    for (Eigen::Index v = 0; v < a.vertices.rows(); ++v)
      for (int c : {P, Q})
        on_corner += std::abs(a.vertices(v, 0) - plan[size_t(c)].x()) < 1e-12 && std::abs(a.vertices(v, 1) - plan[size_t(c)].y()) < 1e-12;
    EXPECT_EQ(on_corner, 2) << "extrados and intrados corner of the face's free end";
    // every face planar
    for (const auto& f : a.faces) {
      const Eigen::Vector3d nrm = gen::newell_normal(a.vertices, f).normalized();
      for (int v : f) EXPECT_NEAR(nrm.dot((a.vertices.row(v) - a.vertices.row(f[0])).transpose()), 0.0, 1e-12);
    }
  }
}

TEST(ShellPhysics, FormworkSlabHangsUnderTheIntrados) {
  const auto& t = barrel();
  const double depth = 0.1;
  for (size_t b = 0; b < t.solids.size(); b += 7) {
    const gen::Block f = sim::formwork_slab(t, int(b), depth);
    const auto& lay = t.layout[b];
    ASSERT_EQ(f.vertices.rows(), 2 * lay.corners);
    for (int i = 0; i < lay.corners; ++i) {
      EXPECT_EQ((f.vertices.row(i) - t.solids[b].vertices.row(lay.intrados_corner(i))).norm(), 0.0);
      EXPECT_NEAR(f.vertices(i, 2) - f.vertices(lay.corners + i, 2), depth, 1e-12);
    }
    EXPECT_GT(gen::mass_properties(f).volume, 0.0);
  }
}

// A folded intrados (corner heights 0, 1, 0, 1 round a unit square, so its two fan triangulations
// make a valley and a ridge) under a thin slab: listed as built, the top fans about corner 0 and
// the bottom about corner 3, and the volume, depth × area plus the valley minus the ridge, is
// negative. Turning every face over about its first vertex keeps each fan and flips the sign
// exactly; reversing the whole lists (as before c21c21c) fans from other corners and stays
// negative. Independent truth: the divergence theorem on the slab's own triangles (the volume
// of a closed outward mesh is positive) and the hand value 1/3 − depth.
TEST(ShellPhysics, FormworkSlabUnderAFoldedIntradosIsTurnedOverExactly) {
  gen::ShellBlocks s;
  gen::ShellBlockLayout lay;
  lay.corners = 4;
  gen::Block solid;
  solid.vertices.resize(8, 3);
  const double z[4] = {0, 1, 0, 1};
  const double xy[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (int i = 0; i < 4; ++i) {
    solid.vertices.row(i) << xy[i][0], xy[i][1], z[i] + 0.1;  // extrados, unused by the slab
    solid.vertices.row(4 + i) << xy[i][0], xy[i][1], z[i];
  }
  s.solids = {solid};
  s.layout = {lay};
  const double depth = 0.01;
  const gen::Block f = sim::formwork_slab(s, 0, depth);
  // top fanned about corner 0 (valley along 0-2, mean height 1/3), bottom about corner 3 (ridge
  // along 1-3 at depth below, mean height 2/3 - depth): the turned-over slab has 1/3 - depth
  EXPECT_NEAR(gen::mass_properties(f).volume, 1.0 / 3.0 - depth, 1e-12);
  for (int i = 0; i < 4; ++i) EXPECT_EQ((f.vertices.row(i) - solid.vertices.row(4 + i)).norm(), 0.0);
}

// Clean start (issue 18): blocks placed on their abutments with gravity off must not move — any
// motion is the collision shapes pushing each other apart. A doubly curved cap twists the paper's
// side quads (normals along an edge turn about it); with planar joints the hulls meet on shared
// planes. Goal of the issue: below 0.01 mm after the first step. The formwork slabs (vertical
// prisms under the intrados corners) still overlap the blocks by up to ~1 mm; the quasi-static
// release that generated shells use removes them before the first step.
TEST(ShellPhysics, PlanarJointsGiveACleanStart) {
  const gen::ShellBlocks& planar = cap();
  const gen::ShellBlocks twisted = make_cap(false);
  EXPECT_LT(planar.metrics.joint_twist_max, 1e-9);
  EXPECT_GT(twisted.metrics.joint_twist_max, 1e-3);
  sim::SimSettings s = sim::preset("screening");
  s.quasi_static_release = true;  // as `masonry run` simulates generated shells
  sim::GeneratedAssemblyOptions go;
  const double push_planar = sim::startup_push(sim::assembly_from_tessellation(planar, go).assembly, s, 1);
  const double push_twisted = sim::startup_push(sim::assembly_from_tessellation(twisted, go).assembly, s, 1);
  s.quasi_static_release = false;
  const double push_formwork = sim::startup_push(sim::assembly_from_tessellation(planar, go).assembly, s, 1);
  std::printf("start-up push after one step: planar joints %.3g mm, twisted (paper) %.3g mm; on the formwork %.3g mm\n",
              push_planar * 1e3, push_twisted * 1e3, push_formwork * 1e3);
  EXPECT_LT(push_planar, 1e-5);
  EXPECT_GT(push_twisted, 10 * push_planar);
}
