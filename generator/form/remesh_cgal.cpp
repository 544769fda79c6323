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

#include "generator/form/remesh.h"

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
  // Vertex data: 0 dropped, 1 kept (degree != 2, corner, curve end or bend), 2 forced.
  for (auto v = arr.vertices_begin(); v != arr.vertices_end(); ++v) v->set_data(0);
  auto mark = [&]() {
    for (auto v = arr.vertices_begin(); v != arr.vertices_end(); ++v) {
      if (v->data() == 2) continue;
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
      // Bends are kept on constraint curves only: a bent unsupported vertex of valence 2 on a
      // streamline would be a mechanism of the thrust network.
      if (!keep && u.dot(w) < bend_cos && h1->data() == kCurve) keep = true;
      v->set_data(keep ? 1 : 0);
    }
  };
  auto canonical = [](Arr::Halfedge_handle h) { return &*h < &*h->twin() ? h : h->twin(); };
  // Remove a streamline chain (merging its two faces), or force its most deviating vertex
  // when the chain lies on the boundary or a constraint curve.
  std::set<Arr::Halfedge_handle> to_remove;
  std::vector<Arr::Vertex_handle> to_force;
  auto fix_chain = [&](Arr::Halfedge_handle first) {
    std::vector<Arr::Halfedge_handle> hs;
    bool stream = true;
    auto h = first;
    do {
      hs.push_back(h);
      stream = stream && h->data() == kStream;
      h = h->next();
    } while (h->source()->data() == 0 && hs.size() < 1000000);
    if (stream && inside(first->face()) && inside(first->twin()->face()) && first->face() != first->twin()->face()) {
      for (auto e : hs) to_remove.insert(canonical(e));
      return;
    }
    const Eigen::Vector2d a = dbl(first->source()->point()), b = dbl(hs.back()->target()->point());
    Arr::Vertex_handle far;
    double fd = -1;
    for (size_t k = 0; k + 1 < hs.size(); ++k) {
      const Eigen::Vector2d p = dbl(hs[k]->target()->point());
      const double dd = (a - b).norm() > 0 ? point_segment_distance(p, a, b) : (p - a).norm();
      if (dd > fd) fd = dd, far = hs[k]->target();
    }
    if (fd >= 0) to_force.push_back(far);
  };
  for (int iter = 0; iter < 200; ++iter) {
    mark();
    std::map<Arr::Vertex_const_handle, int> id;
    std::vector<Eigen::Vector2d> pts;
    for (auto v = arr.vertices_begin(); v != arr.vertices_end(); ++v)
      if (v->data() >= 1 && v->degree() > 0) id[v] = int(pts.size()), pts.push_back(dbl(v->point()));
    struct Chain {
      Arr::Halfedge_handle first;
      int a, b;
    };
    std::vector<Chain> chains;
    std::set<Arr::Halfedge_handle> seen;
    std::vector<std::vector<int>> faces;
    to_remove.clear();
    to_force.clear();
    for (auto f = arr.faces_begin(); f != arr.faces_end(); ++f) {
      if (!inside(f)) continue;
      auto c = f->outer_ccb();
      auto s0 = c;
      int guard = 0;
      while (s0->source()->data() == 0 && ++guard < 1000000) ++s0;
      std::vector<int> loop;
      std::vector<Arr::Halfedge_handle> starts;
      auto h = s0;
      do {
        if (h->source()->data() >= 1) loop.push_back(id.at(h->source())), starts.push_back(h);
      } while (++h != s0);
      if (starts.empty()) starts.push_back(s0);
      if (loop.size() < 3) {  // a lens or a loop: merge it away or keep a vertex
        Arr::Halfedge_handle pick = starts[0];
        for (auto st : starts)
          if (st->data() == kStream) pick = st;
        fix_chain(pick);
        continue;
      }
      for (size_t k = 0; k < starts.size(); ++k)
        if (!seen.count(canonical(starts[k]))) {
          seen.insert(canonical(starts[k]));
          chains.push_back({starts[k], loop[k], loop[(k + 1) % loop.size()]});
        }
      faces.push_back(loop);
    }
    if (to_remove.empty() && to_force.empty()) {
      std::vector<Seg> straight;
      for (const auto& ch : chains)
        straight.emplace_back(EP(pts[size_t(ch.a)].x(), pts[size_t(ch.a)].y()), EP(pts[size_t(ch.b)].x(), pts[size_t(ch.b)].y()));
      std::vector<EP> hits;
      CGAL::compute_intersection_points(straight.begin(), straight.end(), std::back_inserter(hits), false);
      for (size_t fi = 0; fi < faces.size(); ++fi) {  // straightened faces keep positive area
        double a = 0;
        const auto& L = faces[fi];
        for (size_t k = 0; k < L.size(); ++k) {
          const Eigen::Vector2d p = pts[size_t(L[k])], q = pts[size_t(L[(k + 1) % L.size()])];
          a += p.x() * q.y() - p.y() * q.x();
        }
        if (0.5 * a <= 1e-6 * d * d) hits.push_back(EP(pts[size_t(L[0])].x(), pts[size_t(L[0])].y()));
      }
      if (hits.empty()) {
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
      std::set<size_t> fixed;
      for (const auto& hp : hits) {
        const Eigen::Vector2d p = dbl(hp);
        for (size_t k = 0; k < chains.size(); ++k) {
          const auto& ch = chains[k];
          if (fixed.count(k) || point_segment_distance(p, pts[size_t(ch.a)], pts[size_t(ch.b)]) > 1e-6 * d) continue;
          fixed.insert(k);
          fix_chain(ch.first);
          break;  // one chain per hit
        }
      }
      if (to_remove.empty() && to_force.empty()) {
        out.failure = "straightened graph has crossings that no chain fix removes";
        return out;
      }
    }
    for (auto v : to_force) v->set_data(2), ++out.bends_kept;
    for (auto e : to_remove) arr.remove_edge(e), ++out.faces_merged;
    if (!to_remove.empty()) prune();
  }
  out.failure = "straightening did not converge";
  return out;
}

}  // namespace masonry::gen::detail
