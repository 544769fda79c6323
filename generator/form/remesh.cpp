#include "generator/form/remesh.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>

#include "generator/core/errors.h"
#include "generator/form/streamlines.h"

namespace masonry::gen {
namespace {

using detail::MeshLocator;

constexpr double kOnCurve = 1e-9;  // × d: a vertex on a domain corner, the boundary, a curve or a point

double angle_deg(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return std::atan2(std::abs(a.x() * b.y() - a.y() * b.x()), a.dot(b)) * 180.0 / M_PI;
}

RemeshMetrics graph_metrics(const FormDiagram& f, const DomainMesh& mesh, const CrossField& field, const MeshLocator& loc,
                            double d, const std::vector<Eigen::Vector2d>& corners) {
  RemeshMetrics m;
  const int n = int(f.vertices.rows());
  m.vertices = n;
  m.faces = int(f.faces.size());
  std::map<std::pair<int, int>, int> count;
  for (const auto& face : f.faces) {
    m.face_degree_histogram[int(face.size())]++;
    for (size_t k = 0; k < face.size(); ++k) {
      const int a = face[k], b = face[(k + 1) % face.size()];
      count[{std::min(a, b), std::max(a, b)}]++;
    }
  }
  m.edges = int(count.size());
  m.quad_fraction = m.faces ? double(m.face_degree_histogram[4]) / m.faces : 0.0;
  std::vector<int> valence(size_t(n), 0);
  std::vector<char> boundary(size_t(n), 0);
  std::vector<double> dev;
  double min_len = std::numeric_limits<double>::infinity();
  int hint = 0;
  for (const auto& [e, c] : count) {
    valence[size_t(e.first)]++, valence[size_t(e.second)]++;
    const Eigen::Vector2d a = f.vertices.row(e.first), b = f.vertices.row(e.second);
    min_len = std::min(min_len, (b - a).norm());
    if (c == 1) {
      boundary[size_t(e.first)] = boundary[size_t(e.second)] = 1;
      continue;
    }
    Eigen::Vector3d w;
    const int t = loc.locate(0.5 * (a + b), hint, &w);
    if (t < 0) continue;
    double ang;
    interpolate_cross(mesh, field, t, w, &ang);
    dev.push_back(cross_deviation(std::atan2(b.y() - a.y(), b.x() - a.x()), ang) * 180.0 / M_PI);
  }
  for (int v = 0; v < n; ++v) {
    bool corner = false;
    for (const auto& c : corners) corner = corner || (c - f.vertices.row(v).transpose()).norm() < kOnCurve * d;
    if (corner) continue;
    if (boundary[size_t(v)] ? valence[size_t(v)] != 3 : valence[size_t(v)] != 4) ++m.irregular_vertices;
  }
  std::sort(dev.begin(), dev.end());
  m.alignment.edges = int(dev.size());
  if (!dev.empty()) {
    double s = 0;
    for (double x : dev) s += x;
    m.alignment.mean_deg = s / double(dev.size());
    m.alignment.p95_deg = dev[std::min(dev.size() - 1, size_t(0.95 * double(dev.size())))];
    m.alignment.max_deg = dev.back();
  }
  double min_angle = 180.0;
  for (const auto& face : f.faces)
    for (size_t k = 0; k < face.size(); ++k) {
      const Eigen::Vector2d p = f.vertices.row(face[k]), a = f.vertices.row(face[(k + face.size() - 1) % face.size()]),
                            b = f.vertices.row(face[(k + 1) % face.size()]);
      min_angle = std::min(min_angle, angle_deg(a - p, b - p));
    }
  m.min_corner_angle_deg = min_angle;
  m.min_edge_length_rel = min_len / d;
  return m;
}

// Vertices the relaxation must not move: on the boundary, a constraint curve or a point support.
bool fixed_vertex(const Eigen::Vector2d& p, const Domain& domain, const RemeshCurves& curves, double tol) {
  if (boundary_distance(domain.outer, p) <= tol) return true;
  for (const auto& h : domain.holes)
    if (boundary_distance(h, p) <= tol) return true;
  for (const auto& c : curves.polylines)
    if (c.size() >= 2 && polyline_distance(c, p) <= tol) return true;
  for (const auto& q : curves.points)
    if ((q - p).norm() <= tol) return true;
  return false;
}

// Interior vertices of valence 3 with two edges within `collinear_deg` of collinear: each
// gets the centroid of its neighbours as target. Returns their number.
int t_junction_targets(const FormDiagram& f, const Domain& domain, const RemeshCurves& curves, double d,
                       double collinear_deg, Eigen::MatrixX2d& target) {
  const int n = int(f.vertices.rows());
  std::vector<std::set<int>> adj(static_cast<size_t>(n));
  for (const auto& face : f.faces)
    for (size_t k = 0; k < face.size(); ++k) {
      const int a = face[k], b = face[(k + 1) % face.size()];
      adj[size_t(a)].insert(b), adj[size_t(b)].insert(a);
    }
  const double tol = kOnCurve * d;
  const double cos_lim = std::cos((180.0 - collinear_deg) * M_PI / 180.0);
  target = f.vertices;
  int moved = 0;
  for (int v = 0; v < n; ++v) {
    if (adj[size_t(v)].size() != 3) continue;
    const Eigen::Vector2d p = f.vertices.row(v);
    if (fixed_vertex(p, domain, curves, tol)) continue;
    std::vector<Eigen::Vector2d> e;
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (int u : adj[size_t(v)]) e.push_back((f.vertices.row(u).transpose() - p).normalized()), c += f.vertices.row(u).transpose();
    bool t = false;
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j) t = t || e[size_t(i)].dot(e[size_t(j)]) < cos_lim;
    if (!t) continue;
    target.row(v) = c / 3.0;
    ++moved;
  }
  return moved;
}

// Interior vertices of valence 3 with two nearly collinear edges (T-junctions left where a
// streamline was trimmed) force zero thrust in their stem. Moving each towards the centroid of
// its neighbours turns it into a Y that can carry compression in all three edges. Boundary,
// curve and point vertices stay. The move (o.t_junction_move of the way) is halved once if the
// graph becomes invalid, then undone. Returns the number of vertices moved.
int relax_t_junctions(FormDiagram& f, const Domain& domain, const RemeshCurves& curves, double d,
                      const RemeshOptions& o) {
  const int n = int(f.vertices.rows());
  Eigen::MatrixX2d target;
  const int moved = t_junction_targets(f, domain, curves, d, o.t_junction_collinear_deg, target);
  if (!moved) return 0;
  const Eigen::MatrixX2d orig = f.vertices;
  for (double lambda : {o.t_junction_move, 0.5 * o.t_junction_move}) {  // a kink of ~11° (6°) at each former T
    f.vertices = orig + lambda * (target - orig);
    FormDiagram check = f;
    check.supported.assign(size_t(n), 1);  // validity of the embedding only
    try {
      prepare_form_diagram(check, "t-junction relaxation");
      return moved;
    } catch (const InvalidInput&) {
    }
  }
  f.vertices = orig;
  return 0;
}

// Quad grid of spacing d: V ≈ A/d² + P/(2d), solved for d at V = N.
double spacing_for_vertex_count(const Domain& domain, int N) {
  const double A = domain_area(domain), P = domain_perimeter(domain);
  return (0.5 * P + std::sqrt(0.25 * P * P + 4.0 * N * A)) / (2.0 * N);
}

// The counters of an accepted attempt (the geometry metrics come once, at the end).
RemeshMetrics attempt_metrics(const detail::GraphExtraction& g, size_t streamlines, double d) {
  RemeshMetrics m;
  m.crossings = g.crossings;
  m.dangling_removed = g.dangling_removed;
  m.faces_merged = g.faces_merged;
  m.bends_kept = g.bends_kept;
  m.streamlines = int(streamlines);
  m.spacing = d;
  return m;
}

// Bracketing search on the spacing d. V ~ d^-2: scale by sqrt(V/N) until the target is
// bracketed, then bisect (the count is quantised on near-regular domains, so the secant alone
// can oscillate).
struct SpacingSearch {
  double d_dense = 0.0, d_sparse = std::numeric_limits<double>::infinity();
  double next(double d, int nv, int N) {
    if (nv > N) d_dense = std::max(d_dense, d);
    else d_sparse = std::min(d_sparse, d);
    if (d_dense > 0 && std::isfinite(d_sparse)) return std::sqrt(d_dense * d_sparse);
    return d * std::pow(double(nv) / N, 0.5);
  }
};

}  // namespace

