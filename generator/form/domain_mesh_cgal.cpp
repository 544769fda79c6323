// Stage 1: constrained Delaunay refinement of the plan domain (CGAL Mesh_2). The only CGAL
// translation unit of the meshing stage.
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <chrono>
#include <cmath>
#include <map>

#include "generator/form/domain_mesh.h"
#include "generator/core/errors.h"

namespace masonry::gen {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_2<K>;
using Fb = CGAL::Delaunay_mesh_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<CDT>;
using P2 = K::Point_2;

P2 pt(const Eigen::Vector2d& v) { return P2(v.x(), v.y()); }

struct Seg {
  Eigen::Vector2d a, b;
  int curve;
};

void insert_loop(CDT& cdt, const Polygon2& poly) {
  std::vector<CDT::Vertex_handle> vh;
  for (const auto& p : poly) vh.push_back(cdt.insert(pt(p)));
  for (size_t i = 0; i < vh.size(); ++i)
    if (vh[i] != vh[(i + 1) % vh.size()]) cdt.insert_constraint(vh[i], vh[(i + 1) % vh.size()]);
}

double bbox_diag(const Domain& d) {
  Eigen::Vector2d lo = d.outer[0], hi = d.outer[0];
  for (const auto& p : d.outer) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return (hi - lo).norm();
}

}  // namespace

Eigen::Vector2d interior_point(const Polygon2& poly) {
  CDT cdt;
  insert_loop(cdt, poly);
  Eigen::Vector2d best = poly[0];
  double best_area = -1.0;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    const P2 a = f->vertex(0)->point(), b = f->vertex(1)->point(), c = f->vertex(2)->point();
    const Eigen::Vector2d g((a.x() + b.x() + c.x()) / 3.0, (a.y() + b.y() + c.y()) / 3.0);
    const double area = std::abs(CGAL::area(a, b, c));
    if (area > best_area && contains(poly, g) && boundary_distance(poly, g) > 0.0) best = g, best_area = area;
  }
  return best;
}

namespace {

constexpr double kInsideTol = 1e-9;  // × bbox diagonal: constraint points may lie this far outside Ω
constexpr double kOnCurve = 1e-7;    // × bbox diagonal: a mesh edge or vertex lies on an input curve

void validate_constraints(const Domain& domain, const std::vector<Polyline2>& interior,
                          const std::vector<Eigen::Vector2d>& points, double tol, const std::string& where) {
  for (size_t c = 0; c < interior.size(); ++c) {
    const auto& line = interior[c];
    const std::string w = where + ": interior constraint " + std::to_string(c);
    if (line.size() < 2) throw InvalidInput(w + ": needs at least 2 points");
    double len = 0.0;
    for (size_t i = 0; i < line.size(); ++i) {
      if (!line[i].allFinite()) throw InvalidInput(w + ": non-finite point");
      if (!contains(domain, line[i], tol)) throw InvalidInput(w + ": point " + std::to_string(i) + " lies outside the domain");
      if (i) len += (line[i] - line[i - 1]).norm();
    }
    if (len <= tol) throw InvalidInput(w + ": zero length");
  }
  for (size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite() || !contains(domain, points[i], tol))
      throw InvalidInput(where + ": point " + std::to_string(i) + " lies outside the domain");
}

// Input segments with their curve label: loop index for the boundary, kInteriorCurveBase +
// polyline index for interior polylines.
std::vector<Seg> labelled_segments(const Domain& domain, const std::vector<Polyline2>& interior) {
  std::vector<Seg> segs;
  auto add_loop_segs = [&](const Polygon2& p, int curve) {
    for (size_t i = 0; i < p.size(); ++i) segs.push_back({p[i], p[(i + 1) % p.size()], curve});
  };
  add_loop_segs(domain.outer, 0);
  for (size_t h = 0; h < domain.holes.size(); ++h) add_loop_segs(domain.holes[h], 1 + int(h));
  for (size_t c = 0; c < interior.size(); ++c)
    for (size_t i = 1; i < interior[c].size(); ++i)
      segs.push_back({interior[c][i - 1], interior[c][i], kInteriorCurveBase + int(c)});
  return segs;
}

// Boundary loops, interior polylines and points inserted as constraints.
void insert_constraints(CDT& cdt, const Domain& domain, const std::vector<Polyline2>& interior,
                        const std::vector<Eigen::Vector2d>& points) {
  insert_loop(cdt, domain.outer);
  for (const auto& h : domain.holes) insert_loop(cdt, h);
  for (const auto& line : interior) {
    CDT::Vertex_handle prev = cdt.insert(pt(line[0]));
    for (size_t i = 1; i < line.size(); ++i) {
      CDT::Vertex_handle v = cdt.insert(pt(line[i]));
      if (v != prev) cdt.insert_constraint(prev, v);
      prev = v;
    }
  }
  for (const auto& p : points) cdt.insert(pt(p));
}

// Vertices and triangles of the faces in the domain, numbered in face order.
struct Triangles {
  std::map<CDT::Vertex_handle, int> index;
  std::vector<Eigen::Vector2d> verts;
  std::vector<std::array<int, 3>> tris;
};

Triangles domain_triangles(const CDT& cdt) {
  Triangles r;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    std::array<int, 3> t{};
    for (int k = 0; k < 3; ++k) {
      auto [it, fresh] = r.index.try_emplace(f->vertex(k), int(r.verts.size()));
      if (fresh) r.verts.emplace_back(f->vertex(k)->point().x(), f->vertex(k)->point().y());
      t[k] = it->second;
    }
    r.tris.push_back(t);
  }
  return r;
}

