#include "sim/assemblies.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include "generator/core/errors.h"

namespace masonry::sim {
namespace {

using V2 = Eigen::Vector2d;

V2 polar(double r, double a) { return {r * std::cos(a), r * std::sin(a)}; }

// Voussoirs between consecutive joint angles of one ring, with their formwork wedges.
void add_ring(Assembly& as, const std::vector<double>& joints, double R, double t, double y0, double y1,
              int samples) {
  const double ri = R - t / 2, re = R + t / 2, drop = 0.5 * t;
  for (size_t k = 0; k + 1 < joints.size(); ++k) {
    const double a0 = joints[k], a1 = joints[k + 1];
    std::vector<V2> poly = {polar(ri, a0), polar(re, a0)};
    for (int s = 1; s < samples; ++s) poly.push_back(polar(re, a0 + (a1 - a0) * s / samples));
    poly.push_back(polar(re, a1));
    poly.push_back(polar(ri, a1));
    as.blocks.push_back(gen::prism_xz(poly, y0, y1));
    as.formwork.push_back(gen::prism_xz({polar(ri - drop, a0), polar(ri, a0), polar(ri, a1), polar(ri - drop, a1)}, y0, y1));
    const double am = 0.5 * (a0 + a1);
    as.formwork_directions.emplace_back(-std::cos(am), 0.0, -std::sin(am));
  }
}

gen::Block ground(double half_x, double y0, double y1, double thickness) {
  return gen::box_block({-half_x, y0, -thickness}, {half_x, y1, 0.0});
}

Assembly empty_assembly(const char* name, double friction, double density, double length, double span) {
  Assembly as;
  as.name = name;
  as.friction = friction;
  as.density_kg_m3 = density;
  as.characteristic_length_m = length;
  as.span_m = span;
  return as;
}

}  // namespace

double harmonic(int n) {
  double h = 0;
  for (int k = 1; k <= n; ++k) h += 1.0 / k;
  return h;
}

Assembly make_arch(const ArchParams& p, double friction, double density) {
  if (p.blocks < 2 || !(p.radius > 0) || !(p.thickness > 0) || !(p.depth > 0) || p.thickness >= 2 * p.radius)
    throw InvalidInput("arch: need blocks >= 2, radius > 0, 0 < thickness < 2 radius, depth > 0");
  Assembly as = empty_assembly("arch", friction, density, p.radius, 2 * p.radius);
  std::vector<double> joints;
  for (int k = 0; k <= p.blocks; ++k) joints.push_back(M_PI * k / p.blocks);
  add_ring(as, joints, p.radius, p.thickness, 0.0, p.depth, std::max(1, p.extrados_samples));
  as.supports.push_back(ground(2 * (p.radius + p.thickness), -0.5 * p.depth, 1.5 * p.depth, 0.2 * p.radius));
  as.load_block = p.blocks / 4;  // near the haunch
  return as;
}

Assembly make_barrel(const BarrelParams& p, double friction, double density) {
  if (p.blocks < 2 || p.rings < 1 || !(p.radius > 0) || !(p.thickness > 0) || !(p.ring_depth > 0))
    throw InvalidInput("barrel: need blocks >= 2, rings >= 1, positive sizes");
  Assembly as = empty_assembly("barrel", friction, density, p.radius, 2 * p.radius);
  for (int r = 0; r < p.rings; ++r) {
    std::vector<double> joints = {0.0};  // odd rings: half voussoirs at the springings
    for (int k = (r % 2 ? 0 : 1); k < p.blocks; ++k) joints.push_back(M_PI * (k + (r % 2 ? 0.5 : 0.0)) / p.blocks);
    joints.push_back(M_PI);
    add_ring(as, joints, p.radius, p.thickness, r * p.ring_depth, (r + 1) * p.ring_depth, 3);
  }
  as.supports.push_back(ground(2 * (p.radius + p.thickness), -0.5, p.rings * p.ring_depth + 0.5, 0.2 * p.radius));
  as.load_block = p.blocks / 4;
  return as;
}

Assembly make_incline(const InclineParams& p, double friction, double density) {
  if (!(p.width > 0) || !(p.height > 0) || !(p.depth > 0) || p.angle_deg < 0 || p.angle_deg >= 89)
    throw InvalidInput("incline: need positive sizes and 0 <= angle < 89 degrees");
  Assembly as = empty_assembly("incline", friction, density, std::max(p.width, p.height), p.width);
  const double th = p.angle_deg * M_PI / 180.0, az = p.azimuth_deg * M_PI / 180.0;
  auto rotate = [&](gen::Block b) {  // slope rises toward +x, then turned by the azimuth about z
    for (Eigen::Index v = 0; v < b.vertices.rows(); ++v) {
      const double x0 = b.vertices(v, 0), z0 = b.vertices(v, 2);
      const double x = std::cos(th) * x0 - std::sin(th) * z0, y = b.vertices(v, 1);
      b.vertices(v, 0) = std::cos(az) * x - std::sin(az) * y;
      b.vertices(v, 1) = std::sin(az) * x + std::cos(az) * y;
      b.vertices(v, 2) = std::sin(th) * x0 + std::cos(th) * z0;
    }
    return b;
  };
  const double L = 6 * std::max(p.width, p.height);
  as.supports.push_back(rotate(gen::box_block({-L, -p.depth, -0.5 * p.height}, {L, 2 * p.depth, 0.0})));
  as.blocks.push_back(rotate(gen::box_block({-p.width / 2, 0.0, 0.0}, {p.width / 2, p.depth, p.height})));
  as.load_block = 0;
  return as;
}

Assembly make_stack(const StackParams& p, double friction, double density) {
  if (p.blocks < 1 || !(p.length > 0) || !(p.height > 0) || !(p.depth > 0) || !(p.overhang_fraction >= 0))
    throw InvalidInput("stack: need blocks >= 1, positive sizes, overhang_fraction >= 0");
  Assembly as = empty_assembly("stack", friction, density, p.length, p.length);
  // right end of block k (1 = top): x_n = f L/(2n), x_k = x_{k+1} + f L/(2k)
  std::vector<double> right(p.blocks + 2, 0.0);
  right[p.blocks] = p.overhang_fraction * p.length / (2.0 * p.blocks);
  for (int k = p.blocks - 1; k >= 1; --k) right[k] = right[k + 1] + p.overhang_fraction * p.length / (2.0 * k);
  for (int k = p.blocks; k >= 1; --k) {
    const double z0 = (p.blocks - k) * p.height;
    as.blocks.push_back(gen::box_block({right[k] - p.length, 0.0, z0}, {right[k], p.depth, z0 + p.height}));
  }
  as.supports.push_back(gen::box_block({-3 * p.length, -0.5 * p.depth, -0.5 * p.height}, {0.0, 1.5 * p.depth, 0.0}));
  as.load_block = p.blocks - 1;
  return as;
}

}  // namespace masonry::sim
