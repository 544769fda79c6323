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

namespace {

// Plan geometry of polygons given as ids into `points` (counter-clockwise).
struct PlanPolygon {
  const Eigen::MatrixX3d& points;
  double sin_tol;
  Eigen::Vector2d at(int v) const { return points.row(v).head<2>().transpose(); }
  static double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  }
  // corner k turns clockwise by more than the tolerance (as convex_in_plan)
  bool reflex(const std::vector<int>& p, size_t k) const {
    const size_t n = p.size();
    const Eigen::Vector2d u = at(p[k]) - at(p[(k + n - 1) % n]), w = at(p[(k + 1) % n]) - at(p[k]);
    return u.x() * w.y() - u.y() * w.x() < -sin_tol * u.norm() * w.norm();
  }
  // segment p[i]–p[j] runs inside the polygon: inside the corner cones at both ends, crossing
  // no edge and passing through no other corner
  bool diagonal(const std::vector<int>& p, size_t i, size_t j) const {
    const size_t n = p.size();
    auto in_cone = [&](size_t a, size_t b) {
      const Eigen::Vector2d A = at(p[a]), B = at(p[b]), A0 = at(p[(a + n - 1) % n]), A1 = at(p[(a + 1) % n]);
      if (cross(A0, A, A1) >= 0) return cross(A, B, A0) > 0 && cross(B, A, A1) > 0;  // convex corner
      return !(cross(A, B, A1) >= 0 && cross(B, A, A0) >= 0);
    };
    if (!in_cone(i, j) || !in_cone(j, i)) return false;
    const Eigen::Vector2d A = at(p[i]), B = at(p[j]);
    const double eps = 1e-12 * (B - A).squaredNorm();
    auto on_diagonal = [&](const Eigen::Vector2d& q, double d) {
      return std::abs(d) <= eps && (q - A).dot(B - A) > 0 && (q - B).dot(A - B) > 0;
    };
    for (size_t k = 0; k < n; ++k) {
      const size_t l = (k + 1) % n;
      if (k == i || k == j || l == i || l == j) continue;
      const Eigen::Vector2d C = at(p[k]), D = at(p[l]);
      const double d1 = cross(A, B, C), d2 = cross(A, B, D), d3 = cross(C, D, A), d4 = cross(C, D, B);
      if (((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps)) && ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps)))
        return false;
      if (on_diagonal(C, d1) || on_diagonal(D, d2)) return false;
    }
    return true;
  }
};

struct Split {
  std::vector<std::vector<int>> pieces;
  double min_width = 0;
  double score() const { return pieces.empty() ? -1 : min_width / std::sqrt(double(pieces.size())); }
};

// Every convex decomposition without new corners cuts each reflex corner by a diagonal, so the
// diagonals at the first reflex corner, recursively, reach all of them.
Split best_split(const PlanPolygon& g, const std::vector<int>& p, int depth) {
  size_t r = p.size();
  for (size_t k = 0; k < p.size() && r == p.size(); ++k)
    if (g.reflex(p, k)) r = k;
  if (r == p.size()) return {{p}, plan_width(g.points, p)};
  Split best;
  constexpr int kMaxDepth = 8;  // reflex corners cut in one chain of splits
  if (depth >= kMaxDepth) return best;
  const size_t n = p.size();
  for (size_t d = 2; d + 1 < n; ++d) {
    const size_t j = (r + d) % n;
    if (!g.diagonal(p, r, j)) continue;
    std::vector<int> a, b;
    for (size_t k = r;; k = (k + 1) % n) {
      a.push_back(p[k]);
      if (k == j) break;
    }
    for (size_t k = j;; k = (k + 1) % n) {
      b.push_back(p[k]);
      if (k == r) break;
    }
    Split sa = best_split(g, a, depth + 1);
    if (sa.pieces.empty()) continue;
    Split sb = best_split(g, b, depth + 1);
    if (sb.pieces.empty()) continue;
    Split s{std::move(sa.pieces), std::min(sa.min_width, sb.min_width)};
    for (auto& q : sb.pieces) s.pieces.push_back(std::move(q));
    if (s.score() > best.score()) best = std::move(s);
  }
  return best;
}

// Ear clipping, then Hertel–Mehlhorn merging while the union stays convex: the split of
// polygons too large for the search.
std::vector<std::vector<int>> hertel_mehlhorn(const Eigen::MatrixX3d& points, const std::vector<int>& polygon,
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

}  // namespace

double plan_width(const Eigen::MatrixX3d& points, const std::vector<int>& loop) {
  double twice_area = 0, diameter = 0;
  for (size_t k = 0; k < loop.size(); ++k) {
    const Eigen::Vector2d a = points.row(loop[k]).head<2>(), b = points.row(loop[(k + 1) % loop.size()]).head<2>();
    twice_area += a.x() * b.y() - a.y() * b.x();
    for (size_t l = k + 1; l < loop.size(); ++l) diameter = std::max(diameter, (points.row(loop[l]).head<2>() - a.transpose()).norm());
  }
  return diameter > 0 ? std::abs(twice_area) / diameter : 0.0;
}

std::vector<std::vector<int>> convex_pieces(const Eigen::MatrixX3d& points, const std::vector<int>& polygon,
                                            double tolerance_deg, ConvexSplit method) {
  if (method == ConvexSplit::Widest && polygon.size() <= kMaxSearchedPolygon) {
    const PlanPolygon g{points, std::sin(tolerance_deg * M_PI / 180.0)};
    Split s = best_split(g, polygon, 0);
    if (!s.pieces.empty()) return std::move(s.pieces);
  }
  return hertel_mehlhorn(points, polygon, tolerance_deg);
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