// Whether `nv` vertices call for another pass, with the next size bound in `size`. Refinement
// overshoots the size-bound estimate; aim for [target, max_vertices_factor × target].
bool resize(double& size, size_t nv, int target, int pass, const DomainMeshOptions& o) {
  if (int(nv) < target && pass < o.max_refine_passes) {
    size *= std::sqrt(double(nv) / target) * o.refine_shrink;
    return true;
  }
  if (double(nv) > o.max_vertices_factor * target && pass < o.max_coarsen_passes) {
    size *= std::sqrt(double(nv) / (o.coarsen_target * target));
    return true;
  }
  return false;
}

// Constrained edges of the domain labelled by the nearest input curve, the boundary loop of
// their vertices, and interior-curve membership by distance (polylines may run along the
// boundary too).
void label_curves(const CDT& cdt, const Triangles& tr, const std::vector<Seg>& segs, double diag, DomainMesh& out) {
  auto nearest_curve = [&](const Eigen::Vector2d& m, bool boundary) {
    int best = -1;
    double bd = std::numeric_limits<double>::infinity();
    for (const auto& s : segs) {
      if (boundary != (s.curve < kInteriorCurveBase)) continue;
      const double d = point_segment_distance(m, s.a, s.b);
      if (d < bd) bd = d, best = s.curve;
    }
    return bd <= kOnCurve * diag ? best : -1;
  };
  out.boundary_loop.assign(tr.verts.size(), -1);
  out.interior_curve.assign(tr.verts.size(), -1);
  for (auto e = cdt.finite_edges_begin(); e != cdt.finite_edges_end(); ++e) {
    if (!cdt.is_constrained(*e)) continue;
    const auto f = e->first;
    const auto g = f->neighbor(e->second);
    const bool fin = !cdt.is_infinite(f) && f->is_in_domain();
    const bool gin = !cdt.is_infinite(g) && g->is_in_domain();
    if (!fin && !gin) continue;
    const auto va = f->vertex(CDT::cw(e->second)), vb = f->vertex(CDT::ccw(e->second));
    const int a = tr.index.at(va), b = tr.index.at(vb);
    const Eigen::Vector2d m = 0.5 * (tr.verts[size_t(a)] + tr.verts[size_t(b)]);
    int curve = (fin != gin) ? nearest_curve(m, true) : -1;
    if (fin != gin && curve < 0) curve = 0;
    if (fin == gin) curve = nearest_curve(m, false);
    if (curve < 0) continue;  // a constraint split by refinement of a crossing: unlabelled
    out.constrained_edges.push_back({std::min(a, b), std::max(a, b)});
    out.constrained_edge_curve.push_back(curve);
    for (int v : {a, b}) {
      if (curve < kInteriorCurveBase) out.boundary_loop[size_t(v)] = curve;
    }
  }
  for (size_t v = 0; v < tr.verts.size(); ++v)
    for (const auto& s : segs)
      if (s.curve >= kInteriorCurveBase && point_segment_distance(tr.verts[v], s.a, s.b) <= kOnCurve * diag) {
        out.interior_curve[v] = s.curve - kInteriorCurveBase;
        break;
      }
}

