// sim/assemblies.h: the validation assemblies' geometry (no simulation). Oracles: closed-form
// polygon areas (a voussoir is the extrados fan m · ½ Re² sin(Δ/m) minus the intrados triangle
// ½ Ri² sin Δ; the ring tends to the half annulus π R t), radial joints (every vertex of a joint
// face at the joint's polar angle), the half-voussoir stagger of alternate barrel rings, the
// plane z = x tan θ of the incline, and the harmonic stack: H_n by hand and the balance law of
// the critical stack (the centroid of the top k blocks over the right edge of block k + 1).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "generator/core/block.h"
#include "generator/core/errors.h"
#include "sim/assemblies.h"

namespace masonry::sim {
namespace {

double polar_angle(const Eigen::Vector3d& p) { return std::atan2(p.z(), p.x()); }
double radius_xz(const Eigen::Vector3d& p) { return std::hypot(p.x(), p.z()); }

// Exact (x, z) area of a voussoir spanning Δ with m extrados samples and a chord intrados.
double voussoir_area(double ri, double re, double delta, int m) {
  return 0.5 * re * re * m * std::sin(delta / m) - 0.5 * ri * ri * std::sin(delta);
}

struct Joint {
  double angle;
  double r_min, r_max;
  std::set<std::pair<long long, long long>> xz;  // rounded (x, z) of its vertices
};

// Faces of `b` whose vertices all share one polar angle in the (x, z) plane: radial joints.
std::vector<Joint> radial_faces(const gen::Block& b) {
  std::vector<Joint> out;
  for (const auto& f : b.faces) {
    const Eigen::Vector3d p0 = b.vertices.row(f[0]).transpose();
    const double a = polar_angle(p0);
    bool radial = true;
    Joint j{a, 1e300, -1e300, {}};
    for (int v : f) {
      const Eigen::Vector3d p = b.vertices.row(v).transpose();
      // same polar angle: p is a positive multiple of (cos a, ·, sin a)
      const double cross = p.x() * std::sin(a) - p.z() * std::cos(a);
      radial = radial && std::abs(cross) < 1e-12 && p.x() * std::cos(a) + p.z() * std::sin(a) > 0;
      j.r_min = std::min(j.r_min, radius_xz(p));
      j.r_max = std::max(j.r_max, radius_xz(p));
      j.xz.emplace(std::llround(p.x() * 1e9), std::llround(p.z() * 1e9));
    }
    if (radial) out.push_back(j);
  }
  std::sort(out.begin(), out.end(), [](const Joint& l, const Joint& r) { return l.angle < r.angle; });
  return out;
}

Eigen::Vector2d y_range(const gen::Block& b) { return {b.vertices.col(1).minCoeff(), b.vertices.col(1).maxCoeff()}; }

}  // namespace

// ---- voussoir arch -------------------------------------------------------------------------

TEST(ArchGeometry, VoussoirVolumesAreTheExactPolygonAreas) {
  for (const auto& [n, m] : std::vector<std::pair<int, int>>{{20, 4}, {7, 1}, {12, 9}}) {
    ArchParams p;
    p.blocks = n;
    p.extrados_samples = m;
    p.radius = 1.3;
    p.thickness = 0.2;
    p.depth = 0.4;
    const Assembly a = make_arch(p);
    ASSERT_EQ(a.blocks.size(), size_t(n));
    const double ri = p.radius - p.thickness / 2, re = p.radius + p.thickness / 2;
    const double one = voussoir_area(ri, re, M_PI / n, m) * p.depth;
    double total = 0;
    for (const auto& b : a.blocks) {
      const gen::MassProperties mp = gen::mass_properties(b);
      EXPECT_NEAR(mp.volume, one, 1e-12 * one) << n << "/" << m;
      EXPECT_NEAR(mp.centroid.y(), p.depth / 2, 1e-12);
      total += mp.volume;
    }
    EXPECT_NEAR(total, n * one, 1e-11 * total);
  }
}

TEST(ArchGeometry, FinelySampledRingHasTheHalfAnnulusVolume) {
  // extrados sampled finely: the ring is π R t depth plus the intrados chord slivers
  // n · ½ Ri² (Δ - sin Δ), less the extrados chord error, below n m ½ Re² δ³/6 (δ - sin δ ≤ δ³/6)
  ArchParams p;  // 20 voussoirs, R = 1, t = 0.15, depth 0.5
  p.extrados_samples = 256;
  const Assembly a = make_arch(p);
  double v = 0;
  for (const auto& b : a.blocks) v += gen::mass_properties(b).volume;
  const double R = p.radius, t = p.thickness, ri = R - t / 2, re = R + t / 2, D = M_PI / p.blocks, d = D / 256;
  const double annulus = M_PI * R * t * p.depth;
  const double sliver = p.blocks * 0.5 * ri * ri * (D - std::sin(D)) * p.depth;
  const double extrados_bound = p.blocks * 256 * 0.5 * re * re * d * d * d / 6 * p.depth;
  EXPECT_LT(v, annulus + sliver);  // the extrados polygon is inside its arc
  EXPECT_GT(v, annulus + sliver - extrados_bound);
  EXPECT_LT(extrados_bound, 1e-5 * annulus);
  // many voussoirs: the slivers vanish too, V → π R t depth
  p.blocks = 400;
  p.extrados_samples = 8;
  const Assembly fine = make_arch(p);
  double vf = 0;
  for (const auto& b : fine.blocks) vf += gen::mass_properties(b).volume;
  EXPECT_NEAR(vf, annulus, 1e-4 * annulus);
}

TEST(ArchGeometry, JointsAreRadialAndSharedByNeighbours) {
  ArchParams p;
  p.blocks = 9;
  p.extrados_samples = 3;
  const Assembly a = make_arch(p);
  const double ri = p.radius - p.thickness / 2, re = p.radius + p.thickness / 2;
  std::vector<Joint> prev;
  for (int k = 0; k < p.blocks; ++k) {
    const std::vector<Joint> j = radial_faces(a.blocks[k]);
    ASSERT_EQ(j.size(), 2u) << "voussoir " << k;
    EXPECT_NEAR(j[0].angle, M_PI * k / p.blocks, 1e-12) << k;
    EXPECT_NEAR(j[1].angle, M_PI * (k + 1) / p.blocks, 1e-12) << k;
    for (const auto& jj : j) {  // the joint spans the full thickness
      EXPECT_NEAR(jj.r_min, ri, 1e-12);
      EXPECT_NEAR(jj.r_max, re, 1e-12);
    }
    if (k > 0) {
      EXPECT_EQ(prev[1].xz, j[0].xz) << "joint " << k << " not shared";
    }
    prev = j;
  }
  // springings on the ground: the first and last joints lie in z = 0, the top of the support
  for (int k : {0, p.blocks - 1})
    for (Eigen::Index v = 0; v < a.blocks[k].vertices.rows(); ++v) EXPECT_GE(a.blocks[k].vertices(v, 2), -1e-12);
  ASSERT_EQ(a.supports.size(), 1u);
  EXPECT_NEAR(a.supports[0].vertices.col(2).maxCoeff(), 0.0, 1e-15);
  // one formwork wedge per voussoir, struck radially inward at mid-angle
  ASSERT_EQ(a.formwork.size(), a.blocks.size());
  ASSERT_EQ(a.formwork_directions.size(), a.blocks.size());
  for (int k = 0; k < p.blocks; ++k) {
    const double am = M_PI * (k + 0.5) / p.blocks;
    EXPECT_LT((a.formwork_directions[k] - Eigen::Vector3d(-std::cos(am), 0, -std::sin(am))).norm(), 1e-12);
    for (Eigen::Index v = 0; v < a.formwork[k].vertices.rows(); ++v)
      EXPECT_LE(radius_xz(a.formwork[k].vertices.row(v).transpose()), ri + 1e-12);  // under the intrados
  }
}

TEST(ArchGeometry, InvalidParametersAreRejected) {
  ArchParams p;
  p.thickness = 2 * p.radius;
  EXPECT_THROW(make_arch(p), InvalidInput);
  p = ArchParams{};
  p.blocks = 1;
  EXPECT_THROW(make_arch(p), InvalidInput);
}

// ---- barrel vault ----------------------------------------------------------------------------

TEST(BarrelGeometry, AlternateRingsAreStaggeredByHalfAVoussoir) {
  BarrelParams p;  // 12 voussoirs per ring, 4 rings
  const Assembly a = make_barrel(p);
  const double ri = p.radius - p.thickness / 2, re = p.radius + p.thickness / 2;
  std::map<int, std::vector<const gen::Block*>> rings;
  for (const auto& b : a.blocks) {
    const Eigen::Vector2d y = y_range(b);
    const int r = static_cast<int>(std::lround(y[0] / p.ring_depth));
    EXPECT_NEAR(y[0], r * p.ring_depth, 1e-12);
    EXPECT_NEAR(y[1], (r + 1) * p.ring_depth, 1e-12);
    rings[r].push_back(&b);
  }
  ASSERT_EQ(rings.size(), size_t(p.rings));
  const double D = M_PI / p.blocks;
  for (const auto& [r, blocks] : rings) {
    // even rings: n whole voussoirs; odd rings: n - 1 whole ones and two halves at the springings
    ASSERT_EQ(blocks.size(), size_t(r % 2 ? p.blocks + 1 : p.blocks)) << "ring " << r;
    std::set<long long> joints;  // interior joint angles, in units of Δ/2
    double volume = 0, expected = 0;
    for (const gen::Block* b : blocks) {
      const std::vector<Joint> j = radial_faces(*b);
      ASSERT_EQ(j.size(), 2u);
      const double span = j[1].angle - j[0].angle;
      for (const auto& jj : j) {
        const double half_units = jj.angle / (D / 2);
        EXPECT_NEAR(half_units, std::round(half_units), 1e-9);
        const long long u = std::llround(half_units);
        if (u > 0 && u < 2 * p.blocks) joints.insert(u);
      }
      volume += gen::mass_properties(*b).volume;
      expected += voussoir_area(ri, re, span, 3) * p.ring_depth;
    }
    EXPECT_NEAR(volume, expected, 1e-12 * expected) << r;
    // joint k Δ on even rings (even half-units), (k + ½) Δ on odd rings (odd half-units)
    ASSERT_EQ(joints.size(), size_t(r % 2 ? p.blocks : p.blocks - 1)) << r;
    for (long long u : joints) EXPECT_EQ(u % 2, r % 2 ? 1 : 0) << "ring " << r << " joint at " << u << " Δ/2";
  }
}

// ---- block on an incline ------------------------------------------------------------------

TEST(InclineGeometry, BlockSitsOnThePlaneAtTheGivenAngle) {
  for (double deg : {0.0, 20.0, 35.0}) {
    InclineParams p;
    p.angle_deg = deg;
    p.width = 0.3;
    p.height = 0.2;
    p.depth = 0.25;
    const Assembly a = make_incline(p, 0.6);
    ASSERT_EQ(a.blocks.size(), 1u);
    ASSERT_EQ(a.supports.size(), 1u);
    const double th = deg * M_PI / 180;
    const Eigen::Vector3d n(-std::sin(th), 0, std::cos(th)), t(std::cos(th), 0, std::sin(th));
    // support: everything on or below the plane n · p = 0, its top face in it, which is z = x tan θ
    int on_plane = 0;
    const gen::Block& s = a.supports[0];
    for (Eigen::Index v = 0; v < s.vertices.rows(); ++v) {
      const Eigen::Vector3d q = s.vertices.row(v).transpose();
      EXPECT_LE(n.dot(q), 1e-12);
      if (std::abs(n.dot(q)) < 1e-12) {
        ++on_plane;
        EXPECT_NEAR(q.z(), q.x() * std::tan(th), 1e-12);
      }
    }
    EXPECT_EQ(on_plane, 4) << deg;
    // block: four vertices on the plane, four at height h above it, width b along the slope
    const gen::Block& b = a.blocks[0];
    int base = 0, top = 0;
    double tmin = 1e300, tmax = -1e300;
    for (Eigen::Index v = 0; v < b.vertices.rows(); ++v) {
      const Eigen::Vector3d q = b.vertices.row(v).transpose();
      const double h = n.dot(q);
      if (std::abs(h) < 1e-12) ++base;
      if (std::abs(h - p.height) < 1e-12) ++top;
      tmin = std::min(tmin, t.dot(q)), tmax = std::max(tmax, t.dot(q));
    }
    EXPECT_EQ(base, 4) << deg;
    EXPECT_EQ(top, 4) << deg;
    EXPECT_NEAR(tmax - tmin, p.width, 1e-12);
    const gen::MassProperties mp = gen::mass_properties(b);
    EXPECT_NEAR(mp.volume, p.width * p.height * p.depth, 1e-14);
    EXPECT_NEAR(n.dot(mp.centroid), p.height / 2, 1e-12);
    EXPECT_NEAR(t.dot(mp.centroid), 0.0, 1e-12);
    // the block's footprint lies within the support's top face (along the slope and in depth)
    double smin = 1e300, smax = -1e300;
    for (Eigen::Index v = 0; v < s.vertices.rows(); ++v)
      smin = std::min(smin, t.dot(s.vertices.row(v).transpose())), smax = std::max(smax, t.dot(s.vertices.row(v).transpose()));
    EXPECT_LT(smin, tmin);
    EXPECT_GT(smax, tmax);
    EXPECT_LE(s.vertices.col(1).minCoeff(), b.vertices.col(1).minCoeff());
    EXPECT_GE(s.vertices.col(1).maxCoeff(), b.vertices.col(1).maxCoeff());
    EXPECT_EQ(a.friction, 0.6);
  }
}

// ---- harmonic stack -------------------------------------------------------------------------

TEST(StackGeometry, HarmonicNumbersByHand) {
  EXPECT_EQ(harmonic(0), 0.0);
  EXPECT_DOUBLE_EQ(harmonic(1), 1.0);
  EXPECT_DOUBLE_EQ(harmonic(2), 3.0 / 2.0);
  EXPECT_DOUBLE_EQ(harmonic(3), 11.0 / 6.0);
  EXPECT_DOUBLE_EQ(harmonic(4), 25.0 / 12.0);
  EXPECT_DOUBLE_EQ(harmonic(5), 137.0 / 60.0);
  EXPECT_DOUBLE_EQ(harmonic(10), 7381.0 / 2520.0);
}

namespace {
std::vector<gen::Block> top_down(const Assembly& a) {
  std::vector<gen::Block> b = a.blocks;
  std::sort(b.begin(), b.end(), [](const gen::Block& l, const gen::Block& r) {
    return l.vertices.col(2).minCoeff() > r.vertices.col(2).minCoeff();
  });
  return b;
}
}  // namespace

TEST(StackGeometry, OverhangIsHalfLengthTimesHarmonicTimesFraction) {
  StackParams p;  // 4 blocks, L = 1, fraction 0.97
  const Assembly a = make_stack(p);
  ASSERT_EQ(a.blocks.size(), 4u);
  ASSERT_EQ(a.supports.size(), 1u);
  const double edge = a.supports[0].vertices.col(0).maxCoeff();
  EXPECT_EQ(edge, 0.0);  // the table's edge
  const std::vector<gen::Block> s = top_down(a);
  EXPECT_NEAR(s[0].vertices.col(0).maxCoeff() - edge, 0.5 * (25.0 / 12.0) * 0.97, 1e-12);
  // blocks L long, stacked flush: block k's bottom is block k+1's top, the bottom one on the table
  for (size_t k = 0; k < s.size(); ++k) {
    EXPECT_NEAR(s[k].vertices.col(0).maxCoeff() - s[k].vertices.col(0).minCoeff(), p.length, 1e-12);
    EXPECT_NEAR(s[k].vertices.col(2).maxCoeff() - s[k].vertices.col(2).minCoeff(), p.height, 1e-12);
    const double below = k + 1 < s.size() ? s[k + 1].vertices.col(2).maxCoeff() : a.supports[0].vertices.col(2).maxCoeff();
    EXPECT_NEAR(s[k].vertices.col(2).minCoeff(), below, 1e-12);
  }
  // other sizes: n = 7, L = 0.6, fraction 0.5
  p.blocks = 7, p.length = 0.6, p.overhang_fraction = 0.5;
  const std::vector<gen::Block> s7 = top_down(make_stack(p));
  EXPECT_NEAR(s7[0].vertices.col(0).maxCoeff(), 0.3 * (363.0 / 140.0) * 0.5, 1e-12);  // H_7 = 363/140
}

TEST(StackGeometry, CriticalStackBalancesOnEveryEdge) {
  // fraction 1: the centroid of the top k blocks is exactly over the right edge of block k + 1,
  // and that of the whole stack over the table's edge (statics of the harmonic stack)
  StackParams p;
  p.blocks = 6;
  p.overhang_fraction = 1.0;
  const Assembly a = make_stack(p);
  const std::vector<gen::Block> s = top_down(a);
  double mx = 0, m = 0;
  for (size_t k = 0; k < s.size(); ++k) {
    const gen::MassProperties mp = gen::mass_properties(s[k]);
    mx += mp.volume * mp.centroid.x();
    m += mp.volume;
    const double support_edge = k + 1 < s.size() ? s[k + 1].vertices.col(0).maxCoeff() : a.supports[0].vertices.col(0).maxCoeff();
    EXPECT_NEAR(mx / m, support_edge, 1e-12) << "top " << k + 1 << " blocks";
  }
  // fraction < 1: every partial centroid is strictly inside the block (or table) below
  p.overhang_fraction = 0.9;
  const Assembly b = make_stack(p);
  const std::vector<gen::Block> t = top_down(b);
  mx = m = 0;
  for (size_t k = 0; k < t.size(); ++k) {
    const gen::MassProperties mp = gen::mass_properties(t[k]);
    mx += mp.volume * mp.centroid.x();
    m += mp.volume;
    const double support_edge = k + 1 < t.size() ? t[k + 1].vertices.col(0).maxCoeff() : 0.0;
    EXPECT_LT(mx / m, support_edge - 1e-6) << k;
  }
}

}  // namespace masonry::sim
