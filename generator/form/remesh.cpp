#include "generator/form/remesh.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <set>
#include <unordered_map>

#include "generator/core/errors.h"

namespace masonry::gen {
namespace {

std::int64_t ekey(int a, int b) { return (std::int64_t(a) << 32) | std::uint32_t(b); }

// Point location in the domain mesh: walk from a hint, uniform grid as fallback.
class Locator {
 public:
  explicit Locator(const DomainMesh& m) : m_(m) {
    const Eigen::Index nf = m.F.rows();
    nbr_.assign(size_t(nf) * 3, -1);
    std::unordered_map<std::int64_t, int> dir;
    dir.reserve(size_t(nf) * 3);
    for (Eigen::Index f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) dir[ekey(m.F(f, (k + 1) % 3), m.F(f, (k + 2) % 3))] = int(f);
    for (Eigen::Index f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) {
        auto it = dir.find(ekey(m.F(f, (k + 2) % 3), m.F(f, (k + 1) % 3)));
        if (it != dir.end()) nbr_[size_t(f) * 3 + size_t(k)] = it->second;
      }
    lo_ = m.V.colwise().minCoeff().transpose();
    hi_ = m.V.colwise().maxCoeff().transpose();
    n_ = std::max(1, int(std::sqrt(double(nf) / 2.0)));
    cell_ = (hi_ - lo_) / n_ + Eigen::Vector2d::Constant(1e-12);
    cells_.assign(size_t(n_) * size_t(n_), {});
    for (Eigen::Index f = 0; f < nf; ++f) {
      Eigen::Vector2d a = m.V.row(m.F(f, 0)), b = a;
      for (int k = 1; k < 3; ++k) a = a.cwiseMin(m.V.row(m.F(f, k)).transpose()), b = b.cwiseMax(m.V.row(m.F(f, k)).transpose());
      const auto [i0, j0] = cell(a);
      const auto [i1, j1] = cell(b);
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) cells_[size_t(j) * size_t(n_) + size_t(i)].push_back(int(f));
    }
  }
  Eigen::Vector3d bary(int f, const Eigen::Vector2d& p) const {
    const Eigen::Vector2d a = m_.V.row(m_.F(f, 0)), b = m_.V.row(m_.F(f, 1)), c = m_.V.row(m_.F(f, 2));
    const double det = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    const double l1 = ((p - a).x() * (c - a).y() - (p - a).y() * (c - a).x()) / det;
    const double l2 = ((b - a).x() * (p - a).y() - (b - a).y() * (p - a).x()) / det;
    return {1 - l1 - l2, l1, l2};
  }
  // Triangle containing p (or -1); `hint` is updated.
  int locate(const Eigen::Vector2d& p, int& hint, Eigen::Vector3d* w) const {
    constexpr double eps = -1e-12;
    int f = hint;
    for (int step = 0; f >= 0 && step < 64; ++step) {
      const Eigen::Vector3d l = bary(f, p);
      int k;
      const double mn = l.minCoeff(&k);
      if (mn >= eps) {
        hint = f;
        *w = l;
        return f;
      }
      f = nbr_[size_t(f) * 3 + size_t(k)];
    }
    if (p.x() < lo_.x() || p.y() < lo_.y() || p.x() > hi_.x() || p.y() > hi_.y()) return -1;
    const auto [i, j] = cell(p);
    for (int g : cells_[size_t(j) * size_t(n_) + size_t(i)]) {
      const Eigen::Vector3d l = bary(g, p);
      if (l.minCoeff() >= eps) {
        hint = g;
        *w = l;
        return g;
      }
    }
    return -1;
  }

