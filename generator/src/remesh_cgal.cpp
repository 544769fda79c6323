// Planar-graph extraction for the remesher: exact arrangement of streamlines, boundary and
// constraint curves (CGAL Arrangement_2 over an exact-construction kernel). Own translation unit.
#include <CGAL/Arr_extended_dcel.h>
#include <CGAL/Arr_segment_traits_2.h>
#include <CGAL/Arrangement_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Sweep_line_2_algorithms.h>

#include <cmath>
#include <deque>
#include <map>
#include <set>

#include "masonry/generator/remesh.h"

namespace masonry::gen::detail {
namespace {

using EK = CGAL::Exact_predicates_exact_constructions_kernel;
using Traits = CGAL::Arr_segment_traits_2<EK>;
using Dcel = CGAL::Arr_extended_dcel<Traits, int, int, int>;
using Arr = CGAL::Arrangement_2<Traits, Dcel>;
using Seg = Traits::Curve_2;
using EP = EK::Point_2;

enum Label { kStream = 0, kBoundary = 1, kCurve = 2 };

Eigen::Vector2d dbl(const EP& p) { return {CGAL::to_double(p.x()), CGAL::to_double(p.y())}; }

void simplify_into(const Polyline2& l, double tol, std::vector<Eigen::Vector2d>& out) {
  // Greedy: keep a point when the chord from the last kept point deviates more than tol.
  out.clear();
  if (l.empty()) return;
  out.push_back(l[0]);
  size_t anchor = 0;
  for (size_t i = 2; i < l.size(); ++i) {
    bool ok = true;
    for (size_t k = anchor + 1; k < i && ok; ++k) ok = point_segment_distance(l[k], l[anchor], l[i]) <= tol;
    if (!ok) anchor = i - 1, out.push_back(l[anchor]);
  }
  if (l.size() > 1) out.push_back(l.back());
}

bool on_polyline(const Eigen::Vector2d& p, const Polyline2& l, bool closed, double tol) {
  const size_t ne = closed ? l.size() : l.size() - 1;
  for (size_t i = 0; i < ne; ++i)
    if (point_segment_distance(p, l[i], l[(i + 1) % l.size()]) <= tol) return true;
  return false;
}

double ccb_area(Arr::Ccb_halfedge_circulator c) {
  double a = 0;
  auto h = c;
  do {
    const Eigen::Vector2d p = dbl(h->source()->point()), q = dbl(h->target()->point());
    a += p.x() * q.y() - p.y() * q.x();
  } while (++h != c);
  return 0.5 * a;
}

}  // namespace

GraphExtraction extract_planar_graph(const Domain& domain, const std::vector<Polyline2>& lines,
                                     const std::vector<Polyline2>& keep_curves,
                                     const std::vector<Eigen::Vector2d>& keep_points, double d,
                                     double min_face_area_rel, double bend_keep_deg) {
  GraphExtraction out;
  const double tol = 1e-9 * d;
  std::vector<Seg> segs;
  auto add = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    if ((a - b).norm() > 1e-12 * d) segs.emplace_back(EP(a.x(), a.y()), EP(b.x(), b.y()));
  };
  std::vector<const Polygon2*> loops{&domain.outer};
  for (const auto& h : domain.holes) loops.push_back(&h);
  for (const auto* l : loops)
    for (size_t i = 0; i < l->size(); ++i) add((*l)[i], (*l)[(i + 1) % l->size()]);
  for (const auto& c : keep_curves)
    for (size_t i = 1; i < c.size(); ++i) add(c[i - 1], c[i]);
  std::vector<Eigen::Vector2d> simple;
  for (const auto& l : lines) {
    simplify_into(l, 0.01 * d, simple);
    for (size_t i = 1; i < simple.size(); ++i) add(simple[i - 1], simple[i]);
  }
  Arr arr;
  CGAL::insert(arr, segs.begin(), segs.end());
  // Edge labels by geometry (boundary first).
  for (auto e = arr.edges_begin(); e != arr.edges_end(); ++e) {
    const Eigen::Vector2d m = 0.5 * (dbl(e->source()->point()) + dbl(e->target()->point()));
    int label = kStream;
    for (const auto* l : loops)
      if (on_polyline(m, *l, true, tol)) label = kBoundary;
    if (label == kStream)
      for (const auto& c : keep_curves)
        if (c.size() >= 2 && on_polyline(m, c, false, tol)) label = kCurve;
    e->set_data(label);
    e->twin()->set_data(label);
  }
  // Inside/outside by parity of boundary crossings from the unbounded face.
  for (auto f = arr.faces_begin(); f != arr.faces_end(); ++f) f->set_data(-1);
  {
    std::deque<Arr::Face_handle> q;
    auto ub = arr.unbounded_face();
    ub->set_data(0);
    q.push_back(ub);
    while (!q.empty()) {
      auto f = q.front();
      q.pop_front();
      auto visit = [&](Arr::Ccb_halfedge_circulator c) {
        auto h = c;
        do {
          auto g = h->twin()->face();
          if (g->data() < 0) {
            g->set_data(f->data() ^ (h->data() == kBoundary ? 1 : 0));
            q.push_back(g);
          }
        } while (++h != c);
      };
      if (f->has_outer_ccb()) visit(f->outer_ccb());
      for (auto ic = f->inner_ccbs_begin(); ic != f->inner_ccbs_end(); ++ic) visit(*ic);
    }
  }
  auto inside = [](Arr::Face_const_handle f) { return f->data() == 1; };
  // Stubs outside the domain.
  {
    std::vector<Arr::Halfedge_handle> rm;
    for (auto e = arr.edges_begin(); e != arr.edges_end(); ++e)
      if (e->data() != kBoundary && !inside(e->face()) && !inside(e->twin()->face())) rm.push_back(e);
    for (auto e : rm) arr.remove_edge(e);
  }
  auto is_kept_point = [&](const Eigen::Vector2d& p) {
    for (const auto& q : keep_points)
      if ((p - q).norm() <= tol) return true;
    return false;
  };
  // Dangling ends and bridges inside the domain.
  auto prune = [&]() {
    for (bool changed = true; changed;) {
      changed = false;
      std::vector<Arr::Halfedge_handle> rm;
      for (auto e = arr.edges_begin(); e != arr.edges_end(); ++e)
        if (e->data() != kBoundary && e->face() == e->twin()->face()) rm.push_back(e);
      for (auto e : rm) arr.remove_edge(e), ++out.dangling_removed, changed = true;
      std::vector<Arr::Vertex_handle> iso;
      for (auto v = arr.vertices_begin(); v != arr.vertices_end(); ++v)
        if (v->is_isolated()) iso.push_back(v);
      for (auto v : iso) arr.remove_isolated_vertex(v);
    }
  };
  prune();
  // Merge faces below the minimum area into a neighbour through their longest free edge.
  const double min_area = min_face_area_rel * d * d;
  for (int pass = 0; pass < 10000; ++pass) {
    bool merged = false;
    for (auto f = arr.faces_begin(); f != arr.faces_end() && !merged; ++f) {
      if (!inside(f) || !f->has_outer_ccb()) continue;
      if (std::abs(ccb_area(f->outer_ccb())) >= min_area) continue;
      Arr::Halfedge_handle best;
      double best_len = -1;
      auto c = f->outer_ccb(), h = c;
      do {
        if (h->data() == kStream && inside(h->twin()->face()) && h->twin()->face() != f) {
          const double len = (dbl(h->source()->point()) - dbl(h->target()->point())).norm();
          if (len > best_len) best_len = len, best = h;
        }
      } while (++h != c);
      if (best_len > 0) {
        arr.remove_edge(best);
        ++out.faces_merged;
        merged = true;
      }
    }
    if (!merged) break;
    prune();
  }
  for (auto f = arr.faces_begin(); f != arr.faces_end(); ++f)
    if (inside(f) && (f->number_of_inner_ccbs() > 0 || !f->has_outer_ccb())) {
      out.failure = "a face of the graph encloses an island (a hole or curve not reached by the streamlines)";
      return out;
    }
  // Kept vertices.
  std::vector<Eigen::Vector2d> corner_pts;  // domain corners: turn above the bend threshold
  for (const auto* l : loops)
    for (size_t i = 0; i < l->size(); ++i) {
      const Eigen::Vector2d a = (*l)[(i + l->size() - 1) % l->size()], p = (*l)[i], b = (*l)[(i + 1) % l->size()];
      const Eigen::Vector2d u = (p - a).normalized(), w = (b - p).normalized();
      if (u.dot(w) < std::cos(bend_keep_deg * M_PI / 180.0)) corner_pts.push_back(p);
    }
  for (const auto& c : keep_curves)
    if (!c.empty()) corner_pts.push_back(c.front()), corner_pts.push_back(c.back());
  const double bend_cos = std::cos(bend_keep_deg * M_PI / 180.0);
  for (auto v = arr.vertices_begin(); v != arr.vertices_end(); ++v) {
    v->set_data(0);
    const Eigen::Vector2d p = dbl(v->point());
    if (v->degree() != 2) {
      v->set_data(1);
      continue;
    }
    bool keep = is_kept_point(p);
    for (const auto& c : corner_pts) keep = keep || (c - p).norm() <= tol;
    auto h1 = v->incident_halfedges(), h2 = std::next(h1);
    if (h1->data() != h2->data()) keep = true;
    const Eigen::Vector2d a = dbl(h1->source()->point()), b = dbl(h2->source()->point());
    const Eigen::Vector2d u = (p - a).normalized(), w = (b - p).normalized();
    if (!keep && u.dot(w) < bend_cos && h1->data() != kBoundary) keep = true, ++out.bends_kept;
    v->set_data(keep ? 1 : 0);
  }
  // Faces as loops of kept vertices; keep more vertices until every straightened face is a
  // proper polygon and no two straightened chains cross.
  for (int iter = 0; iter < 12; ++iter) {
    std::map<Arr::Vertex_const_handle, int> id;
    std::vector<Eigen::Vector2d> pts;
    for (auto v = arr.vertices_begin(); v != arr.vertices_end(); ++v)
      if (v->data() == 1 && v->degree() > 0) id[v] = int(pts.size()), pts.push_back(dbl(v->point()));
    std::vector<std::vector<int>> faces;
    bool changed = false;
    // Chains between kept vertices: (start halfedge) -> straightened segment.
    struct Chain {
      Arr::Halfedge_handle first;
      int a, b;
    };
    std::vector<Chain> chains;
    std::set<Arr::Halfedge_const_handle> seen;
    for (auto f = arr.faces_begin(); f != arr.faces_end(); ++f) {
      if (!inside(f)) continue;
      std::vector<int> loop;
      std::vector<Arr::Halfedge_handle> starts;
      auto c = f->outer_ccb();
      // start at a kept vertex
      auto s = c;
      int guard = 0;
      while (s->source()->data() != 1 && ++guard < 100000) ++s;
      auto h = s;
      do {
        if (h->source()->data() == 1) loop.push_back(id.at(h->source())), starts.push_back(h);
      } while (++h != s);
      if (loop.size() < 3) {
        // keep the vertex farthest from the chord of this face's longest chain
        Arr::Vertex_handle far;
        double fd = -1;
        auto g = s;
        do {
          if (g->target()->data() != 1) {
            const Eigen::Vector2d p = dbl(g->target()->point());
            double dd = 0;
            for (int k : loop) dd = std::max(dd, (p - pts[size_t(k)]).norm());
            if (dd > fd) fd = dd, far = g->target();
          }
        } while (++g != s);
        if (fd < 0) {
          out.failure = "degenerate face";
          return out;
        }
        far->set_data(1);
        changed = true;
        continue;
      }
      for (size_t k = 0; k < starts.size(); ++k)
        if (seen.insert(starts[k]).second && seen.insert(starts[k]->twin()).second)
          chains.push_back({starts[k], loop[k], loop[(k + 1) % loop.size()]});
      faces.push_back(loop);
    }
    if (changed) continue;
    // Chains that start at a kept vertex but were only seen from outside faces (boundary
    // chains are reached from their inside face; their twins are never visited).
    // Crossing test of the straightened chains.
    std::vector<Seg> straight;
    for (const auto& ch : chains) {
      if (ch.a == ch.b) continue;
      straight.emplace_back(EP(pts[size_t(ch.a)].x(), pts[size_t(ch.a)].y()), EP(pts[size_t(ch.b)].x(), pts[size_t(ch.b)].y()));
    }
    std::vector<EP> hits;
    CGAL::compute_intersection_points(straight.begin(), straight.end(), std::back_inserter(hits), false);
    // A chain whose two ends coincide (a loop) also needs an interior vertex.
    bool fix = false;
    for (const auto& ch : chains)
      if (ch.a == ch.b) {
        auto h = ch.first;
        Arr::Vertex_handle far;
        double fd = -1;
        do {
          const double dd = (dbl(h->target()->point()) - pts[size_t(ch.a)]).norm();
          if (h->target()->data() != 1 && dd > fd) fd = dd, far = h->target();
          h = h->next();
        } while (h->source()->data() != 1);
        if (fd >= 0) far->set_data(1), fix = true;
      }
    // Straightened faces must keep positive area.
    for (size_t fi = 0; fi < faces.size(); ++fi) {
      double a = 0;
      const auto& L = faces[fi];
      for (size_t k = 0; k < L.size(); ++k) {
        const Eigen::Vector2d p = pts[size_t(L[k])], q = pts[size_t(L[(k + 1) % L.size()])];
        a += p.x() * q.y() - p.y() * q.x();
      }
      if (0.5 * a <= 1e-6 * d * d) hits.push_back(EP(pts[size_t(L[0])].x(), pts[size_t(L[0])].y()));
    }
    if (hits.empty() && !fix) {
      out.crossings = 0;
      out.form.vertices.resize(Eigen::Index(pts.size()), 2);
      for (size_t i = 0; i < pts.size(); ++i) out.form.vertices.row(Eigen::Index(i)) = pts[i];
      out.form.faces = std::move(faces);
      const size_t n = pts.size();
      out.form.face_loaded.assign(out.form.faces.size(), 1);
      out.form.supported.assign(n, 0);
      out.form.pinned.assign(n, 0);
      out.form.support_z = Eigen::VectorXd::Zero(Eigen::Index(n));
      out.form.load_factor = Eigen::VectorXd::Ones(Eigen::Index(n));
      out.ok = true;
      return out;
    }
    out.crossings = int(hits.size());
    // Keep the most deviating interior vertex of every chain near a hit.
    for (const auto& hp : hits) {
      const Eigen::Vector2d p = dbl(hp);
      for (const auto& ch : chains) {
        if (ch.a == ch.b) continue;
        if (point_segment_distance(p, pts[size_t(ch.a)], pts[size_t(ch.b)]) > 1e-6 * d) continue;
        auto h = ch.first;
        Arr::Vertex_handle far;
        double fd = -1;
        while (h->target()->data() != 1) {
          const double dd = point_segment_distance(dbl(h->target()->point()), pts[size_t(ch.a)], pts[size_t(ch.b)]);
          if (dd > fd) fd = dd, far = h->target();
          h = h->next();
        }
        if (fd >= 0) far->set_data(1), fix = true;
      }
    }
    if (!fix) {
      out.failure = "straightened graph has crossings that keeping chain vertices does not remove";
      return out;
    }
  }
  out.failure = "straightening did not converge";
  return out;
}

}  // namespace masonry::gen::detail
