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

constexpr double kOnCurve = 1e-9;       // × d: a point on an input polyline or at a kept point
constexpr double kMinSegment = 1e-12;   // × d: shorter input segments are skipped
constexpr double kMinStraightArea = 1e-6;  // × d²: a straightened face needs more area than this
constexpr double kHitDistance = 1e-6;   // × d: a crossing point lies on a straightened chain
constexpr int kMaxMergePasses = 10000;  // guards against endless loops
constexpr size_t kMaxChain = 1000000;

bool inside(Arr::Face_const_handle f) { return f->data() == 1; }
Arr::Halfedge_handle canonical(Arr::Halfedge_handle h) { return &*h < &*h->twin() ? h : h->twin(); }

std::vector<const Polygon2*> boundary_loops(const Domain& domain) {
  std::vector<const Polygon2*> loops{&domain.outer};
  for (const auto& h : domain.holes) loops.push_back(&h);
  return loops;
}

// Segments of the boundary loops, the kept curves and the streamlines (simplified to
// simplify_tol first).
std::vector<Seg> input_segments(const std::vector<const Polygon2*>& loops, const std::vector<Polyline2>& keep_curves,
                                const std::vector<Polyline2>& lines, double d, double simplify_tol) {
  std::vector<Seg> segs;
  auto add = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    if ((a - b).norm() > kMinSegment * d) segs.emplace_back(EP(a.x(), a.y()), EP(b.x(), b.y()));
  };
  for (const auto* l : loops)
    for (size_t i = 0; i < l->size(); ++i) add((*l)[i], (*l)[(i + 1) % l->size()]);
  for (const auto& c : keep_curves)
    for (size_t i = 1; i < c.size(); ++i) add(c[i - 1], c[i]);
  std::vector<Eigen::Vector2d> simple;
  for (const auto& l : lines) {
    simplify_into(l, simplify_tol, simple);
    for (size_t i = 1; i < simple.size(); ++i) add(simple[i - 1], simple[i]);
  }
  return segs;
}

// Edge labels by geometry (boundary first, then kept curves, else streamline).
void label_edges(Arr& arr, const std::vector<const Polygon2*>& loops, const std::vector<Polyline2>& keep_curves,
                 double tol) {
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
}

// Face data 1 inside Ω, 0 outside: parity of boundary crossings from the unbounded face.
void mark_inside_faces(Arr& arr) {
  for (auto f = arr.faces_begin(); f != arr.faces_end(); ++f) f->set_data(-1);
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

// Stubs outside the domain.
void remove_outside_stubs(Arr& arr) {
  std::vector<Arr::Halfedge_handle> rm;
  for (auto e = arr.edges_begin(); e != arr.edges_end(); ++e)
    if (e->data() != kBoundary && !inside(e->face()) && !inside(e->twin()->face())) rm.push_back(e);
  for (auto e : rm) arr.remove_edge(e);
}

// Dangling ends and bridges inside the domain (edges with the same face on both sides),
// repeatedly; returns the number of edges removed.
int prune_dangling(Arr& arr) {
  int removed = 0;
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<Arr::Halfedge_handle> rm;
    for (auto e = arr.edges_begin(); e != arr.edges_end(); ++e)
      if (e->data() != kBoundary && e->face() == e->twin()->face()) rm.push_back(e);
    for (auto e : rm) arr.remove_edge(e), ++removed, changed = true;
    std::vector<Arr::Vertex_handle> iso;
    for (auto v = arr.vertices_begin(); v != arr.vertices_end(); ++v)
      if (v->is_isolated()) iso.push_back(v);
    for (auto v : iso) arr.remove_isolated_vertex(v);
  }
  return removed;
}

// The longest streamline edge of f towards another inside face; false when there is none.
bool longest_free_edge(Arr::Face_handle f, Arr::Halfedge_handle* best) {
  double best_len = -1;
  auto c = f->outer_ccb(), h = c;
  do {
    if (h->data() == kStream && inside(h->twin()->face()) && h->twin()->face() != f) {
      const double len = (dbl(h->source()->point()) - dbl(h->target()->point())).norm();
      if (len > best_len) best_len = len, *best = h;
    }
  } while (++h != c);
  return best_len > 0;
}