 private:
  std::pair<int, int> cell(const Eigen::Vector2d& p) const {
    const int i = std::clamp(int((p.x() - lo_.x()) / cell_.x()), 0, n_ - 1);
    const int j = std::clamp(int((p.y() - lo_.y()) / cell_.y()), 0, n_ - 1);
    return {i, j};
  }
  const DomainMesh& m_;
  std::vector<int> nbr_;
  Eigen::Vector2d lo_, hi_, cell_;
  int n_ = 1;
  std::vector<std::vector<int>> cells_;
};

struct Sample {
  Eigen::Vector2d p, dir;
  int line;
  double arc;
  bool curve;
};

class SampleGrid {
 public:
  // `sparse`: cells in a hash map (cheap to create for one streamline).
  SampleGrid(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double cell, bool sparse = false)
      : lo_(lo), cell_(cell), sparse_(sparse) {
    nx_ = std::max(1, int((hi.x() - lo.x()) / cell) + 1);
    ny_ = std::max(1, int((hi.y() - lo.y()) / cell) + 1);
    if (!sparse_) cells_.assign(size_t(nx_) * size_t(ny_), {});
  }
  void add(const Sample& s) {
    if (sparse_) sparse_cells_[index(s.p)].push_back(samples_.size());
    else cells_[index(s.p)].push_back(samples_.size());
    samples_.push_back(s);
  }
  // No sample within r that is parallel to dir (within 45°, 30° for curves), ignoring samples
  // of `line` closer than `gap` in arc length.
  bool clear(const Eigen::Vector2d& p, const Eigen::Vector2d& dir, double r, int line, double arc, double gap) const {
    const int ci = std::clamp(int((p.x() - lo_.x()) / cell_), 0, nx_ - 1), cj = std::clamp(int((p.y() - lo_.y()) / cell_), 0, ny_ - 1);
    const int reach = int(std::ceil(r / cell_));
    for (int j = std::max(0, cj - reach); j <= std::min(ny_ - 1, cj + reach); ++j)
      for (int i = std::max(0, ci - reach); i <= std::min(nx_ - 1, ci + reach); ++i)
        for (size_t k : cell_list(size_t(j) * size_t(nx_) + size_t(i))) {
          const Sample& s = samples_[k];
          if ((s.p - p).squaredNorm() >= r * r) continue;
          if (s.line == line && std::abs(s.arc - arc) < gap) continue;
          const double c = std::abs(s.dir.dot(dir));
          if (c > (s.curve ? 0.866 : 0.7071)) return false;
        }
    return true;
  }

 private:
  size_t index(const Eigen::Vector2d& p) const {
    const int i = std::clamp(int((p.x() - lo_.x()) / cell_), 0, nx_ - 1), j = std::clamp(int((p.y() - lo_.y()) / cell_), 0, ny_ - 1);
    return size_t(j) * size_t(nx_) + size_t(i);
  }
  const std::vector<size_t>& cell_list(size_t c) const {
    static const std::vector<size_t> empty;
    if (!sparse_) return cells_[c];
    auto it = sparse_cells_.find(c);
    return it == sparse_cells_.end() ? empty : it->second;
  }
  Eigen::Vector2d lo_;
  double cell_;
  bool sparse_ = false;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<size_t>> cells_;
  std::unordered_map<size_t, std::vector<size_t>> sparse_cells_;
  std::vector<Sample> samples_;
};

struct Tracer {
  const DomainMesh& mesh;
  const CrossField& field;
  const Domain& domain;
  const RemeshOptions& o;
  const Locator& loc;
  double d;

  // Cross direction at p closest to `ref`; false outside the mesh or near a cone.
  bool direction(const Eigen::Vector2d& p, const Eigen::Vector2d& ref, int& hint, Eigen::Vector2d* out,
                 double min_mag) const {
    Eigen::Vector3d w;
    const int t = loc.locate(p, hint, &w);
    if (t < 0) return false;
    double a;
    const double mag = interpolate_cross(mesh, field, t, w, &a);
    if (mag < min_mag) return false;
    Eigen::Vector2d best(std::cos(a), std::sin(a));
    double bd = best.dot(ref);
    for (int k = 1; k < 4; ++k) {
      const Eigen::Vector2d c(std::cos(a + k * M_PI / 2), std::sin(a + k * M_PI / 2));
      if (c.dot(ref) > bd) bd = c.dot(ref), best = c;
    }
    *out = best;
    return true;
  }
  bool inside(const Eigen::Vector2d& p, int& hint) const {
    Eigen::Vector3d w;
    return loc.locate(p, hint, &w) >= 0;
  }

