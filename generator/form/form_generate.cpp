#include "generator/form/form_generate.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "generator/core/errors.h"

namespace masonry::gen {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

constexpr size_t kSnapCandidates = 8;  // vertices tried per support probe

// Closest point of a polyline to p.
Eigen::Vector2d closest_on_polyline(const std::vector<Eigen::Vector2d>& line, const Eigen::Vector2d& p) {
  Eigen::Vector2d best = line.front();
  double bd = INFINITY;
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector2d a = line[i], d = line[i + 1] - a;
    const double t = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    const Eigen::Vector2d q = a + t * d;
    if ((q - p).norm() < bd) bd = (q - p).norm(), best = q;
  }
  return best;
}

// A support polyline or point that the remesh left without a vertex (a short interior wall, a
// point support between vertices) keeps one: the vertices nearest to its ends and middle (to
// the point) move onto it, each when within `max_move` and when no face around it flips or
// loses more than 90 % of its area. Returns the number of vertices moved.
int snap_lost_supports(FormDiagram& f, const std::vector<SupportSpec>& supports, double tol, double max_move) {
  std::vector<std::vector<int>> faces_of(size_t(f.vertices.rows()));
  for (size_t k = 0; k < f.faces.size(); ++k)
    for (int v : f.faces[k]) faces_of[size_t(v)].push_back(int(k));
  auto area = [&](int k) {
    double a = 0;
    const auto& face = f.faces[size_t(k)];
    for (size_t i = 0; i < face.size(); ++i) {
      const auto p = f.vertices.row(face[i]), q = f.vertices.row(face[(i + 1) % face.size()]);
      a += p.x() * q.y() - q.x() * p.y();
    }
    return 0.5 * a;
  };
  int moved = 0;
  for (const auto& s : supports) {
    if (s.kind != SupportSpec::Kind::Polyline && s.kind != SupportSpec::Kind::Point) continue;
    auto dist = [&](const Eigen::Vector2d& p) {
      return s.kind == SupportSpec::Kind::Point ? (p - s.points[0]).norm() : polyline_distance(s.points, p);
    };
    bool caught = false;
    for (Eigen::Index v = 0; v < f.vertices.rows() && !caught; ++v) caught = dist(f.vertices.row(v).transpose()) <= tol;
    if (caught) continue;
    std::vector<Eigen::Vector2d> probes = {s.points.front()};
    if (s.kind == SupportSpec::Kind::Polyline) probes.push_back(s.points.back()), probes.push_back(s.points[s.points.size() / 2]);
    bool kept = false;
    for (const auto& probe : probes) {
      // candidates: the vertices nearest to the probe, nearest first; the first that can move
      // onto the support without spoiling a face is moved
      std::vector<std::pair<double, Eigen::Index>> near;
      for (Eigen::Index v = 0; v < f.vertices.rows(); ++v) {
        const double d = (f.vertices.row(v).transpose() - probe).norm();
        if (d <= max_move + (s.points.front() - s.points.back()).norm()) near.emplace_back(d, v);
      }
      std::sort(near.begin(), near.end());
      for (size_t c = 0; c < near.size() && c < kSnapCandidates; ++c) {
        const Eigen::Index v = near[c].second;
        const Eigen::Vector2d old = f.vertices.row(v);
        if (dist(old) <= tol) break;  // already on the support (moved by an earlier probe)
        const Eigen::Vector2d target = s.kind == SupportSpec::Kind::Point ? s.points[0] : closest_on_polyline(s.points, old);
        if ((target - old).norm() > max_move) continue;
        std::vector<double> before;
        for (int k : faces_of[size_t(v)]) before.push_back(area(k));
        f.vertices.row(v) = target;
        bool ok = true;
        for (size_t i = 0; i < before.size() && ok; ++i) {
          const double a = area(faces_of[size_t(v)][i]);
          ok = a * before[i] > 0 && std::abs(a) > 0.1 * std::abs(before[i]);
        }
        if (ok) {
          ++moved, kept = true;
          break;
        }
        f.vertices.row(v) = old;
      }
      if (kept && s.kind == SupportSpec::Kind::Point) break;
    }
  }
  return moved;
}

}  // namespace