void set_geometry(const Triangles& tr, DomainMesh& out) {
  out.V.resize(Eigen::Index(tr.verts.size()), 2);
  for (size_t i = 0; i < tr.verts.size(); ++i) out.V.row(Eigen::Index(i)) = tr.verts[i];
  out.F.resize(Eigen::Index(tr.tris.size()), 3);
  for (size_t i = 0; i < tr.tris.size(); ++i)
    for (int k = 0; k < 3; ++k) out.F(Eigen::Index(i), k) = tr.tris[i][size_t(k)];
}

// Smallest angle and mean edge length of the mesh.
void set_quality(DomainMesh& out) {
  double min_angle = 180.0, sum_len = 0.0;
  for (Eigen::Index t = 0; t < out.F.rows(); ++t)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d a = out.V.row(out.F(t, k)), b = out.V.row(out.F(t, (k + 1) % 3)),
                            c = out.V.row(out.F(t, (k + 2) % 3));
      const Eigen::Vector2d u = b - a, w = c - a;
      min_angle = std::min(min_angle, std::atan2(std::abs(u.x() * w.y() - u.y() * w.x()), u.dot(w)) * 180.0 / M_PI);
      sum_len += u.norm();
    }
  out.min_angle_deg = min_angle;
  out.mean_edge_length = out.F.rows() ? sum_len / (3.0 * double(out.F.rows())) : 0.0;
}

}  // namespace

DomainMesh mesh_domain(const Domain& domain, const std::vector<Polyline2>& interior,
                       const std::vector<Eigen::Vector2d>& points, const DomainMeshOptions& options,
                       const std::string& where) {
  const auto t0 = std::chrono::steady_clock::now();
  const double diag = bbox_diag(domain);
  validate_constraints(domain, interior, points, kInsideTol * diag, where);
  const std::vector<Seg> segs = labelled_segments(domain, interior);
  std::vector<P2> seeds;
  for (const auto& h : domain.holes) seeds.push_back(pt(interior_point(h)));

  const double area = domain_area(domain);
  const int target = std::max(3, options.min_vertices);
  // Equilateral triangles, 2 per vertex: area/(2N) = sqrt(3)/4 l^2.
  double size = std::sqrt(2.0 * area / (std::sqrt(3.0) * target)) * options.size_factor;
  DomainMesh out;
  for (int pass = 0;; ++pass) {
    CDT cdt;
    insert_constraints(cdt, domain, interior, points);
    CGAL::refine_Delaunay_mesh_2(cdt, seeds.begin(), seeds.end(), Criteria(options.shape_bound, size), false);
    const Triangles tr = domain_triangles(cdt);
    ++out.refinements;
    if (resize(size, tr.verts.size(), target, pass, options)) continue;
    out.size_bound = size;
    set_geometry(tr, out);
    label_curves(cdt, tr, segs, diag, out);
    break;
  }
  set_quality(out);
  out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace masonry::gen
