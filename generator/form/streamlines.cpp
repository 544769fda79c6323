#include "generator/form/streamlines.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <unordered_map>

namespace masonry::gen::detail {
namespace {

constexpr double kTiny = 1e-12;              // guards: barycentric slack, empty grid cells
constexpr int kMaxWalkSteps = 64;            // point location: walk before the grid fallback
constexpr double kMaxLengthPerDiag = 200.0;  // a half streamline is at most this × mesh diagonal
constexpr int kBoundaryBisections = 30;      // locating the boundary crossing of the last step
constexpr double kSideOffset = 1e-6;         // × d: seeds just off a curve, on either side
constexpr int kNoLine = -1000000;
constexpr double kSmallHoleSpacings = 2.0;  // a hole whose bounding box diagonal is below this × d is seeded            // line id of no streamline (a seed checks all samples)

std::int64_t ekey(int a, int b) { return (std::int64_t(a) << 32) | std::uint32_t(b); }

struct Sample {
  Eigen::Vector2d p, dir;
  int line;
  double arc;
  bool curve;
};

class SampleGrid {
 public:
  // `sparse`: cells in a hash map (cheap to create for one streamline).
  SampleGrid(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double cell, const RemeshOptions& o,
             bool sparse = false)
      : lo_(lo), cell_(cell), sparse_(sparse), parallel_cos_(o.parallel_cos), curve_parallel_cos_(o.curve_parallel_cos) {
    nx_ = std::max(1, int((hi.x() - lo.x()) / cell) + 1);
    ny_ = std::max(1, int((hi.y() - lo.y()) / cell) + 1);
    if (!sparse_) cells_.assign(size_t(nx_) * size_t(ny_), {});
  }
  void add(const Sample& s) {
    if (sparse_) sparse_cells_[index(s.p)].push_back(samples_.size());
    else cells_[index(s.p)].push_back(samples_.size());
    samples_.push_back(s);
  }
  // No sample within r that is parallel to dir (|cos| above parallel_cos, curve_parallel_cos
  // for curves), ignoring samples of `line` closer than `gap` in arc length.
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
          if (c > (s.curve ? curve_parallel_cos_ : parallel_cos_)) return false;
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
  double parallel_cos_, curve_parallel_cos_;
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
  const MeshLocator& loc;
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

