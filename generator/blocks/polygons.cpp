#include "generator/blocks/polygons.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <map>

#include "generator/core/pattern_edges.h"

namespace masonry::gen {

namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// The corner p0 -> p1 -> p2 (counter-clockwise polygon, orient -1 for clockwise) turns clockwise
// by more than the tolerance (sin_tol = sin of it): the one reflex test of convex_in_plan and
// relax_reflex_corners.
bool reflex_beyond(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, double sin_tol,
                   double orient = 1.0) {
  return orient * cross2(p1 - p0, p2 - p1) < -sin_tol * (p1 - p0).norm() * (p2 - p1).norm();
}

// Twice the signed plan area of a loop (positive counter-clockwise).
double twice_signed_area(const Eigen::MatrixX3d& points, const std::vector<int>& loop) {
  double a2 = 0;
  for (size_t k = 0; k < loop.size(); ++k)
    a2 += cross2(points.row(loop[k]).head<2>().transpose(), points.row(loop[(k + 1) % loop.size()]).head<2>().transpose());
  return a2;
}

}  // namespace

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
  const double sin_tol = std::sin(tolerance_deg * M_PI / 180.0);
  for (size_t k = 0; k < loop.size(); ++k)
    if (reflex_beyond(points.row(loop[(k + loop.size() - 1) % loop.size()]).head<2>().transpose(),
                      points.row(loop[k]).head<2>().transpose(),
                      points.row(loop[(k + 1) % loop.size()]).head<2>().transpose(), sin_tol))
      return false;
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

namespace {

// One corner (or area) constraint, affine in the moved vertex's displacement d: g0 + n·d ≥ r.
struct CornerConstraint {
  Eigen::Vector2d n;
  double g0 = 0, r = 0;
  bool holds(const Eigen::Vector2d& d, double eps) const { return g0 + n.dot(d) >= r - eps; }
};

}  // namespace

