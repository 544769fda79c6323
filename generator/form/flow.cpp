#include "generator/form/flow.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <queue>

#include <Eigen/Dense>

namespace masonry::gen {
namespace {

struct HingeFit {
  double sse_hinge = 0.0, sse_quad = 0.0;
  double offset = 0.0;        // kink position along the probe
  double slope_l = 0.0, slope_r = 0.0;
};

// Least squares of h(s) = a + b s + c max(0, s - k) over the break k, against a parabola.
HingeFit fit_hinge(const std::vector<double>& s, const std::vector<double>& h) {
  const int n = int(s.size());
  auto sse_for = [&](double k, Eigen::Vector3d* coef) {
    Eigen::MatrixXd A(n, 3);
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) A(i, 0) = 1, A(i, 1) = s[size_t(i)], A(i, 2) = std::max(0.0, s[size_t(i)] - k), b[i] = h[size_t(i)];
    const Eigen::Vector3d x = A.colPivHouseholderQr().solve(b);
    if (coef) *coef = x;
    return (A * x - b).squaredNorm();
  };
  HingeFit f;
  double best = std::numeric_limits<double>::infinity(), bk = 0.0;
  for (int i = 2; i < n - 2; ++i) {
    const double k = s[size_t(i)];
    const double e = sse_for(k, nullptr);
    if (e < best) best = e, bk = k;
  }
  double lo = bk - (s[1] - s[0]), hi = bk + (s[1] - s[0]);
  for (int it = 0; it < 40; ++it) {  // golden section on the break
    const double a = lo + 0.382 * (hi - lo), b = lo + 0.618 * (hi - lo);
    if (sse_for(a, nullptr) < sse_for(b, nullptr)) hi = b; else lo = a;
  }
  Eigen::Vector3d c;
  f.offset = 0.5 * (lo + hi);
  f.sse_hinge = sse_for(f.offset, &c);
  f.slope_l = c[1];
  f.slope_r = c[1] + c[2];
  Eigen::MatrixXd Q(n, 3);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) Q(i, 0) = 1, Q(i, 1) = s[size_t(i)], Q(i, 2) = s[size_t(i)] * s[size_t(i)], b[i] = h[size_t(i)];
  const Eigen::Vector3d q = Q.colPivHouseholderQr().solve(b);
  f.sse_quad = (Q * q - b).squaredNorm();
  return f;
}

double polyline_length(const Polyline2& l) {
  double s = 0;
  for (size_t i = 1; i < l.size(); ++i) s += (l[i] - l[i - 1]).norm();
  return s;
}

Polyline2 resample(const Polyline2& l, double spacing) {
  const double len = polyline_length(l);
  const int m = std::max(1, int(std::round(len / spacing)));
  Polyline2 out;
  size_t seg = 1;
  double acc = 0.0;
  for (int k = 0; k <= m; ++k) {
    const double target = len * k / m;
    while (seg + 1 < l.size() && acc + (l[seg] - l[seg - 1]).norm() < target) acc += (l[seg] - l[seg - 1]).norm(), ++seg;
    const double sl = (l[seg] - l[seg - 1]).norm();
    const double t = sl > 0 ? std::clamp((target - acc) / sl, 0.0, 1.0) : 0.0;
    out.push_back(l[seg - 1] + t * (l[seg] - l[seg - 1]));
  }
  return out;
}

void douglas_peucker(const Polyline2& l, size_t a, size_t b, double tol, std::vector<char>& keep) {
  double dmax = 0;
  size_t idx = a;
  for (size_t i = a + 1; i < b; ++i) {
    const double d = point_segment_distance(l[i], l[a], l[b]);
    if (d > dmax) dmax = d, idx = i;
  }
  if (dmax > tol) {
    keep[idx] = 1;
    douglas_peucker(l, a, idx, tol, keep);
    douglas_peucker(l, idx, b, tol, keep);
  }
}

Polyline2 simplify(const Polyline2& l, double tol) {
  if (l.size() < 3) return l;
  std::vector<char> keep(l.size(), 0);
  keep.front() = keep.back() = 1;
  douglas_peucker(l, 0, l.size() - 1, tol, keep);
  Polyline2 out;
  for (size_t i = 0; i < l.size(); ++i)
    if (keep[i]) out.push_back(l[i]);
  return out;
}