  // Point just beyond the boundary crossing of the step p -> q (p inside, q outside).
  Eigen::Vector2d exit_point(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& k2,
                             int hint) const {
    double lo = 0, hi = 1;
    for (int it = 0; it < kBoundaryBisections; ++it) {
      const double m = 0.5 * (lo + hi);
      int hb = hint;
      (inside(p + m * (q - p), hb) ? lo : hi) = m;
    }
    return p + hi * (q - p) + o.boundary_overshoot * d * k2;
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
    const int max_steps =
        int(kMaxLengthPerDiag * (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm() / d / o.step);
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
        pts.push_back(exit_point(p, q, k2, hh));
        break;
      }
      arc += sign * h;
      const bool near_start = forced_start && std::abs(arc - arc0) < stop;
      if (!near_start && !g.clear(q, k2, stop, line, arc, o.self_gap * d)) break;
      if (!own.clear(q, k2, stop, line, arc, o.self_gap * d)) break;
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
  bool from_hole = false;  // forced, just outside a hole: the line starts inside it (crosses its side)
};

// A boundary loop or constraint curve `pts` (id < 0): samples with their tangents every
// curve_sample_spacing × d, and seeds about every d on both sides (one across, one along).
void seed_from_curve(const Polyline2& pts, bool closed, int id, double d, const RemeshOptions& o, SampleGrid& grid,
                     std::deque<Seed>& queue) {
  double arc = 0;
  const size_t ne = closed ? pts.size() : pts.size() - 1;
  for (size_t i = 0; i < ne; ++i) {
    const Eigen::Vector2d a = pts[i], b = pts[(i + 1) % pts.size()];
    const double len = (b - a).norm();
    if (len <= 0) continue;
    const Eigen::Vector2d t = (b - a) / len, n(-t.y(), t.x());
    const int ns = std::max(1, int(std::ceil(len / (o.curve_sample_spacing * d))));
    for (int k = 0; k < ns; ++k) grid.add({a + (b - a) * (double(k) / ns), t, id, arc + len * k / ns, true});
    const int nseed = std::max(1, int(std::lround(len / d)));
    for (int k = 0; k <= nseed; ++k) {
      if (k == nseed && (closed || i + 1 < ne)) continue;
      const Eigen::Vector2d q = a + (b - a) * (double(k) / nseed);
      for (double side : {1.0, -1.0}) {
        queue.push_back({q + side * kSideOffset * d * n, side * n, false});
        queue.push_back({q + side * d * n, t, false});
      }
    }
    arc += len;
  }
  if (!closed) grid.add({pts.back(), (pts.back() - pts[pts.size() - 2]).normalized(), id, arc, true});
}

// Four forced seeds per point support, along the cross; traced first.
void seed_from_points(const Tracer& tr, const std::vector<Eigen::Vector2d>& points, std::deque<Seed>& queue) {
  for (const auto& p : points) {
    int hint = 0;
    Eigen::Vector2d dir;
    if (!tr.direction(p, Eigen::Vector2d(1, 0), hint, &dir, 0.0)) continue;
    for (int k = 0; k < 4; ++k) {
      queue.push_front({p, dir, true});
      dir = Eigen::Vector2d(-dir.y(), dir.x());
    }
  }
}

// A hole not much wider than the spacing can fall between the streamlines (no line reaches it,
// and the face around it encloses an island): one forced seed where each of the four cross
// directions at its centre leaves it, traced first, outward — as for a point support.
void seed_from_small_holes(const Tracer& tr, const std::vector<Polygon2>& holes, double d, std::deque<Seed>& queue) {
  for (const auto& h : holes) {
    if (h.size() < 3) continue;
    Eigen::Vector2d lo = h[0], hi = h[0], c = Eigen::Vector2d::Zero();
    for (const auto& p : h) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p), c += p;
    c /= double(h.size());
    if ((hi - lo).norm() >= kSmallHoleSpacings * d) continue;
    // the field just outside the hole (its first edge's midpoint, stepped away from the centre)
    const Eigen::Vector2d m = 0.5 * (h[0] + h[1]);
    int hint = 0;
    Eigen::Vector2d dir;
    if (!tr.direction(m + kSideOffset * d * (m - c).normalized(), Eigen::Vector2d(1, 0), hint, &dir, 0.0)) continue;
    for (int k = 0; k < 4; ++k, dir = Eigen::Vector2d(-dir.y(), dir.x())) {
      // the farthest crossing of the ray c + s dir with the hole's sides
      double far = -1;
      for (size_t i = 0; i < h.size(); ++i) {
        const Eigen::Vector2d a = h[i], e = h[(i + 1) % h.size()] - a;
        const double den = dir.x() * e.y() - dir.y() * e.x();
        if (std::abs(den) < 1e-300) continue;
        const Eigen::Vector2d ac = a - c;
        const double sr = (ac.x() * e.y() - ac.y() * e.x()) / den, t = (ac.x() * dir.y() - ac.y() * dir.x()) / den;
        if (t >= 0 && t <= 1 && sr > far) far = sr;
      }
      if (far > 0) queue.push_front({c + (far + kSideOffset * d) * dir, dir, true, true});
    }
  }
}

// Both halves of the streamline through seed s (a forced seed goes forward only); `backward`
// gets the number of points before the seed.
Polyline2 trace_from_seed(const Tracer& tr, const SampleGrid& grid, const Seed& s, const Eigen::Vector2d& dir, int id,
                          const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, size_t* backward) {
  SampleGrid own(lo, hi, std::max(tr.d * 0.5, kTiny), tr.o, true);
  own.add({s.p, dir, id, 0.0, false});
  std::vector<Eigen::Vector2d> fwd = tr.half(s.p, dir, grid, own, id, 0.0, 1.0, s.forced);
  std::vector<Eigen::Vector2d> bwd =
      s.forced ? std::vector<Eigen::Vector2d>{} : tr.half(s.p, -dir, grid, own, id, 0.0, -1.0, false);
  Polyline2 line(bwd.rbegin(), bwd.rend());
  line.push_back(s.p);
  line.insert(line.end(), fwd.begin(), fwd.end());
  *backward = bwd.size();
  return line;
}

// An accepted streamline: its samples enter the grid, and seeds about every d along it go
// to the queue (one on each side at distance d, one across).
void register_streamline(const Polyline2& line, int id, double arc, double d, SampleGrid& grid,
                         std::deque<Seed>& queue) {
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
}

}  // namespace

MeshLocator::MeshLocator(const DomainMesh& m) : m_(m) {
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
  cell_ = (hi_ - lo_) / n_ + Eigen::Vector2d::Constant(kTiny);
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

Eigen::Vector3d MeshLocator::bary(int f, const Eigen::Vector2d& p) const {
  const Eigen::Vector2d a = m_.V.row(m_.F(f, 0)), b = m_.V.row(m_.F(f, 1)), c = m_.V.row(m_.F(f, 2));
  const double det = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  const double l1 = ((p - a).x() * (c - a).y() - (p - a).y() * (c - a).x()) / det;
  const double l2 = ((b - a).x() * (p - a).y() - (b - a).y() * (p - a).x()) / det;
  return {1 - l1 - l2, l1, l2};
}

int MeshLocator::locate(const Eigen::Vector2d& p, int& hint, Eigen::Vector3d* w) const {
  constexpr double eps = -kTiny;
  int f = hint;
  for (int step = 0; f >= 0 && step < kMaxWalkSteps; ++step) {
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

std::pair<int, int> MeshLocator::cell(const Eigen::Vector2d& p) const {
  const int i = std::clamp(int((p.x() - lo_.x()) / cell_.x()), 0, n_ - 1);
  const int j = std::clamp(int((p.y() - lo_.y()) / cell_.y()), 0, n_ - 1);
  return {i, j};
}

std::vector<Polyline2> trace_streamlines(const DomainMesh& mesh, const CrossField& field, const Domain& domain,
                                         const RemeshCurves& curves, const RemeshOptions& o, const MeshLocator& loc,
                                         double d) {
  const Eigen::Vector2d lo = mesh.V.colwise().minCoeff().transpose(), hi = mesh.V.colwise().maxCoeff().transpose();
  SampleGrid grid(lo, hi, std::max(d * 0.5, kTiny), o);
  Tracer tr{mesh, field, domain, o, loc, d};
  std::deque<Seed> queue;
  int curve_id = -1;
  seed_from_curve(domain.outer, true, curve_id--, d, o, grid, queue);
  for (const auto& h : domain.holes) seed_from_curve(h, true, curve_id--, d, o, grid, queue);
  for (const auto& c : curves.polylines)
    if (c.size() >= 2) seed_from_curve(c, false, curve_id--, d, o, grid, queue);
  seed_from_points(tr, curves.points, queue);
  seed_from_small_holes(tr, domain.holes, d, queue);
  std::vector<Polyline2> lines;
  const double seed_r = o.seed_separation * d;
  int line_id = 0;
  while (!queue.empty()) {
    Seed s = queue.front();
    queue.pop_front();
    int hint = 0;
    Eigen::Vector2d dir;
    if (!tr.direction(s.p, s.dir, hint, &dir, o.singular_stop)) continue;
    if (!s.forced && !grid.clear(s.p, dir, seed_r, kNoLine, 0, 0)) continue;
    const int id = line_id++;
    size_t backward = 0;
    Polyline2 line = trace_from_seed(tr, grid, s, dir, id, lo, hi, &backward);
    if (line.size() < 2 || (!s.forced && polyline_length(line) < o.min_streamline_length * d)) continue;
    if (s.from_hole) {  // begin just inside the hole, as a boundary line ends just beyond its curve
      line.insert(line.begin(), s.p - (kSideOffset + o.boundary_overshoot) * d * dir);
      ++backward;
    }
    register_streamline(line, id, -o.step * d * double(backward), d, grid, queue);
    lines.push_back(std::move(line));
  }
  return lines;
}

}  // namespace masonry::gen::detail
