#include "generator/blocks/block_forces.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

namespace masonry::gen {

namespace {

// Crossing-number test in plan; the polygon need not be convex.
bool inside(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) in = !in;
  }
  return in;
}

}  // namespace

std::vector<BlockForce> block_thrust_forces(const ShellBlocks& t, const TnaTopology& topo, const ThrustNetwork& net) {
  std::vector<BlockForce> out(t.info.size());
  // edge midpoints (plan) and axial forces
  std::vector<Eigen::Vector2d> mid;
  std::vector<double> force;
  std::vector<int> edge_id;
  for (size_t e = 0; e < topo.edges.size() && Eigen::Index(e) < net.w.size(); ++e) {
    const auto [a, b] = topo.edges[e];
    const Eigen::Vector3d d(net.form(b, 0) - net.form(a, 0), net.form(b, 1) - net.form(a, 1), net.z[b] - net.z[a]);
    const double f = std::abs(net.w[Eigen::Index(e)]) * d.norm();
    if (!std::isfinite(f)) continue;
    mid.emplace_back(0.5 * (net.form(a, 0) + net.form(b, 0)), 0.5 * (net.form(a, 1) + net.form(b, 1)));
    force.push_back(f);
    edge_id.push_back(int(e));
  }
  if (mid.empty()) return out;
  for (size_t b = 0; b < t.info.size(); ++b) {
    const auto& ids = t.info[b].polygon;
    if (ids.size() < 3) continue;
    std::vector<Eigen::Vector2d> poly;
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo, c = Eigen::Vector2d::Zero();
    for (int v : ids) {
      const Eigen::Vector2d p = t.points.row(v).head<2>().transpose();
      poly.push_back(p);
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p), c += p;
    }
    c /= double(ids.size());
    double nearest = std::numeric_limits<double>::infinity(), sum = 0.0;
    size_t nearest_k = 0;
    for (size_t k = 0; k < mid.size(); ++k) {
      const Eigen::Vector2d& m = mid[k];
      const double d2 = (m - c).squaredNorm();
      if (d2 < nearest) nearest = d2, nearest_k = k;
      if ((m.array() < lo.array()).any() || (m.array() > hi.array()).any() || !inside(poly, m)) continue;
      ++out[b].edges;
      sum += force[k];
      out[b].max_N = std::max(out[b].max_N, force[k]);
    }
    if (out[b].edges > 0) {
      out[b].mean_N = sum / out[b].edges;
    } else {
      out[b].nearest = edge_id[nearest_k];
      out[b].mean_N = out[b].max_N = force[nearest_k];
    }
  }
  return out;
}

}  // namespace masonry::gen