// Faces below min_area merged into a neighbour through their longest free edge, one at a
// time, pruning after each. Counts go to out.
void merge_small_faces(Arr& arr, double min_area, GraphExtraction& out) {
  for (int pass = 0; pass < kMaxMergePasses; ++pass) {
    bool merged = false;
    for (auto f = arr.faces_begin(); f != arr.faces_end() && !merged; ++f) {
      if (!inside(f) || !f->has_outer_ccb()) continue;
      if (std::abs(ccb_area(f->outer_ccb())) >= min_area) continue;
      Arr::Halfedge_handle best;
      if (longest_free_edge(f, &best)) {
        arr.remove_edge(best);
        ++out.faces_merged;
        merged = true;
      }
    }
    if (!merged) break;
    out.dangling_removed += prune_dangling(arr);
  }
}

bool has_island(const Arr& arr) {
  for (auto f = arr.faces_begin(); f != arr.faces_end(); ++f)
    if (inside(f) && (f->number_of_inner_ccbs() > 0 || !f->has_outer_ccb())) return true;
  return false;
}

// Points whose vertex is always kept: domain corners (turn above the bend threshold) and
// the ends of the kept curves.
std::vector<Eigen::Vector2d> corner_points(const std::vector<const Polygon2*>& loops,
                                           const std::vector<Polyline2>& keep_curves, double bend_keep_deg) {
  std::vector<Eigen::Vector2d> corner_pts;
  for (const auto* l : loops)
    for (size_t i = 0; i < l->size(); ++i) {
      const Eigen::Vector2d a = (*l)[(i + l->size() - 1) % l->size()], p = (*l)[i], b = (*l)[(i + 1) % l->size()];
      const Eigen::Vector2d u = (p - a).normalized(), w = (b - p).normalized();
      if (u.dot(w) < std::cos(bend_keep_deg * M_PI / 180.0)) corner_pts.push_back(p);
    }
  for (const auto& c : keep_curves)
    if (!c.empty()) corner_pts.push_back(c.front()), corner_pts.push_back(c.back());
  return corner_pts;
}

// Straightening of the graph: vertex data 0 dropped, 1 kept (degree != 2, corner, curve end
// or bend), 2 forced; edge chains between kept vertices become straight edges.
class Straightener {
 public:
  Straightener(Arr& arr, std::vector<Eigen::Vector2d> corner_pts, const std::vector<Eigen::Vector2d>& keep_points,
               double tol, double bend_keep_deg)
      : arr_(arr), corner_pts_(std::move(corner_pts)), keep_points_(keep_points), tol_(tol),
        bend_cos_(std::cos(bend_keep_deg * M_PI / 180.0)) {
    for (auto v = arr_.vertices_begin(); v != arr_.vertices_end(); ++v) v->set_data(0);
  }

  struct Chain {
    Arr::Halfedge_handle first;
    int a, b;
  };
  // The straightened graph of the current marking: kept vertices and the chains and faces
  // between them.
  struct Graph {
    std::map<Arr::Vertex_const_handle, int> id;
    std::vector<Eigen::Vector2d> pts;
    std::vector<Chain> chains;
    std::vector<std::vector<int>> faces;
  };

  // Marks the vertices, clears the pending fixes and builds the graph; faces reduced to a lens
  // or a loop get a fix instead of a face.
  Graph build();
  // Remove a streamline chain (merging its two faces), or force its most deviating vertex
  // when the chain lies on the boundary or a constraint curve.
  void fix_chain(Arr::Halfedge_handle first);
  bool has_fixes() const { return !to_remove_.empty() || !to_force_.empty(); }
  // Applies the pending fixes (pruning what a removal leaves dangling).
  void apply_fixes(GraphExtraction& out) {
    for (auto v : to_force_) v->set_data(2), ++out.bends_kept;
    for (auto e : to_remove_) arr_.remove_edge(e), ++out.faces_merged;
    if (!to_remove_.empty()) out.dangling_removed += prune_dangling(arr_);
  }

