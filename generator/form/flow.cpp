#include "generator/form/flow.h"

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

}  // namespace

CreaseDetection detect_creases(const Domain& domain, const HeightField& target, const FlowOptions& options,
                               double min_length, double min_spacing) {
  const auto t0 = std::chrono::steady_clock::now();
  CreaseDetection out;
  DomainMeshOptions mo;
  mo.min_vertices = options.crease_probe_vertices;
  const DomainMesh m = mesh_domain(domain, {}, {}, mo, "crease probe");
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
  const double probe = 0.5 * options.crease_angle_deg * M_PI / 180.0;
  for (Eigen::Index t = 0; t < m.F.rows(); ++t)
    for (int k = 0; k < 3; ++k) {
      int a = m.F(t, k), b = m.F(t, (k + 1) % 3);
      auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto [it, fresh] = edge_face.try_emplace(key, int(t));
      if (fresh) continue;
      const double ang = std::acos(std::clamp(normal[size_t(it->second)].dot(normal[size_t(t)]), -1.0, 1.0));
      if (ang > probe) sharp.push_back({key.first, key.second});
    }
  out.probe_sharp_edges = int(sharp.size());
  // Connected bands of sharp edges.
  std::vector<std::vector<std::pair<int, double>>> g(static_cast<size_t>(nv));
  for (const auto& e : sharp) {
    const double l = (m.V.row(e[0]) - m.V.row(e[1])).norm();
    g[size_t(e[0])].push_back({e[1], l});
    g[size_t(e[1])].push_back({e[0], l});
  }
  std::vector<int> comp(size_t(nv), -1);
  const double h = m.mean_edge_length;
  auto farthest = [&](int src, std::vector<int>& parent) {
    std::vector<double> dist(size_t(nv), std::numeric_limits<double>::infinity());
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> pq;
    dist[size_t(src)] = 0;
    parent.assign(size_t(nv), -1);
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
  };
  const double R = 2.0 * h;
  const int ns = 41;
  for (Eigen::Index s0 = 0; s0 < nv; ++s0) {
    if (g[size_t(s0)].empty() || comp[size_t(s0)] >= 0) continue;
    std::vector<int> stack{int(s0)};
    comp[size_t(s0)] = int(s0);
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (auto [w, l] : g[size_t(v)])
        if (comp[size_t(w)] < 0) comp[size_t(w)] = int(s0), stack.push_back(w);
    }
    std::vector<int> parent;
    const int a = farthest(int(s0), parent);
    const int b = farthest(a, parent);
    Polyline2 path;
    for (int v = b; v >= 0; v = parent[size_t(v)]) path.push_back(m.V.row(v).transpose());
    if (polyline_length(path) < 2.0 * h) continue;
    Polyline2 pts = resample(path, h);
    // Move each sample onto the kink of the height profile across the band.
    std::vector<char> ok(pts.size(), 0);
    std::vector<double> dihedral(pts.size(), 0.0);
    Polyline2 moved = pts;
    for (size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector2d t = (pts[std::min(i + 1, pts.size() - 1)] - pts[i == 0 ? 0 : i - 1]).normalized();
      const Eigen::Vector2d nrm(-t.y(), t.x());
      std::vector<double> s, hv;
      for (int k = 0; k < ns; ++k) {
        const double sk = -R + 2.0 * R * k / (ns - 1);
        const Eigen::Vector2d q = pts[i] + sk * nrm;
        if (!contains(domain, q)) continue;
        s.push_back(sk);
        hv.push_back(target.height(q.x(), q.y()));
      }
      if (s.size() < 9) continue;
      const HingeFit f = fit_hinge(s, hv);
      const Eigen::Vector2d p = pts[i] + f.offset * nrm;
      const double dt = 0.25 * h;
      const double gt = (target.height(p.x() + dt * t.x(), p.y() + dt * t.y()) -
                         target.height(p.x() - dt * t.x(), p.y() - dt * t.y())) / (2 * dt);
      const Eigen::Vector3d t3(t.x(), t.y(), gt), n1 = t3.cross(Eigen::Vector3d(nrm.x(), nrm.y(), f.slope_l)),
                            n2 = t3.cross(Eigen::Vector3d(nrm.x(), nrm.y(), f.slope_r));
      const double dih = std::acos(std::clamp(n1.normalized().dot(n2.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
      const bool kink = f.sse_hinge < 0.25 * f.sse_quad || f.sse_quad < 1e-24;
      if (!kink) ++out.rejected_smooth;
      if (kink && dih > options.crease_angle_deg && std::abs(f.offset) < 0.95 * R) {
        ok[i] = 1;
        moved[i] = p;
        dihedral[i] = dih;
      }
    }
    // Accepted runs become creases.
    for (size_t i = 0; i < pts.size();) {
      if (!ok[i]) {
        ++i;
        continue;
      }
      size_t j = i;
      Crease c;
      double dsum = 0;
      while (j < pts.size() && ok[j]) c.points.push_back(moved[j]), dsum += dihedral[j], ++j;
      c.dihedral_deg = dsum / double(j - i);
      i = j;
      if (c.points.size() < 2) continue;
      // Light smoothing of the interior samples, then ends onto the boundary when close.
      Polyline2 sm = c.points;
      for (size_t k = 1; k + 1 < sm.size(); ++k) sm[k] = 0.25 * c.points[k - 1] + 0.5 * c.points[k] + 0.25 * c.points[k + 1];
      c.points = sm;
      for (int end = 0; end < 2; ++end) {
        auto& pts2 = c.points;
        const Eigen::Vector2d e = end ? pts2.back() : pts2.front();
        const Eigen::Vector2d prev = end ? pts2[pts2.size() - 2] : pts2[1];
        const Eigen::Vector2d dir = (e - prev).normalized();
        // Extended to just short of the boundary (0.05 h): a constraint ending on, or a rounding
        // error away from, a boundary edge makes CGAL's mesher refine without end.
        const double tb = ray_to_boundary(domain, e, dir, 1.5 * std::max(min_spacing, h));
        if (tb > 0.05 * h) {
          const Eigen::Vector2d q = e + (tb - 0.05 * h) * dir;
          if (end) pts2.push_back(q); else pts2.insert(pts2.begin(), q);
        }
      }
      // Drop samples outside (numerically) and degenerate pieces.
      Polyline2 clean;
      for (const auto& p : c.points)
        if (contains(domain, p) && domain_boundary_distance(domain, p) >= 0.04 * h &&
            (clean.empty() || (p - clean.back()).norm() > 1e-9 * h))
          clean.push_back(p);
      c.points = simplify(clean, 0.05 * h);
      const double len = polyline_length(c.points);
      if (len < min_length) {
        out.warnings.push_back("crease of length " + std::to_string(len) + " m dropped (shorter than the form-diagram edge length)");
        continue;
      }
      int near = 0;
      for (const auto& p : resample(c.points, 0.5 * h)) near += domain_boundary_distance(domain, p) < 0.5 * min_spacing;
      if (near > int(0.5 * resample(c.points, 0.5 * h).size())) {
        out.warnings.push_back("crease running within half an edge length of the boundary dropped");
        continue;
      }
      out.creases.push_back(std::move(c));
    }
  }
  out.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace masonry::gen
