#include "generator/blocks/polygons.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace masonry::gen {

std::vector<int> merged_loop(const std::vector<std::vector<int>>& faces, const std::vector<int>& group,
                             const std::set<std::pair<int, int>>& removed) {
  std::map<int, int> next;
  int count = 0;
  for (int f : group)
    for (size_t k = 0; k < faces[size_t(f)].size(); ++k) {
      const int a = faces[size_t(f)][k], b = faces[size_t(f)][(k + 1) % faces[size_t(f)].size()];
      if (removed.count(edge_key(a, b))) continue;
      if (next.count(a)) return {};  // pinch
      next[a] = b;
      ++count;
    }
  if (next.empty()) return {};
  std::vector<int> loop;
  int v = next.begin()->first;
  do {
    loop.push_back(v);
    auto it = next.find(v);
    if (it == next.end()) return {};
    v = it->second;
  } while (v != loop.front() && int(loop.size()) <= count);
  if (int(loop.size()) != count) return {};
  return loop;
}

std::vector<std::array<int, 3>> ear_clip(const std::vector<Eigen::Vector2d>& p) {
  std::vector<int> idx(p.size());
  for (size_t i = 0; i < p.size(); ++i) idx[i] = int(i);
  auto cross = [&](int a, int b, int c) {
    return (p[size_t(b)] - p[size_t(a)]).x() * (p[size_t(c)] - p[size_t(a)]).y() -
           (p[size_t(b)] - p[size_t(a)]).y() * (p[size_t(c)] - p[size_t(a)]).x();
  };
  double scale = 0;
  for (const auto& q : p) scale = std::max(scale, (q - p[0]).squaredNorm());
  constexpr double kDegenerateArea = 1e-12;  // relative to the squared polygon size
  const double eps = kDegenerateArea * scale;
  std::vector<std::array<int, 3>> tris;
  while (idx.size() > 3) {
    const size_t n = idx.size();
    int best = -1;
    double best_area = -1;
    for (size_t i = 0; i < n; ++i) {
      const int a = idx[(i + n - 1) % n], b = idx[i], c = idx[(i + 1) % n];
      const double ar = cross(a, b, c);
      if (ar <= eps) continue;
      bool empty = true;
      for (size_t j = 0; j < n && empty; ++j) {
        const int q = idx[j];
        if (q == a || q == b || q == c) continue;
        empty = !(cross(a, b, q) >= -eps && cross(b, c, q) >= -eps && cross(c, a, q) >= -eps);
      }
      if (empty && ar > best_area) best_area = ar, best = int(i);
    }
    if (best < 0) best = 0;  // only degenerate ears left
    const size_t i = size_t(best);
    tris.push_back({idx[(i + n - 1) % n], idx[i], idx[(i + 1) % n]});
    idx.erase(idx.begin() + long(i));
  }
  tris.push_back({idx[0], idx[1], idx[2]});
  return tris;
}

bool convex_in_plan(const Eigen::MatrixX3d& points, const std::vector<int>& loop, double tolerance_deg) {
  for (size_t k = 0; k < loop.size(); ++k) {
    const Eigen::Vector2d p0 = points.row(loop[(k + loop.size() - 1) % loop.size()]).head<2>(),
                          p1 = points.row(loop[k]).head<2>(), p2 = points.row(loop[(k + 1) % loop.size()]).head<2>();
    const Eigen::Vector2d u = p1 - p0, w = p2 - p1;
    if (u.x() * w.y() - u.y() * w.x() < -std::sin(tolerance_deg * M_PI / 180.0) * u.norm() * w.norm()) return false;
  }
  return true;
}

std::vector<std::vector<int>> convex_pieces(const Eigen::MatrixX3d& points, const std::vector<int>& polygon,
                                            double tolerance_deg) {
  std::vector<Eigen::Vector2d> plan;
  for (int v : polygon) plan.push_back(points.row(v).head<2>().transpose());
  std::vector<std::vector<int>> parts;
  for (const auto& tri : ear_clip(plan))
    parts.push_back({polygon[size_t(tri[0])], polygon[size_t(tri[1])], polygon[size_t(tri[2])]});
  for (bool merged = true; merged;) {
    merged = false;
    for (size_t i = 0; i < parts.size() && !merged; ++i)
      for (size_t j = i + 1; j < parts.size() && !merged; ++j)
        for (size_t k = 0; k < parts[i].size() && !merged; ++k) {
          const int a = parts[i][k], b = parts[i][(k + 1) % parts[i].size()];
          bool shared = false;
          for (size_t l = 0; l < parts[j].size(); ++l)
            shared = shared || (parts[j][l] == b && parts[j][(l + 1) % parts[j].size()] == a);
          if (!shared) continue;
          const std::vector<int> m = merged_loop(parts, {int(i), int(j)}, {edge_key(a, b)});
          if (m.empty() || !convex_in_plan(points, m, tolerance_deg)) continue;
          parts[i] = m;
          parts.erase(parts.begin() + long(j));
          merged = true;
        }
  }
  return parts;
}

double plan_width(const Eigen::MatrixX3d& points, const std::vector<int>& loop) {
  double twice_area = 0, diameter = 0;
  for (size_t k = 0; k < loop.size(); ++k) {
    const Eigen::Vector2d a = points.row(loop[k]).head<2>(), b = points.row(loop[(k + 1) % loop.size()]).head<2>();
    twice_area += a.x() * b.y() - a.y() * b.x();
    for (size_t l = k + 1; l < loop.size(); ++l) diameter = std::max(diameter, (points.row(loop[l]).head<2>() - a.transpose()).norm());
  }
  return diameter > 0 ? std::abs(twice_area) / diameter : 0.0;
}

int split_nonconvex(std::vector<std::vector<int>>& polygons, const Eigen::MatrixX3d& points, double tolerance_deg) {
  int splits = 0;
  std::vector<std::vector<int>> out;
  for (const auto& f : polygons) {
    if (convex_in_plan(points, f, tolerance_deg)) {
      out.push_back(f);
      continue;
    }
    ++splits;
    for (auto& piece : convex_pieces(points, f, tolerance_deg)) out.push_back(std::move(piece));
  }
  polygons = std::move(out);
  return splits;
}

}  // namespace masonry::gen
