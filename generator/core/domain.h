#pragma once
// Plan domain Ω: outer polygon plus holes, and support specifications (paper §3, B).
#include <Eigen/Core>
#include <string>
#include <vector>

namespace masonry::gen {

using Polygon2 = std::vector<Eigen::Vector2d>;  // closed implicitly (last -> first)

struct Domain {
  Polygon2 outer;               // counter-clockwise after normalisation
  std::vector<Polygon2> holes;  // counter-clockwise after normalisation
};

/// Signed area (positive when counter-clockwise).
double signed_area(const Polygon2& poly);
/// Area of Ω (outer minus holes) and total length of its boundary loops.
double domain_area(const Domain& domain);
double domain_perimeter(const Domain& domain);
/// Point-in-polygon (even-odd); points on the boundary count as inside.
bool contains(const Polygon2& poly, const Eigen::Vector2d& p, double tol = 0.0);
/// Inside the outer polygon and outside every hole (boundaries count as inside).
bool contains(const Domain& domain, const Eigen::Vector2d& p, double tol = 0.0);
/// Distance from p to the polygon's boundary.
double boundary_distance(const Polygon2& poly, const Eigen::Vector2d& p);
double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                              const Eigen::Vector2d& b);
/// Distance from p to an open polyline.
double polyline_distance(const std::vector<Eigen::Vector2d>& line, const Eigen::Vector2d& p);

/// Orients loops counter-clockwise and checks the domain: >= 3 distinct finite points,
/// non-zero area, no self-intersection, holes strictly inside the outer polygon and
/// disjoint from each other. \throws InvalidInput naming `where` (e.g. "scene.json: /domain").
void validate_and_normalise(Domain& domain, const std::string& where);

struct SupportSpec {
  enum class Kind { BoundaryOuter, BoundaryAll, Polyline, Point };
  Kind kind = Kind::BoundaryOuter;
  std::vector<Eigen::Vector2d> points;  // polyline points or the single point
};

}  // namespace masonry::gen