ReflexRelaxation relax_reflex_corners(std::vector<std::vector<int>>& polygons, Eigen::MatrixX3d& points,
                                      const std::vector<char>& fixed, double tolerance_deg, double max_move_fraction,
                                      bool keep_areas, const std::function<double(double, double)>& height) {
  const size_t np = size_t(points.rows());
  const std::vector<char> boundary = PatternEdges(polygons, fixed).boundary_vertices(np);
  std::vector<std::vector<size_t>> at(np);  // polygons per vertex
  for (size_t f = 0; f < polygons.size(); ++f)
    for (const int v : polygons[f]) at[size_t(v)].push_back(f);
  auto plan = [&](int v) -> Eigen::Vector2d { return points.row(v).head<2>().transpose(); };
  // orientation (+1 counter-clockwise) of each polygon
  std::vector<double> orient(polygons.size(), 1.0);
  for (size_t f = 0; f < polygons.size(); ++f) orient[f] = twice_signed_area(points, polygons[f]) >= 0 ? 1.0 : -1.0;
  auto area_of = [&](size_t f) { return 0.5 * std::abs(twice_signed_area(points, polygons[f])); };
  const double sin_tol = std::sin(tolerance_deg * M_PI / 180.0);
  // oriented turn at corner k of polygon f (v's plan position taken as pv), and whether it is
  // reflex beyond the tolerance
  auto turn_at = [&](size_t f, size_t k, size_t v, const Eigen::Vector2d& pv) {
    const auto& P = polygons[f];
    const size_t m = P.size();
    auto pos = [&](size_t i) -> Eigen::Vector2d { return size_t(P[i % m]) == v ? pv : plan(P[i % m]); };
    return orient[f] * cross2(pos(k) - pos(k + m - 1), pos(k + 1) - pos(k));
  };
  auto beyond = [&](size_t f, size_t k) {
    const auto& P = polygons[f];
    const size_t m = P.size();
    return reflex_beyond(plan(P[(k + m - 1) % m]), plan(P[k]), plan(P[(k + 1) % m]), sin_tol, orient[f]);
  };
  auto position = [&](size_t f, size_t v) {
    return size_t(std::find(polygons[f].begin(), polygons[f].end(), int(v)) - polygons[f].begin());
  };
  ReflexRelaxation out;
  for (size_t v = 0; v < np; ++v) {
    if (boundary[v] || (v < fixed.size() && fixed[v]) || at[v].empty()) continue;
    bool needed = false;
    for (const size_t f : at[v]) needed = needed || beyond(f, position(f, v));
    if (!needed) continue;
    const Eigen::Vector2d v0 = plan(int(v));
    // The alternative is the split: its smallest piece among the polygons reflex at v. A
    // straightened joint or a moved corner trades a triangle between blocks; no block may come
    // out of it smaller than that piece (or smaller than it is, if it already is).
    double split_piece = INFINITY;
    if (keep_areas)
      for (const size_t f : at[v])
        if (beyond(f, position(f, v)))
          for (const auto& piece : convex_pieces(points, polygons[f], tolerance_deg))
            split_piece = std::min(split_piece, 0.5 * std::abs(twice_signed_area(points, piece)));
    auto floor_of = [&](double area_now) { return std::isfinite(split_piece) ? std::min(area_now, split_piece) : 0.0; };
    // A vertex of two polygons only, between the same two neighbours a and b: the joint a-v-b
    // bends at v. Straighten it to a-b (both polygons drop v) if no corner at a or b then turns
    // reflex beyond the tolerance unless it already did.
    if (at[v].size() == 2 && at[v][0] != at[v][1]) {
      const size_t f = at[v][0], g = at[v][1];
      const size_t kf = position(f, v), kg = position(g, v), mf = polygons[f].size(), mg = polygons[g].size();
      const int a = polygons[f][(kf + mf - 1) % mf], b = polygons[f][(kf + 1) % mf];
      if (mf > 3 && mg > 3 && polygons[g][(kg + 1) % mg] == a && polygons[g][(kg + mg - 1) % mg] == b) {
        const std::vector<int> keep_f = polygons[f], keep_g = polygons[g];
        const double area_f = area_of(f), area_g = area_of(g);
        auto beyond_at = [&](size_t h, int u) { return beyond(h, position(h, size_t(u))); };
        const bool before = beyond_at(f, a) || beyond_at(f, b) || beyond_at(g, a) || beyond_at(g, b);
        polygons[f].erase(polygons[f].begin() + std::ptrdiff_t(kf));
        polygons[g].erase(polygons[g].begin() + std::ptrdiff_t(kg));
        const bool after = beyond_at(f, a) || beyond_at(f, b) || beyond_at(g, a) || beyond_at(g, b);
        // the triangle a-v-b changes hands: neither block ends below the split's smallest piece
        const bool areas_kept = area_of(f) >= floor_of(area_f) && area_of(g) >= floor_of(area_g);
        if ((!after || before) && areas_kept) {
          at[v].clear();
          ++out.removed;
          continue;
        }
        polygons[f] = keep_f, polygons[g] = keep_g;
      }
    }
    double shortest = INFINITY;
    std::vector<CornerConstraint> cs;
    for (const size_t f : at[v]) {
      const size_t m = polygons[f].size(), k = position(f, v);
      const Eigen::Vector2d prev = plan(polygons[f][(k + m - 1) % m]), next = plan(polygons[f][(k + 1) % m]);
      shortest = std::min({shortest, (prev - v0).norm(), (next - v0).norm()});
      for (const size_t c : {(k + m - 1) % m, k, (k + 1) % m}) {  // the corners that move with v
        CornerConstraint cc;
        cc.g0 = turn_at(f, c, v, v0);
        // every one of the three turns is affine in v: the finite difference is its gradient
        cc.n = Eigen::Vector2d(turn_at(f, c, v, v0 + Eigen::Vector2d::UnitX()) - cc.g0,
                               turn_at(f, c, v, v0 + Eigen::Vector2d::UnitY()) - cc.g0);
        // the corner at v convex, the others no more reflex than now
        cc.r = c == k ? 0.0 : std::min(0.0, cc.g0);
        cs.push_back(cc);
      }
      // the area of f changes by orient·(next − prev)×d / 2 (affine in d as well): not below
      // the split's smallest piece
      if (std::isfinite(split_piece)) {
        const Eigen::Vector2d w = next - prev;
        CornerConstraint ac;
        ac.n = 0.5 * orient[f] * Eigen::Vector2d(w.y(), -w.x());
        ac.g0 = area_of(f);
        ac.r = floor_of(ac.g0);
        cs.push_back(ac);
      }
    }
    if (!std::isfinite(shortest) || shortest <= 0) continue;
    const double eps = 1e-12 * shortest * shortest;
    const double max_move = max_move_fraction * shortest;
    // least |d| over the active sets of at most two constraints
    std::vector<Eigen::Vector2d> candidates;
    for (const auto& c : cs)
      if (c.n.squaredNorm() > 0) candidates.push_back((c.r - c.g0) / c.n.squaredNorm() * c.n);
    for (size_t i = 0; i < cs.size(); ++i)
      for (size_t j = i + 1; j < cs.size(); ++j) {
        Eigen::Matrix2d A;
        A << cs[i].n.transpose(), cs[j].n.transpose();
        if (std::abs(A.determinant()) <= 1e-12 * cs[i].n.norm() * cs[j].n.norm()) continue;
        candidates.push_back(A.inverse() * Eigen::Vector2d(cs[i].r - cs[i].g0, cs[j].r - cs[j].g0));
      }
    double best = INFINITY;
    Eigen::Vector2d d_best = Eigen::Vector2d::Zero();
    for (const auto& d : candidates) {
      if (!(d.norm() < best) || d.norm() > max_move) continue;
      if (std::all_of(cs.begin(), cs.end(), [&](const CornerConstraint& c) { return c.holds(d, eps); })) best = d.norm(), d_best = d;
    }
    if (!std::isfinite(best)) continue;
    const Eigen::Vector2d p = v0 + d_best;
    points.row(Eigen::Index(v)) << p.x(), p.y(), height(p.x(), p.y());
    ++out.moved;
  }
  return out;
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