GeneratedForm generate_form_diagram(const Domain& domain, const HeightField& target,
                                    const std::vector<SupportSpec>& supports, const FormGenerateOptions& opt,
                                    const std::string& where) {
  const auto t0 = std::chrono::steady_clock::now();
  GeneratedForm g;
  const int N = std::max(4, opt.target_vertices);
  const double A = domain_area(domain), P = domain_perimeter(domain);
  const double spacing = (0.5 * P + std::sqrt(0.25 * P * P + 4.0 * N * A)) / (2.0 * N);
  Eigen::Vector2d lo = domain.outer[0], hi = domain.outer[0];
  for (const auto& p : domain.outer) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double diag = (hi - lo).norm();
  // Thin domains: the inscribed width must hold a couple of rows at this spacing.
  if (A / P < 0.25 * spacing)
    throw InvalidInput(where + ": the domain is too thin for " + std::to_string(N) +
                       " vertices (mean width " + std::to_string(2 * A / P) + " m, edge length " +
                       std::to_string(spacing) + " m); lower form_diagram.generate.vertices or widen the domain");
  // --- heuristics needing the target before meshing: creases ----------------------------
  auto tf = std::chrono::steady_clock::now();
  RemeshCurves curves;
  std::vector<Polyline2> constraints;
  std::vector<int> curve_is_support;
  for (const auto& s : supports) {
    if (s.kind == SupportSpec::Kind::Polyline) {
      double len = 0;
      for (size_t i = 1; i < s.points.size(); ++i) len += (s.points[i] - s.points[i - 1]).norm();
      if (len <= 1e-9 * diag) throw InvalidInput(where + ": a support polyline has zero length");
      constraints.push_back(s.points);
      curve_is_support.push_back(1);
    } else if (s.kind == SupportSpec::Kind::Point) {
      curves.points.push_back(s.points[0]);
    }
  }
  if (opt.flow.creases) {
    g.creases = detect_creases(domain, target, opt.flow, spacing, 0.5 * spacing);
    for (const auto& w : g.creases.warnings) g.warnings.push_back(w);
    for (const auto& c : g.creases.creases) constraints.push_back(c.points), curve_is_support.push_back(0);
  }
  curves.polylines = constraints;
  g.time_flow_s += seconds_since(tf);
  // --- 1 domain mesh ---------------------------------------------------------------------
  auto tm = std::chrono::steady_clock::now();
  DomainMeshOptions mo;
  mo.min_vertices = opt.domain_vertices;
  g.mesh = mesh_domain(domain, constraints, curves.points, mo, where);
  g.time_mesh_s = seconds_since(tm);
  // Supports on the mesh (boundary runs, polylines, points).
  tf = std::chrono::steady_clock::now();
  {
    FormDiagram tri;
    tri.vertices = g.mesh.V;
    for (Eigen::Index t = 0; t < g.mesh.F.rows(); ++t) tri.faces.push_back({g.mesh.F(t, 0), g.mesh.F(t, 1), g.mesh.F(t, 2)});
    const size_t n = size_t(g.mesh.V.rows());
    tri.supported.assign(n, 0);
    tri.pinned.assign(n, 0);
    if (snap_lost_supports(tri, supports, 1e-7 * diag, 0.75 * spacing) > 0) g.mesh.V = tri.vertices;
    try {
      apply_supports(tri, supports, 1e-7 * diag);
    } catch (const InvalidInput& e) {
      throw InvalidInput(where + ": domain mesh: " + e.what());
    }
    g.mesh_supported = tri.supported;
  }
  // --- 2 heuristics → constraints -----------------------------------------------------
  std::vector<char> aligned(g.mesh.constrained_edges.size(), 0);
  for (size_t e = 0; e < aligned.size(); ++e) {
    const int curve = g.mesh.constrained_edge_curve[e];
    const auto [a, b] = g.mesh.constrained_edges[e];
    if (curve < kInteriorCurveBase) {
      const bool supported = g.mesh_supported[size_t(a)] && g.mesh_supported[size_t(b)];
      aligned[e] = supported || opt.flow.open_edges;
    } else {
      aligned[e] = curve_is_support[size_t(curve - kInteriorCurveBase)] ? 1 : (opt.flow.creases ? 1 : 0);
    }
  }
  Eigen::MatrixX2d soft_dir = Eigen::MatrixX2d::Zero(g.mesh.V.rows(), 2);
  Eigen::VectorXd soft_w = Eigen::VectorXd::Zero(g.mesh.V.rows());
  if (opt.flow.anticlastic) {
    const Curvature cv = principal_curvatures(g.mesh, target);
    const Eigen::VectorXd K = cv.gaussian();
    for (Eigen::Index v = 0; v < g.mesh.V.rows(); ++v)
      if (K[v] * diag * diag < -opt.flow.anticlastic_threshold) {
        soft_w[v] = opt.flow.omega;
        soft_dir.row(v) = cv.dir_min.row(v);
        ++g.anticlastic_vertices;
      }
  }
  g.constraints = make_field_constraints(g.mesh, aligned, soft_dir, soft_w);
  for (char h : g.constraints.hard) g.hard_vertices += h;
  g.time_flow_s += seconds_since(tf);
  // --- 3 cross field -----------------------------------------------------------------------
  auto tc = std::chrono::steady_clock::now();
  CrossFieldOptions fo = opt.field;
  fo.alpha = opt.flow.alpha;
  if (fo.spacing <= 0) fo.spacing = spacing;
  g.field = solve_cross_field(g.mesh, domain, g.constraints, fo);
  g.time_field_s = seconds_since(tc);
  // --- 4 remesh ------------------------------------------------------------------------------
  auto tr = std::chrono::steady_clock::now();
  RemeshOptions ro = opt.remesh;
  ro.target_vertices = N;
  g.remesh = remesh_field_aligned(g.mesh, g.field, domain, curves, ro, where);
  g.form = g.remesh.form;
  if (const int moved = snap_lost_supports(g.form, supports, 1e-7 * diag, 1.25 * spacing))
    g.warnings.push_back(std::to_string(moved) + " form-diagram vertices moved onto supports the remesh had left without a vertex");
  try {
    apply_supports(g.form, supports, 1e-7 * diag);
  } catch (const InvalidInput& e) {
    throw InvalidInput(where + ": " + e.what());
  }
  g.time_remesh_s = seconds_since(tr);
  g.time_total_s = seconds_since(t0);
  return g;
}


}  // namespace masonry::gen