double domain_boundary_distance(const Domain& d, const Eigen::Vector2d& p) {
  double r = boundary_distance(d.outer, p);
  for (const auto& h : d.holes) r = std::min(r, boundary_distance(h, p));
  return r;
}

// First boundary hit of the ray p + t dir (t in (0, tmax]); returns t or -1.
double ray_to_boundary(const Domain& d, const Eigen::Vector2d& p, const Eigen::Vector2d& dir, double tmax) {
  double best = -1;
  auto test = [&](const Polygon2& poly) {
    for (size_t i = 0; i < poly.size(); ++i) {
      const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()], e = b - a;
      const double den = dir.x() * e.y() - dir.y() * e.x();
      if (std::abs(den) < 1e-300) continue;
      const Eigen::Vector2d w = a - p;
      const double t = (w.x() * e.y() - w.y() * e.x()) / den, u = (w.x() * dir.y() - w.y() * dir.x()) / den;
      if (t > 0 && t <= tmax && u >= 0 && u <= 1 && (best < 0 || t < best)) best = t;
    }
  };
  test(d.outer);
  for (const auto& h : d.holes) test(h);
  return best;
}

constexpr double kSlopeStep = 0.25;     // × h: central difference of the height along a crease
constexpr double kNoResidual = 1e-24;   // a parabola residual below this: the profile is exact
constexpr double kDuplicate = 1e-9;     // × h: coincident crease samples
constexpr double kNearCheckStep = 0.5;  // × h: sampling of a crease for the near-boundary test

// Sharp edges of the lifted probe mesh: dihedral angle above `probe` [rad].
std::vector<std::array<int, 2>> sharp_edges(const DomainMesh& m, const HeightField& target, double probe) {
  const Eigen::Index nv = m.V.rows();
  Eigen::VectorXd z(nv);
  for (Eigen::Index i = 0; i < nv; ++i) z[i] = target.height(m.V(i, 0), m.V(i, 1));
  std::vector<Eigen::Vector3d> normal(size_t(m.F.rows()));
  for (Eigen::Index t = 0; t < m.F.rows(); ++t) {
    Eigen::Vector3d p[3];
    for (int k = 0; k < 3; ++k) p[k] = Eigen::Vector3d(m.V(m.F(t, k), 0), m.V(m.F(t, k), 1), z[m.F(t, k)]);
    normal[size_t(t)] = (p[1] - p[0]).cross(p[2] - p[0]).normalized();
  }
  std::map<std::pair<int, int>, int> edge_face;
  std::vector<std::array<int, 2>> sharp;
  for (Eigen::Index t = 0; t < m.F.rows(); ++t)
    for (int k = 0; k < 3; ++k) {
      int a = m.F(t, k), b = m.F(t, (k + 1) % 3);
      auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto [it, fresh] = edge_face.try_emplace(key, int(t));
      if (fresh) continue;
      const double ang = std::acos(std::clamp(normal[size_t(it->second)].dot(normal[size_t(t)]), -1.0, 1.0));
      if (ang > probe) sharp.push_back({key.first, key.second});
    }
  return sharp;
}

using Graph = std::vector<std::vector<std::pair<int, double>>>;  // vertex -> (neighbour, length)

// Farthest vertex from src along the graph (Dijkstra); `parent` gets the shortest-path tree.
int farthest(const Graph& g, int src, std::vector<int>& parent) {
  const size_t nv = g.size();
  std::vector<double> dist(nv, std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> pq;
  dist[size_t(src)] = 0;
  parent.assign(nv, -1);
  pq.push({0.0, src});
  int far = src;
  while (!pq.empty()) {
    auto [d, v] = pq.top();
    pq.pop();
    if (d > dist[size_t(v)]) continue;
    if (d > dist[size_t(far)]) far = v;
    for (auto [w, l] : g[size_t(v)])
      if (d + l < dist[size_t(w)]) dist[size_t(w)] = d + l, parent[size_t(w)] = v, pq.push({d + l, w});
  }
  return far;
}

// Labels the band (connected component) of s0 in `comp`, and returns its longest path (between
// the farthest vertex from s0 and the farthest from that).
Polyline2 band_path(const Graph& g, const DomainMesh& m, int s0, std::vector<int>& comp) {
  std::vector<int> stack{s0};
  comp[size_t(s0)] = s0;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (auto [w, l] : g[size_t(v)])
      if (comp[size_t(w)] < 0) comp[size_t(w)] = s0, stack.push_back(w);
  }
  std::vector<int> parent;
  const int a = farthest(g, s0, parent);
  const int b = farthest(g, a, parent);
  Polyline2 path;
  for (int v = b; v >= 0; v = parent[size_t(v)]) path.push_back(m.V.row(v).transpose());
  return path;
}