 private:
  void mark();
  bool is_kept_point(const Eigen::Vector2d& p) const {
    for (const auto& q : keep_points_)
      if ((p - q).norm() <= tol_) return true;
    return false;
  }
  Arr& arr_;
  std::vector<Eigen::Vector2d> corner_pts_;
  const std::vector<Eigen::Vector2d>& keep_points_;
  double tol_, bend_cos_;
  std::set<Arr::Halfedge_handle> to_remove_;
  std::vector<Arr::Vertex_handle> to_force_;
};

void Straightener::mark() {
  for (auto v = arr_.vertices_begin(); v != arr_.vertices_end(); ++v) {
    if (v->data() == 2) continue;
    const Eigen::Vector2d p = dbl(v->point());
    if (v->degree() != 2) {
      v->set_data(1);
      continue;
    }
    bool keep = is_kept_point(p);
    for (const auto& c : corner_pts_) keep = keep || (c - p).norm() <= tol_;
    auto h1 = v->incident_halfedges(), h2 = std::next(h1);
    if (h1->data() != h2->data()) keep = true;
    const Eigen::Vector2d a = dbl(h1->source()->point()), b = dbl(h2->source()->point());
    const Eigen::Vector2d u = (p - a).normalized(), w = (b - p).normalized();
    // Bends are kept on constraint curves only: a bent unsupported vertex of valence 2 on a
    // streamline would be a mechanism of the thrust network.
    if (!keep && u.dot(w) < bend_cos_ && h1->data() == kCurve) keep = true;
    v->set_data(keep ? 1 : 0);
  }
}

