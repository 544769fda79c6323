#include "generator/core/domain.h"

#include <cmath>

#include "generator/core/errors.h"

namespace masonry::gen {
namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

int orient(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c, double eps) {
  const double v = cross2(b - a, c - a);
  return v > eps ? 1 : (v < -eps ? -1 : 0);
}

bool on_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= p.y() && p.y() <= std::max(a.y(), b.y());
}

bool segments_intersect(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                        const Eigen::Vector2d& d, double eps) {
  const int o1 = orient(a, b, c, eps), o2 = orient(a, b, d, eps);
  const int o3 = orient(c, d, a, eps), o4 = orient(c, d, b, eps);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;  // proper crossing; touching and collinear cases below
  return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) ||
         (o3 == 0 && on_segment(c, d, a)) || (o4 == 0 && on_segment(c, d, b));
}

double polygon_scale(const Polygon2& p) {
  double s = 0.0;
  for (const auto& q : p) s = std::max(s, q.cwiseAbs().maxCoeff());
  return std::max(s, 1e-300);
}

void check_simple(const Polygon2& poly, const std::string& where) {
  const int n = static_cast<int>(poly.size());
  const double eps = 1e-12 * polygon_scale(poly) * polygon_scale(poly);
  for (int i = 0; i < n; ++i) {
    const auto &a = poly[i], &b = poly[(i + 1) % n];
    if ((b - a).norm() <= 1e-12 * polygon_scale(poly))
      throw InvalidInput(where + ": repeated point at index " + std::to_string(i));
    for (int j = i + 1; j < n; ++j) {
      if (j == i || (j + 1) % n == i || (i + 1) % n == j) continue;
      if (segments_intersect(a, b, poly[j], poly[(j + 1) % n], eps))
        throw InvalidInput(where + ": polygon self-intersects (edges " + std::to_string(i) + " and " +
                           std::to_string(j) + ")");
    }
  }
}

bool polygons_intersect(const Polygon2& p, const Polygon2& q) {
  const double s = std::max(polygon_scale(p), polygon_scale(q));
  const double eps = 1e-12 * s * s;
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = 0; j < q.size(); ++j)
      if (segments_intersect(p[i], p[(i + 1) % p.size()], q[j], q[(j + 1) % q.size()], eps)) return true;
  return false;
}

}  // namespace

double signed_area(const Polygon2& poly) {
  double a = 0.0;
  for (size_t i = 0; i < poly.size(); ++i) a += cross2(poly[i], poly[(i + 1) % poly.size()]);
  return 0.5 * a;
}

double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

double boundary_distance(const Polygon2& poly, const Eigen::Vector2d& p) {
  double d = INFINITY;
  for (size_t i = 0; i < poly.size(); ++i)
    d = std::min(d, point_segment_distance(p, poly[i], poly[(i + 1) % poly.size()]));
  return d;
}

double polyline_distance(const std::vector<Eigen::Vector2d>& line, const Eigen::Vector2d& p) {
  if (line.size() == 1) return (line[0] - p).norm();
  double d = INFINITY;
  for (size_t i = 0; i + 1 < line.size(); ++i) d = std::min(d, point_segment_distance(p, line[i], line[i + 1]));
  return d;
}

bool contains(const Polygon2& poly, const Eigen::Vector2d& p, double tol) {
  if (boundary_distance(poly, p) <= tol) return true;
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const auto &a = poly[i], &b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

bool contains(const Domain& domain, const Eigen::Vector2d& p, double tol) {
  if (!contains(domain.outer, p, tol)) return false;
  for (const auto& h : domain.holes)
    if (contains(h, p, 0.0) && boundary_distance(h, p) > tol) return false;
  return true;
}

double domain_area(const Domain& d) {
  double a = std::abs(signed_area(d.outer));
  for (const auto& h : d.holes) a -= std::abs(signed_area(h));
  return a;
}

double domain_perimeter(const Domain& d) {
  double p = 0;
  auto loop = [&](const Polygon2& l) {
    for (size_t i = 0; i < l.size(); ++i) p += (l[(i + 1) % l.size()] - l[i]).norm();
  };
  loop(d.outer);
  for (const auto& h : d.holes) loop(h);
  return p;
}

void validate_and_normalise(Domain& domain, const std::string& where) {
  auto check_loop = [&](Polygon2& poly, const std::string& w) {
    // a closed ring (last point = first, as GeoJSON and many CAD exports write it) is the same polygon
    if (poly.size() > 3 && poly.front() == poly.back()) poly.pop_back();
    if (poly.size() < 3) throw InvalidInput(w + ": a polygon needs at least 3 points");
    for (size_t i = 0; i < poly.size(); ++i)
      if (!poly[i].allFinite()) throw InvalidInput(w + ": non-finite coordinate at index " + std::to_string(i));
    check_simple(poly, w);
    const double a = signed_area(poly);
    if (std::abs(a) <= 1e-14 * polygon_scale(poly) * polygon_scale(poly))
      throw InvalidInput(w + ": polygon has zero area");
    if (a < 0) std::reverse(poly.begin(), poly.end());
  };
  check_loop(domain.outer, where + "/outer");
  for (size_t h = 0; h < domain.holes.size(); ++h) {
    const std::string w = where + "/holes/" + std::to_string(h);
    check_loop(domain.holes[h], w);
    if (polygons_intersect(domain.holes[h], domain.outer) || !contains(domain.outer, domain.holes[h][0]))
      throw InvalidInput(w + ": hole is not strictly inside the outer polygon");
    for (size_t g = 0; g < h; ++g)
      if (polygons_intersect(domain.holes[h], domain.holes[g]) || contains(domain.holes[g], domain.holes[h][0]) ||
          contains(domain.holes[h], domain.holes[g][0]))
        throw InvalidInput(w + ": hole touches or overlaps hole " + std::to_string(g));
  }
}

}  // namespace masonry::gen