  // One half of a streamline from `seed` along `dir0`; `own` holds this line's samples so far
  // (the line must not run along itself).
  std::vector<Eigen::Vector2d> half(const Eigen::Vector2d& seed, const Eigen::Vector2d& dir0, const SampleGrid& g,
                                    SampleGrid& own, int line, double arc0, double sign, bool forced_start) const {
    std::vector<Eigen::Vector2d> pts;
    Eigen::Vector2d p = seed, dir = dir0;
    int hint = 0;
    if (!inside(p, hint)) return pts;
    const double h = o.step * d;
    const double stop = o.stop_separation * d;
    const int max_steps = int(200.0 * (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm() / d / o.step);
    double arc = arc0;
    for (int s = 0; s < max_steps; ++s) {
      Eigen::Vector2d k1, k2;
      int hh = hint;
      if (!direction(p, dir, hh, &k1, o.singular_stop)) break;
      const Eigen::Vector2d mid = p + 0.5 * h * k1;
      int hm = hh;
      Eigen::Vector2d q;
      if (!direction(mid, k1, hm, &k2, o.singular_stop)) {
        if (!inside(mid, hm)) k2 = k1;
        else break;
      }
      q = p + h * k2;
      int hq = hm;
      if (!inside(q, hq)) {  // leave the domain: end just beyond the boundary crossing
        double lo = 0, hi = 1;
        for (int it = 0; it < 30; ++it) {
          const double m = 0.5 * (lo + hi);
          int hb = hh;
          (inside(p + m * (q - p), hb) ? lo : hi) = m;
        }
        pts.push_back(p + hi * (q - p) + 0.02 * d * k2);
        break;
      }
      arc += sign * h;
      const bool near_start = forced_start && std::abs(arc - arc0) < stop;
      if (!near_start && !g.clear(q, k2, stop, line, arc, 3.0 * d)) break;
      if (!own.clear(q, k2, stop, line, arc, 3.0 * d)) break;
      own.add({q, k2, line, arc, false});
      pts.push_back(q);
      p = q;
      dir = k2;
      hint = hq;
    }
    return pts;
  }
};

double polyline_length(const Polyline2& l) {
  double s = 0;
  for (size_t i = 1; i < l.size(); ++i) s += (l[i] - l[i - 1]).norm();
  return s;
}

struct Seed {
  Eigen::Vector2d p, dir;
  bool forced;
};

std::vector<Polyline2> trace_streamlines(const DomainMesh& mesh, const CrossField& field, const Domain& domain,
                                         const RemeshCurves& curves, const RemeshOptions& o, const Locator& loc,
                                         double d) {
  const Eigen::Vector2d lo = mesh.V.colwise().minCoeff().transpose(), hi = mesh.V.colwise().maxCoeff().transpose();
  SampleGrid grid(lo, hi, std::max(d * 0.5, 1e-12));
  Tracer tr{mesh, field, domain, o, loc, d};
  std::deque<Seed> queue;
  int curve_id = -1;
  // Boundary loops and curves: samples (with their tangents) and seeds on both sides.
  auto add_curve = [&](const Polyline2& pts, bool closed) {
    const int id = curve_id--;
    double arc = 0;
    const size_t ne = closed ? pts.size() : pts.size() - 1;
    for (size_t i = 0; i < ne; ++i) {
      const Eigen::Vector2d a = pts[i], b = pts[(i + 1) % pts.size()];
      const double len = (b - a).norm();
      if (len <= 0) continue;
      const Eigen::Vector2d t = (b - a) / len, n(-t.y(), t.x());
      const int ns = std::max(1, int(std::ceil(len / (0.25 * d))));
      for (int k = 0; k < ns; ++k) grid.add({a + (b - a) * (double(k) / ns), t, id, arc + len * k / ns, true});
      const int nseed = std::max(1, int(std::lround(len / d)));
      for (int k = 0; k <= nseed; ++k) {
        if (k == nseed && (closed || i + 1 < ne)) continue;
        const Eigen::Vector2d q = a + (b - a) * (double(k) / nseed);
        for (double side : {1.0, -1.0}) {
          queue.push_back({q + side * 1e-6 * d * n, side * n, false});
          queue.push_back({q + side * d * n, t, false});
        }
      }
      arc += len;
    }
    if (!closed) grid.add({pts.back(), (pts.back() - pts[pts.size() - 2]).normalized(), id, arc, true});
  };
  add_curve(domain.outer, true);
  for (const auto& h : domain.holes) add_curve(h, true);
  for (const auto& c : curves.polylines)
    if (c.size() >= 2) add_curve(c, false);
  for (const auto& p : curves.points) {
    int hint = 0;
    Eigen::Vector2d dir;
    if (!tr.direction(p, Eigen::Vector2d(1, 0), hint, &dir, 0.0)) continue;
    for (int k = 0; k < 4; ++k) {
      queue.push_front({p, dir, true});
      dir = Eigen::Vector2d(-dir.y(), dir.x());
    }
  }
  std::vector<Polyline2> lines;
  const double seed_r = o.seed_separation * d;
  int line_id = 0;
  while (!queue.empty()) {
    Seed s = queue.front();
    queue.pop_front();
    int hint = 0;
    Eigen::Vector2d dir;
    if (!tr.direction(s.p, s.dir, hint, &dir, o.singular_stop)) continue;
    if (!s.forced && !grid.clear(s.p, dir, seed_r, -1000000, 0, 0)) continue;
    const int id = line_id++;
    SampleGrid own(lo, hi, std::max(d * 0.5, 1e-12), true);
    own.add({s.p, dir, id, 0.0, false});
    std::vector<Eigen::Vector2d> fwd = tr.half(s.p, dir, grid, own, id, 0.0, 1.0, s.forced);
    std::vector<Eigen::Vector2d> bwd =
        s.forced ? std::vector<Eigen::Vector2d>{} : tr.half(s.p, -dir, grid, own, id, 0.0, -1.0, false);
    Polyline2 line(bwd.rbegin(), bwd.rend());
    line.push_back(s.p);
    line.insert(line.end(), fwd.begin(), fwd.end());
    if (line.size() < 2 || (!s.forced && polyline_length(line) < d)) continue;
    double arc = -o.step * d * double(bwd.size());
    double next_seed = 0;
    for (size_t i = 0; i < line.size(); ++i) {
      const Eigen::Vector2d t = (line[std::min(i + 1, line.size() - 1)] - line[i == 0 ? 0 : i - 1]).normalized();
      grid.add({line[i], t, id, arc, false});
      if (i == 0 || arc >= next_seed) {
        const Eigen::Vector2d n(-t.y(), t.x());
        queue.push_back({line[i] + d * n, t, false});
        queue.push_back({line[i] - d * n, t, false});
        queue.push_back({line[i], n, false});
        next_seed = arc + d;
      }
      if (i + 1 < line.size()) arc += (line[i + 1] - line[i]).norm();
    }
    lines.push_back(std::move(line));
  }
  return lines;
}

double angle_deg(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return std::atan2(std::abs(a.x() * b.y() - a.y() * b.x()), a.dot(b)) * 180.0 / M_PI;
}

RemeshMetrics graph_metrics(const FormDiagram& f, const DomainMesh& mesh, const CrossField& field, const Locator& loc,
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
    for (const auto& c : corners) corner = corner || (c - f.vertices.row(v).transpose()).norm() < 1e-9 * d;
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

// Interior vertices of valence 3 with two nearly collinear edges (T-junctions left where a
// streamline was trimmed) force zero thrust in their stem. Moving each towards the centroid of
// its neighbours turns it into a Y that can carry compression in all three edges. Boundary,
// curve and point vertices stay. Returns the number of vertices moved (validity is checked by
// the caller; the move is halved until the graph is valid, or undone).
int relax_t_junctions(FormDiagram& f, const Domain& domain, const RemeshCurves& curves, double d,
                      double collinear_deg = 20.0) {
  const int n = int(f.vertices.rows());
  std::vector<std::set<int>> adj(static_cast<size_t>(n));
  for (const auto& face : f.faces)
    for (size_t k = 0; k < face.size(); ++k) {
      const int a = face[k], b = face[(k + 1) % face.size()];
      adj[size_t(a)].insert(b), adj[size_t(b)].insert(a);
    }
  const double tol = 1e-9 * d;
  auto fixed = [&](const Eigen::Vector2d& p) {
    if (boundary_distance(domain.outer, p) <= tol) return true;
    for (const auto& h : domain.holes)
      if (boundary_distance(h, p) <= tol) return true;
    for (const auto& c : curves.polylines)
      if (c.size() >= 2 && polyline_distance(c, p) <= tol) return true;
    for (const auto& q : curves.points)
      if ((q - p).norm() <= tol) return true;
    return false;
  };
  const double cos_lim = std::cos((180.0 - collinear_deg) * M_PI / 180.0);
  Eigen::MatrixX2d target = f.vertices;
  int moved = 0;
  for (int v = 0; v < n; ++v) {
    if (adj[size_t(v)].size() != 3) continue;
    const Eigen::Vector2d p = f.vertices.row(v);
    if (fixed(p)) continue;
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
  if (!moved) return 0;
  const Eigen::MatrixX2d orig = f.vertices;
  for (double lambda : {0.3, 0.15}) {  // a kink of ~11° (6°) at each former T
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

}  // namespace

RemeshResult remesh_field_aligned(const DomainMesh& mesh, const CrossField& field, const Domain& domain,
                                  const RemeshCurves& curves, const RemeshOptions& o, const std::string& where) {
  const auto t0 = std::chrono::steady_clock::now();
  const Locator loc(mesh);
  const double A = domain_area(domain), P = domain_perimeter(domain);
  const int N = std::max(4, o.target_vertices);
  // Quad grid of spacing d: V ≈ A/d² + P/(2d).
  double d = o.spacing > 0 ? o.spacing : (0.5 * P + std::sqrt(0.25 * P * P + 4.0 * N * A)) / (2.0 * N);
  std::vector<Eigen::Vector2d> corners(domain.outer.begin(), domain.outer.end());
  for (const auto& h : domain.holes) corners.insert(corners.end(), h.begin(), h.end());
  RemeshResult best;
  double best_err = std::numeric_limits<double>::infinity();
  std::string failure;
  double t_trace = 0, t_arr = 0;
  int attempts = 0;
  double d_dense = 0.0, d_sparse = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt < std::max(1, o.max_attempts); ++attempt) {
    ++attempts;
    const auto ta = std::chrono::steady_clock::now();
    std::vector<Polyline2> lines = trace_streamlines(mesh, field, domain, curves, o, loc, d);
    const auto tb = std::chrono::steady_clock::now();
    detail::GraphExtraction g =
        detail::extract_planar_graph(domain, lines, curves.polylines, curves.points, d, o.min_face_area, o.bend_keep_deg);
    const auto tc = std::chrono::steady_clock::now();
    t_trace += std::chrono::duration<double>(tb - ta).count();
    t_arr += std::chrono::duration<double>(tc - tb).count();
    if (!g.ok) {
      failure = g.failure;
      d *= 0.85;
      continue;
    }
    const int nv = int(g.form.vertices.rows());
    if (std::getenv("MASONRY_DEBUG_REMESH")) std::fprintf(stderr, "remesh attempt %d: d %.5f -> %d vertices\n", attempt, d, nv);
    const double err = std::abs(double(nv) / N - 1.0);
    if (err < best_err) {
      best_err = err;
      best.form = std::move(g.form);
      best.metrics = RemeshMetrics{};
      best.metrics.crossings = g.crossings;
      best.metrics.dangling_removed = g.dangling_removed;
      best.metrics.faces_merged = g.faces_merged;
      best.metrics.bends_kept = g.bends_kept;
      best.metrics.streamlines = int(lines.size());
      best.metrics.spacing = d;
      best.streamlines = std::move(lines);
    }
    if (o.spacing > 0 || err <= o.tolerance) break;
    // V ~ d^-2: scale by sqrt(V/N) until the target is bracketed, then bisect (the count is
    // quantised on near-regular domains, so the secant alone can oscillate).
    if (nv > N) d_dense = std::max(d_dense, d);
    else d_sparse = std::min(d_sparse, d);
    if (d_dense > 0 && std::isfinite(d_sparse)) d = std::sqrt(d_dense * d_sparse);
    else d *= std::pow(double(nv) / N, 0.5);
  }
  if (!std::isfinite(best_err))
    throw InvalidInput(where + ": no valid form diagram at this resolution (" + failure +
                       "); the domain may be too thin for the requested vertex count");
  const int relaxed = relax_t_junctions(best.form, domain, curves, best.metrics.spacing);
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
  m.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  best.metrics = m;
  return best;
}

}  // namespace masonry::gen