void Straightener::fix_chain(Arr::Halfedge_handle first) {
  std::vector<Arr::Halfedge_handle> hs;
  bool stream = true;
  auto h = first;
  do {
    hs.push_back(h);
    stream = stream && h->data() == kStream;
    h = h->next();
  } while (h->source()->data() == 0 && hs.size() < kMaxChain);
  if (stream && inside(first->face()) && inside(first->twin()->face()) && first->face() != first->twin()->face()) {
    for (auto e : hs) to_remove_.insert(canonical(e));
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
  if (fd >= 0) to_force_.push_back(far);
}

Straightener::Graph Straightener::build() {
  mark();
  Graph g;
  for (auto v = arr_.vertices_begin(); v != arr_.vertices_end(); ++v)
    if (v->data() >= 1 && v->degree() > 0) g.id[v] = int(g.pts.size()), g.pts.push_back(dbl(v->point()));
  std::set<Arr::Halfedge_handle> seen;
  to_remove_.clear();
  to_force_.clear();
  for (auto f = arr_.faces_begin(); f != arr_.faces_end(); ++f) {
    if (!inside(f)) continue;
    auto c = f->outer_ccb();
    auto s0 = c;
    size_t guard = 0;
    while (s0->source()->data() == 0 && ++guard < kMaxChain) ++s0;
    std::vector<int> loop;
    std::vector<Arr::Halfedge_handle> starts;
    auto h = s0;
    do {
      if (h->source()->data() >= 1) loop.push_back(g.id.at(h->source())), starts.push_back(h);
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
        g.chains.push_back({starts[k], loop[k], loop[(k + 1) % loop.size()]});
      }
    g.faces.push_back(loop);
  }
  return g;
}

EP exact(const Eigen::Vector2d& p) { return EP(p.x(), p.y()); }

// Crossings of the straightened chains, plus one point per straightened face without
// positive area.
std::vector<EP> straightening_defects(const Straightener::Graph& g, double d) {
  std::vector<Seg> straight;
  for (const auto& ch : g.chains) straight.emplace_back(exact(g.pts[size_t(ch.a)]), exact(g.pts[size_t(ch.b)]));
  std::vector<EP> hits;
  CGAL::compute_intersection_points(straight.begin(), straight.end(), std::back_inserter(hits), false);
  for (size_t fi = 0; fi < g.faces.size(); ++fi) {  // straightened faces keep positive area
    double a = 0;
    const auto& L = g.faces[fi];
    for (size_t k = 0; k < L.size(); ++k) {
      const Eigen::Vector2d p = g.pts[size_t(L[k])], q = g.pts[size_t(L[(k + 1) % L.size()])];
      a += p.x() * q.y() - p.y() * q.x();
    }
    if (0.5 * a <= kMinStraightArea * d * d) hits.push_back(exact(g.pts[size_t(L[0])]));
  }
  return hits;
}

// One chain fix per defect: the first unfixed chain through it.
void fix_defects(Straightener& st, const Straightener::Graph& g, const std::vector<EP>& hits, double d) {
  std::set<size_t> fixed;
  for (const auto& hp : hits) {
    const Eigen::Vector2d p = dbl(hp);
    for (size_t k = 0; k < g.chains.size(); ++k) {
      const auto& ch = g.chains[k];
      if (fixed.count(k) || point_segment_distance(p, g.pts[size_t(ch.a)], g.pts[size_t(ch.b)]) > kHitDistance * d)
        continue;
      fixed.insert(k);
      st.fix_chain(ch.first);
      break;  // one chain per hit
    }
  }
}

// The form diagram of a straightened graph: every face loaded, no supports yet.
FormDiagram to_form_diagram(Straightener::Graph& g) {
  FormDiagram form;
  form.vertices.resize(Eigen::Index(g.pts.size()), 2);
  for (size_t i = 0; i < g.pts.size(); ++i) form.vertices.row(Eigen::Index(i)) = g.pts[i];
  form.faces = std::move(g.faces);
  const size_t n = g.pts.size();
  form.face_loaded.assign(form.faces.size(), 1);
  form.supported.assign(n, 0);
  form.pinned.assign(n, 0);
  form.support_z = Eigen::VectorXd::Zero(Eigen::Index(n));
  form.load_factor = Eigen::VectorXd::Ones(Eigen::Index(n));
  return form;
}

// Straightens the chains between kept vertices until no straight edge crosses another and
// every face keeps positive area: streamline chains at fault are removed, others get their
// most deviating vertex forced.
void straighten(Straightener& st, double d, int max_iterations, GraphExtraction& out) {
  for (int iter = 0; iter < max_iterations; ++iter) {
    Straightener::Graph g = st.build();
    if (!st.has_fixes()) {
      const std::vector<EP> hits = straightening_defects(g, d);
      if (hits.empty()) {
        out.crossings = 0;
        out.form = to_form_diagram(g);
        out.ok = true;
        return;
      }
      out.crossings = int(hits.size());
      fix_defects(st, g, hits, d);
      if (!st.has_fixes()) {
        out.failure = "straightened graph has crossings that no chain fix removes";
        return;
      }
    }
    st.apply_fixes(out);
  }
  out.failure = "straightening did not converge";
}

}  // namespace

GraphExtraction extract_planar_graph(const Domain& domain, const std::vector<Polyline2>& lines,
                                     const std::vector<Polyline2>& keep_curves,
                                     const std::vector<Eigen::Vector2d>& keep_points, double d,
                                     const RemeshOptions& o) {
  GraphExtraction out;
  const double tol = kOnCurve * d;
  const std::vector<const Polygon2*> loops = boundary_loops(domain);
  const std::vector<Seg> segs = input_segments(loops, keep_curves, lines, d, o.simplify_tolerance * d);
  Arr arr;
  CGAL::insert(arr, segs.begin(), segs.end());
  label_edges(arr, loops, keep_curves, tol);
  mark_inside_faces(arr);
  remove_outside_stubs(arr);
  out.dangling_removed += prune_dangling(arr);
  merge_small_faces(arr, o.min_face_area * d * d, out);
  if (has_island(arr)) {
    out.failure = "a face of the graph encloses an island (a hole or curve not reached by the streamlines)";
    return out;
  }
  Straightener st(arr, corner_points(loops, keep_curves, o.bend_keep_deg), keep_points, tol, o.bend_keep_deg);
  straighten(st, d, o.max_straighten_iterations, out);
  return out;
}

}  // namespace masonry::gen::detail