// Crease samples of a band: each moved onto the kink of the height profile across the band
// where a hinge fits it (ok), with the dihedral angle measured there [deg].
struct KinkSamples {
  std::vector<char> ok;
  std::vector<double> dihedral;
  Polyline2 moved;
};

KinkSamples snap_to_kinks(const Polyline2& pts, const Domain& domain, const HeightField& target, double h,
                          const FlowOptions& o, int& rejected_smooth) {
  const double R = o.crease_profile_halfwidth * h;
  const int ns = o.crease_profile_samples;
  KinkSamples k{std::vector<char>(pts.size(), 0), std::vector<double>(pts.size(), 0.0), pts};
  for (size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d t = (pts[std::min(i + 1, pts.size() - 1)] - pts[i == 0 ? 0 : i - 1]).normalized();
    const Eigen::Vector2d nrm(-t.y(), t.x());
    std::vector<double> s, hv;
    for (int j = 0; j < ns; ++j) {
      const double sk = -R + 2.0 * R * j / (ns - 1);
      const Eigen::Vector2d q = pts[i] + sk * nrm;
      if (!contains(domain, q)) continue;
      s.push_back(sk);
      hv.push_back(target.height(q.x(), q.y()));
    }
    if (int(s.size()) < o.crease_min_profile_samples) continue;
    const HingeFit f = fit_hinge(s, hv);
    const Eigen::Vector2d p = pts[i] + f.offset * nrm;
    const double dt = kSlopeStep * h;
    const double gt = (target.height(p.x() + dt * t.x(), p.y() + dt * t.y()) -
                       target.height(p.x() - dt * t.x(), p.y() - dt * t.y())) / (2 * dt);
    const Eigen::Vector3d t3(t.x(), t.y(), gt), n1 = t3.cross(Eigen::Vector3d(nrm.x(), nrm.y(), f.slope_l)),
                          n2 = t3.cross(Eigen::Vector3d(nrm.x(), nrm.y(), f.slope_r));
    const double dih = std::acos(std::clamp(n1.normalized().dot(n2.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
    const bool kink = f.sse_hinge < o.crease_hinge_ratio * f.sse_quad || f.sse_quad < kNoResidual;
    if (!kink) ++rejected_smooth;
    if (kink && dih > o.crease_angle_deg && std::abs(f.offset) < o.crease_max_offset * R) {
      k.ok[i] = 1;
      k.moved[i] = p;
      k.dihedral[i] = dih;
    }
  }
  return k;
}

// Ends of a crease extended along its end direction to just short of the boundary when it is
// within reach: a constraint ending on, or a rounding error away from, a boundary edge makes
// CGAL's mesher refine without end.
void extend_ends(Polyline2& pts, const Domain& domain, double reach, double gap) {
  for (int end = 0; end < 2; ++end) {
    const Eigen::Vector2d e = end ? pts.back() : pts.front();
    const Eigen::Vector2d prev = end ? pts[pts.size() - 2] : pts[1];
    const Eigen::Vector2d dir = (e - prev).normalized();
    const double tb = ray_to_boundary(domain, e, dir, reach);
    if (tb > gap) {
      const Eigen::Vector2d q = e + (tb - gap) * dir;
      if (end) pts.push_back(q); else pts.insert(pts.begin(), q);
    }
  }
}

// A run of accepted samples made a crease: smoothed, ends extended, cleaned and simplified.
// Returns false, with a warning, when it is too short or runs along the boundary.
bool finish_crease(Crease& c, const Domain& domain, double h, double min_length, double min_spacing,
                   const FlowOptions& o, std::vector<std::string>& warnings) {
  // Light smoothing of the interior samples, then ends onto the boundary when close.
  Polyline2 sm = c.points;
  for (size_t k = 1; k + 1 < sm.size(); ++k) sm[k] = 0.25 * c.points[k - 1] + 0.5 * c.points[k] + 0.25 * c.points[k + 1];
  c.points = sm;
  extend_ends(c.points, domain, o.crease_end_reach * std::max(min_spacing, h), o.crease_end_gap * h);
  // Drop samples outside (numerically) and degenerate pieces.
  Polyline2 clean;
  for (const auto& p : c.points)
    if (contains(domain, p) && domain_boundary_distance(domain, p) >= o.crease_boundary_clearance * h &&
        (clean.empty() || (p - clean.back()).norm() > kDuplicate * h))
      clean.push_back(p);
  c.points = simplify(clean, o.crease_simplify_tolerance * h);
  const double len = polyline_length(c.points);
  if (len < min_length) {
    warnings.push_back("crease of length " + std::to_string(len) + " m dropped (shorter than the form-diagram edge length)");
    return false;
  }
  int near = 0;
  for (const auto& p : resample(c.points, kNearCheckStep * h))
    near += domain_boundary_distance(domain, p) < o.crease_near_boundary_distance * min_spacing;
  if (near > int(o.crease_near_boundary_fraction * resample(c.points, kNearCheckStep * h).size())) {
    warnings.push_back("crease running within half an edge length of the boundary dropped");
    return false;
  }
  return true;
}

// Each maximal run of accepted samples becomes a crease (mean dihedral of the run).
void collect_creases(const KinkSamples& k, const Domain& domain, double h, double min_length, double min_spacing,
                     const FlowOptions& o, CreaseDetection& out) {
  const size_t n = k.ok.size();
  for (size_t i = 0; i < n;) {
    if (!k.ok[i]) {
      ++i;
      continue;
    }
    size_t j = i;
    Crease c;
    double dsum = 0;
    while (j < n && k.ok[j]) c.points.push_back(k.moved[j]), dsum += k.dihedral[j], ++j;
    c.dihedral_deg = dsum / double(j - i);
    i = j;
    if (c.points.size() < 2) continue;
    if (finish_crease(c, domain, h, min_length, min_spacing, o, out.warnings)) out.creases.push_back(std::move(c));
  }
}

}  // namespace

CreaseDetection detect_creases(const Domain& domain, const HeightField& target, const FlowOptions& options,
                               double min_length, double min_spacing) {
  const auto t0 = std::chrono::steady_clock::now();
  CreaseDetection out;
  DomainMeshOptions mo;
  mo.min_vertices = options.crease_probe_vertices;
  const DomainMesh m = mesh_domain(domain, {}, {}, mo, "crease probe");
  const Eigen::Index nv = m.V.rows();
  const double probe = options.crease_probe_angle_factor * options.crease_angle_deg * M_PI / 180.0;
  const std::vector<std::array<int, 2>> sharp = sharp_edges(m, target, probe);
  out.probe_sharp_edges = int(sharp.size());
  // Connected bands of sharp edges.
  Graph g(static_cast<size_t>(nv));
  for (const auto& e : sharp) {
    const double l = (m.V.row(e[0]) - m.V.row(e[1])).norm();
    g[size_t(e[0])].push_back({e[1], l});
    g[size_t(e[1])].push_back({e[0], l});
  }
  std::vector<int> comp(size_t(nv), -1);
  const double h = m.mean_edge_length;
  for (Eigen::Index s0 = 0; s0 < nv; ++s0) {
    if (g[size_t(s0)].empty() || comp[size_t(s0)] >= 0) continue;
    const Polyline2 path = band_path(g, m, int(s0), comp);
    if (polyline_length(path) < options.crease_min_band_length * h) continue;
    const Polyline2 pts = resample(path, h);
    const KinkSamples k = snap_to_kinks(pts, domain, target, h, options, out.rejected_smooth);
    collect_creases(k, domain, h, min_length, min_spacing, options, out);
  }
  out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace masonry::gen