RemeshResult remesh_field_aligned(const DomainMesh& mesh, const CrossField& field, const Domain& domain,
                                  const RemeshCurves& curves, const RemeshOptions& o, const std::string& where) {
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
  const auto t0 = Clock::now();
  const MeshLocator loc(mesh);
  const int N = std::max(4, o.target_vertices);
  double d = o.spacing > 0 ? o.spacing : spacing_for_vertex_count(domain, N);
  std::vector<Eigen::Vector2d> corners(domain.outer.begin(), domain.outer.end());
  for (const auto& h : domain.holes) corners.insert(corners.end(), h.begin(), h.end());
  RemeshResult best;
  double best_err = std::numeric_limits<double>::infinity();
  std::string failure;
  double t_trace = 0, t_arr = 0;
  int attempts = 0;
  SpacingSearch search;
  for (int attempt = 0; attempt < std::max(1, o.max_attempts); ++attempt) {
    ++attempts;
    const auto ta = Clock::now();
    std::vector<Polyline2> lines = detail::trace_streamlines(mesh, field, domain, curves, o, loc, d);
    const auto tb = Clock::now();
    detail::GraphExtraction g = detail::extract_planar_graph(domain, lines, curves.polylines, curves.points, d, o);
    const auto tc = Clock::now();
    t_trace += seconds(ta, tb);
    t_arr += seconds(tb, tc);
    if (!g.ok) {
      failure = g.failure;
      if (std::getenv("MASONRY_DEBUG_REMESH")) std::fprintf(stderr, "remesh attempt %d: d %.5f failed: %s\n", attempt, d, failure.c_str());
      d *= o.failure_shrink;
      continue;
    }
    const int nv = int(g.form.vertices.rows());
    if (std::getenv("MASONRY_DEBUG_REMESH")) std::fprintf(stderr, "remesh attempt %d: d %.5f -> %d vertices\n", attempt, d, nv);
    const double err = std::abs(double(nv) / N - 1.0);
    if (err < best_err) {
      best_err = err;
      best.form = std::move(g.form);
      best.metrics = attempt_metrics(g, lines.size(), d);
      best.streamlines = std::move(lines);
    }
    if (o.spacing > 0 || err <= o.tolerance) break;
    d = search.next(d, nv, N);
  }
  if (!std::isfinite(best_err))
    throw InvalidInput(where + ": no valid form diagram at this resolution (" + failure +
                       "); the domain may be too thin for the requested vertex count");
  const int relaxed = relax_t_junctions(best.form, domain, curves, best.metrics.spacing, o);
  RemeshMetrics m = graph_metrics(best.form, mesh, field, loc, best.metrics.spacing, corners);
  m.t_junctions_relaxed = relaxed;
  m.crossings = best.metrics.crossings;
  m.dangling_removed = best.metrics.dangling_removed;
  m.faces_merged = best.metrics.faces_merged;
  m.bends_kept = best.metrics.bends_kept;
  m.streamlines = best.metrics.streamlines;
  m.spacing = best.metrics.spacing;
  m.attempts = attempts;
  m.time_trace_s = t_trace;
  m.time_arrangement_s = t_arr;
  m.time_s = seconds(t0, Clock::now());
  best.metrics = m;
  return best;
}

}  // namespace masonry::gen
