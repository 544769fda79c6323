#include "generator/blocks/tessellation.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <map>
#include <set>

#include "generator/form/cross_field.h"
#include "generator/core/errors.h"
#include "generator/form/form_generate.h"

namespace masonry::gen {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::pair<int, int> ukey(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

struct UnionFind {
  std::vector<int> p;
  explicit UnionFind(int n) : p(static_cast<size_t>(n)) {
    for (int i = 0; i < n; ++i) p[size_t(i)] = i;
  }
  int find(int x) { return p[size_t(x)] == x ? x : p[size_t(x)] = find(p[size_t(x)]); }
};

// Loops of the boundary half-edges of a group of faces; empty when it is not one simple loop.
std::vector<int> merged_loop(const std::vector<std::vector<int>>& faces, const std::vector<int>& group,
                             const std::set<std::pair<int, int>>& removed) {
  std::map<int, int> next;
  int count = 0;
  for (int f : group)
    for (size_t k = 0; k < faces[size_t(f)].size(); ++k) {
      const int a = faces[size_t(f)][k], b = faces[size_t(f)][(k + 1) % faces[size_t(f)].size()];
      if (removed.count(ukey(a, b))) continue;
      if (next.count(a)) return {};  // pinch
      next[a] = b;
      ++count;
    }
  if (next.empty()) return {};
  std::vector<int> loop;
  int v = next.begin()->first;
  do {
    loop.push_back(v);
    auto it = next.find(v);
    if (it == next.end()) return {};
    v = it->second;
  } while (v != loop.front() && int(loop.size()) <= count);
  if (int(loop.size()) != count) return {};
  return loop;
}

// Ear clipping of a simple counter-clockwise polygon; degenerate (collinear) ears are taken
// last so that straight corners do not produce zero-area triangles when avoidable.
std::vector<std::array<int, 3>> ear_clip(const std::vector<Eigen::Vector2d>& p) {
  std::vector<int> idx(p.size());
  for (size_t i = 0; i < p.size(); ++i) idx[i] = int(i);
  auto cross = [&](int a, int b, int c) {
    return (p[size_t(b)] - p[size_t(a)]).x() * (p[size_t(c)] - p[size_t(a)]).y() -
           (p[size_t(b)] - p[size_t(a)]).y() * (p[size_t(c)] - p[size_t(a)]).x();
  };
  double scale = 0;
  for (const auto& q : p) scale = std::max(scale, (q - p[0]).squaredNorm());
  const double eps = 1e-12 * scale;
  std::vector<std::array<int, 3>> tris;
  while (idx.size() > 3) {
    const size_t n = idx.size();
    int best = -1;
    double best_area = -1;
    for (size_t i = 0; i < n; ++i) {
      const int a = idx[(i + n - 1) % n], b = idx[i], c = idx[(i + 1) % n];
      const double ar = cross(a, b, c);
      if (ar <= eps) continue;
      bool empty = true;
      for (size_t j = 0; j < n && empty; ++j) {
        const int q = idx[j];
        if (q == a || q == b || q == c) continue;
        empty = !(cross(a, b, q) >= -eps && cross(b, c, q) >= -eps && cross(c, a, q) >= -eps);
      }
      if (empty && ar > best_area) best_area = ar, best = int(i);
    }
    if (best < 0) best = 0;  // only degenerate ears left
    const size_t i = size_t(best);
    tris.push_back({idx[(i + n - 1) % n], idx[i], idx[(i + 1) % n]});
    idx.erase(idx.begin() + long(i));
  }
  tris.push_back({idx[0], idx[1], idx[2]});
  return tris;
}

}  // namespace

StaggerResult stagger(const std::vector<std::vector<int>>& faces, const std::vector<std::array<int, 2>>& edges,
                      const std::vector<double>& score, const std::function<bool(const std::vector<int>&)>& accept) {
  StaggerResult out;
  const int ne = int(edges.size());
  std::map<std::pair<int, int>, int> eid;
  for (int e = 0; e < ne; ++e) eid[ukey(edges[size_t(e)][0], edges[size_t(e)][1])] = e;
  std::vector<std::vector<int>> edge_faces(static_cast<size_t>(ne));
  for (size_t f = 0; f < faces.size(); ++f)
    for (size_t k = 0; k < faces[f].size(); ++k)
      edge_faces[size_t(eid.at(ukey(faces[f][k], faces[f][(k + 1) % faces[f].size()])))].push_back(int(f));
  // G: per face and per vertex, the two incident edges of lowest score.
  std::vector<std::vector<int>> g(static_cast<size_t>(ne));
  auto link_lowest = [&](std::vector<int> es) {
    if (es.size() < 3) return;
    std::stable_sort(es.begin(), es.end(), [&](int a, int b) { return score[size_t(a)] < score[size_t(b)]; });
    g[size_t(es[0])].push_back(es[1]);
    g[size_t(es[1])].push_back(es[0]);
  };
  for (const auto& f : faces) {
    std::vector<int> es;
    for (size_t k = 0; k < f.size(); ++k) es.push_back(eid.at(ukey(f[k], f[(k + 1) % f.size()])));
    link_lowest(es);
  }
  std::map<int, std::vector<int>> vertex_edges;
  for (int e = 0; e < ne; ++e) vertex_edges[edges[size_t(e)][0]].push_back(e), vertex_edges[edges[size_t(e)][1]].push_back(e);
  for (auto& [v, es] : vertex_edges) {
    bool boundary = false;
    for (int e : es) boundary = boundary || edge_faces[size_t(e)].size() < 2;
    if (!boundary) link_lowest(es);
  }
  // Breadth-first 2-colouring; the start of every component gets the first colour.
  std::vector<int> colour(static_cast<size_t>(ne), -1);
  for (int s = 0; s < ne; ++s) {
    if (colour[size_t(s)] >= 0 || g[size_t(s)].empty()) continue;
    colour[size_t(s)] = 0;
    std::deque<int> q{s};
    while (!q.empty()) {
      const int e = q.front();
      q.pop_front();
      for (int o : g[size_t(e)]) {
        if (colour[size_t(o)] < 0) colour[size_t(o)] = 1 - colour[size_t(e)], q.push_back(o);
        else if (colour[size_t(o)] == colour[size_t(e)] && e < o) ++out.conflicts;
      }
    }
  }
  // Remove first-colour interior edges, merging at most one removal per face and keeping
  // every merged block a simple polygon.
  UnionFind uf(int(faces.size()));
  std::vector<std::vector<int>> members(faces.size());
  for (size_t f = 0; f < faces.size(); ++f) members[f] = {int(f)};
  std::vector<int> removals_in_face(faces.size(), 0);
  std::set<std::pair<int, int>> removed;
  for (int e = 0; e < ne; ++e) {
    if (colour[size_t(e)] != 0) continue;
    if (edge_faces[size_t(e)].size() != 2) {
      ++out.kept;
      continue;
    }
    const int fa = edge_faces[size_t(e)][0], fb = edge_faces[size_t(e)][1];
    const int ga = uf.find(fa), gb = uf.find(fb);
    // Only two quads merge (into a hexagon): merging irregular faces gives concave blocks.
    if (ga == gb || removals_in_face[size_t(fa)] || removals_in_face[size_t(fb)] || faces[size_t(fa)].size() != 4 ||
        faces[size_t(fb)].size() != 4) {
      ++out.kept;
      continue;
    }
    std::vector<int> group = members[size_t(ga)];
    group.insert(group.end(), members[size_t(gb)].begin(), members[size_t(gb)].end());
    removed.insert(ukey(edges[size_t(e)][0], edges[size_t(e)][1]));
    const std::vector<int> loop = merged_loop(faces, group, removed);
    if (loop.empty() || (accept && !accept(loop))) {
      removed.erase(ukey(edges[size_t(e)][0], edges[size_t(e)][1]));
      ++out.kept;
      continue;
    }
    uf.p[size_t(gb)] = ga;
    members[size_t(ga)] = group;
    members[size_t(gb)].clear();
    removals_in_face[size_t(fa)] = removals_in_face[size_t(fb)] = 1;
    out.removed.push_back(edges[size_t(e)]);
  }
  for (size_t f = 0; f < faces.size(); ++f)
    if (uf.find(int(f)) == int(f)) out.faces.push_back(members[f].size() == 1 ? faces[f] : merged_loop(faces, members[f], removed));
  return out;
}

namespace {

struct Chain {
  int length = 0;
  std::array<int, 2> second{-1, -1};  // the chain's second edge (where it can be broken)
};

// Straight lines of "vertical" edges (|ê·F| < 0.5) starting at open-edge vertices, continued
// through vertices within 30° of straight.
std::vector<Chain> sliding_chains(const Eigen::MatrixX3d& P, const std::vector<std::vector<int>>& faces,
                                  const std::vector<char>& on_open, const Eigen::MatrixX2d& fdir) {
  std::map<int, std::set<int>> adj;
  std::set<std::pair<int, int>> boundary;
  std::map<std::pair<int, int>, int> count;
  for (const auto& f : faces)
    for (size_t k = 0; k < f.size(); ++k) {
      const int a = f[k], b = f[(k + 1) % f.size()];
      adj[a].insert(b), adj[b].insert(a), count[ukey(a, b)]++;
    }
  for (const auto& [e, c] : count)
    if (c == 1) boundary.insert(e);
  auto dir = [&](int a, int b) { return Eigen::Vector3d(P.row(b) - P.row(a)).normalized(); };
  auto vertical = [&](int a, int b) {  // across the courses: small |e·F|
    const Eigen::Vector2d e = (P.row(b).head<2>() - P.row(a).head<2>()).normalized();
    const Eigen::Vector2d F = (0.5 * (fdir.row(a) + fdir.row(b))).normalized();
    return std::abs(e.dot(F)) < 0.5;
  };
  std::vector<Chain> out;
  for (int s = 0; s < int(on_open.size()); ++s) {
    if (!on_open[size_t(s)] || !adj.count(s)) continue;
    for (int t : adj[s]) {
      if (boundary.count(ukey(s, t)) || !vertical(s, t)) continue;
      Chain ch;
      int a = s, b = t;
      ch.length = 1;
      for (int guard = 0; guard < 100000; ++guard) {
        const Eigen::Vector3d d = dir(a, b);
        int nxt = -1;
        double bestc = std::cos(30.0 * M_PI / 180.0);
        for (int c : adj[b]) {
          if (c == a || boundary.count(ukey(b, c))) continue;
          const double cs = d.dot(dir(b, c));
          if (cs > bestc) bestc = cs, nxt = c;
        }
        if (nxt < 0 || on_open[size_t(nxt)]) break;
        if (ch.length == 1) ch.second = {b, nxt};
        a = b, b = nxt, ++ch.length;
      }
      out.push_back(ch);
    }
  }
  return out;
}

}  // namespace

int longest_sliding_chain(const Eigen::MatrixX3d& P, const std::vector<std::vector<int>>& faces,
                          const std::vector<char>& on_open, const Eigen::MatrixX2d& fdir) {
  int best = 0;
  for (const auto& c : sliding_chains(P, faces, on_open, fdir)) best = std::max(best, c.length);
  return best;
}

ShellBlocks tessellate(const Domain& domain, const HeightField& surface, const std::vector<SupportSpec>& supports,
                        const TessellationOptions& o, const std::string& where) {
  const auto t0 = Clock::now();
  ShellBlocks T;
  if (!(o.thickness > 0) || !std::isfinite(o.thickness))
    throw InvalidInput(where + "/thickness: must be positive (got " + std::to_string(o.thickness) + ")");
  const double A = domain_area(domain), P = domain_perimeter(domain);
  Eigen::Vector2d lo = domain.outer[0], hi = domain.outer[0];
  for (const auto& p : domain.outer) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double span = (hi - lo).minCoeff();
  // Block = two quads of Q along the course: #B ≈ #quads / 2 ≈ A / (2 d²).
  const double d = o.size > 0 ? o.size : std::sqrt(A / (2.0 * std::max(1, o.count)));
  if (o.form_spacing > 0 && d < 0.25 * o.form_spacing)
    throw InvalidInput(where + ": block size " + std::to_string(d) + " m is below a quarter of the form-diagram edge length (" +
                       std::to_string(o.form_spacing) + " m); use fewer blocks or a finer form diagram");
  if (d > 0.5 * span)
    throw InvalidInput(where + ": block size " + std::to_string(d) + " m is above half the span (" + std::to_string(span) +
                       " m); use more blocks");
  // --- Q: quad-dominant remesh at block resolution ---------------------------------------
  auto tq = Clock::now();
  FormGenerateOptions fo;
  fo.target_vertices = std::max(16, int(std::lround(A / (d * d) + P / (2 * d))));
  fo.domain_vertices = o.domain_vertices;
  fo.flow = o.heuristics;
  fo.remesh.tolerance = 0.1;
  GeneratedForm q = generate_form_diagram(domain, surface, supports, fo, where);
  if (o.size <= 0) {
    // #B ≈ #faces(Q) − #removed ≈ #faces − #quads/2 (irregular faces stay single blocks):
    // one correction of the quad resolution towards the requested count.
    int quads = 0;
    for (const auto& f : q.form.faces) quads += f.size() == 4;
    const double predicted = double(q.form.faces.size()) - 0.45 * quads;
    if (std::abs(predicted / o.count - 1.0) > 0.1) {
      const double ratio = predicted / o.count;
      fo.target_vertices = std::max(16, int(std::lround(fo.target_vertices / ratio)));
      q = generate_form_diagram(domain, surface, supports, fo, where);
    }
  }
  T.metrics.time_quad_mesh_s = since(tq);
  const auto tp = Clock::now();
  const Eigen::Index np = q.form.vertices.rows();
  T.points.resize(np, 3);
  for (Eigen::Index v = 0; v < np; ++v)
    T.points.row(v) << q.form.vertices(v, 0), q.form.vertices(v, 1), surface.height(q.form.vertices(v, 0), q.form.vertices(v, 1));
  T.point_supported = q.form.supported;
  T.quads = q.form.faces;
  // Edges of Q shorter than 0.15 d (two streamlines meeting the boundary almost at one point)
  // would make slivers of blocks: their ends are merged (supported / boundary end kept).
  {
    std::map<std::pair<int, int>, int> cnt;
    for (const auto& f : T.quads)
      for (size_t k = 0; k < f.size(); ++k) cnt[ukey(f[k], f[(k + 1) % f.size()])]++;
    std::vector<char> bnd(static_cast<size_t>(np), 0);
    for (const auto& [e, c] : cnt)
      if (c == 1) bnd[size_t(e.first)] = bnd[size_t(e.second)] = 1;
    UnionFind uf{static_cast<int>(np)};
    for (const auto& [e, c] : cnt) {
      const int a = uf.find(e.first), b = uf.find(e.second);
      if (a == b || (T.points.row(e.first) - T.points.row(e.second)).norm() >= 0.15 * d) continue;
      if (bnd[size_t(a)] != bnd[size_t(b)] || T.point_supported[size_t(a)] != T.point_supported[size_t(b)]) {
        const int keep = (bnd[size_t(a)] || T.point_supported[size_t(a)]) ? a : b, drop = keep == a ? b : a;
        uf.p[size_t(drop)] = keep;
      } else {
        T.points.row(a) = 0.5 * (T.points.row(a) + T.points.row(b));
        T.points(a, 2) = surface.height(T.points(a, 0), T.points(a, 1));
        uf.p[size_t(b)] = a;
      }
      ++T.metrics.short_edges_collapsed;
    }
    std::vector<std::vector<int>> nf;
    for (auto f : T.quads) {
      std::vector<int> g;
      for (int v : f) {
        const int r = uf.find(v);
        if (g.empty() || g.back() != r) g.push_back(r);
      }
      while (g.size() > 1 && g.front() == g.back()) g.pop_back();
      if (g.size() >= 3) nf.push_back(g);
    }
    T.quads = nf;
  }
  for (const auto& f : T.quads) T.metrics.quads += f.size() == 4;
  T.metrics.quad_mesh_faces = int(T.quads.size());
  // Vertex normals of the lifted Q (Newell normals of its faces, area weighted).
  T.normals = Eigen::MatrixX3d::Zero(np, 3);
  double surface_area = 0;
  for (const auto& f : T.quads) {
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < f.size(); ++k) n += Eigen::Vector3d(T.points.row(f[k])).cross(Eigen::Vector3d(T.points.row(f[(k + 1) % f.size()])));
    surface_area += 0.5 * n.norm();
    for (int v : f) T.normals.row(v) += 0.5 * n.transpose();
  }
  for (Eigen::Index v = 0; v < np; ++v) {
    Eigen::Vector3d n = T.normals.row(v);
    if (n.z() < 0) n = -n;
    T.normals.row(v) = n.norm() > 0 ? n.normalized() : Eigen::Vector3d(0, 0, 1);
  }
  // Edges, boundary, open edges.
  std::map<std::pair<int, int>, int> count;
  for (const auto& f : T.quads)
    for (size_t k = 0; k < f.size(); ++k) count[ukey(f[k], f[(k + 1) % f.size()])]++;
  std::vector<std::array<int, 2>> edges;
  std::vector<char> on_open(static_cast<size_t>(np), 0);
  for (const auto& [e, c] : count) {
    edges.push_back({e.first, e.second});
    if (c == 1 && !(T.point_supported[size_t(e.first)] && T.point_supported[size_t(e.second)]))
      on_open[size_t(e.first)] = on_open[size_t(e.second)] = 1;
  }
  // Thickness against the radius of curvature of S (smooth parts; creases excluded).
  double kmax = 0;
  for (const auto& e : edges) {
    const double ang = std::acos(std::clamp(T.normals.row(e[0]).dot(T.normals.row(e[1])), -1.0, 1.0));
    const double len = (T.points.row(e[0]) - T.points.row(e[1])).norm();
    if (ang < 30.0 * M_PI / 180.0 && len >= 0.3 * d) kmax = std::max(kmax, 2.0 * std::sin(0.5 * ang) / len);
  }
  T.metrics.min_radius_of_curvature = kmax > 0 ? 1.0 / kmax : std::numeric_limits<double>::infinity();
  if (0.5 * o.thickness >= T.metrics.min_radius_of_curvature)
    throw InvalidInput(where + "/thickness: " + std::to_string(o.thickness) + " m: half of it exceeds the smallest radius of curvature of the surface (" +
                       std::to_string(T.metrics.min_radius_of_curvature) + " m); the blocks would self-intersect");
  // --- F: 2-RoSy field parallel to the open edges (else to the boundary) -------------------
  std::vector<char> aligned(q.mesh.constrained_edges.size(), 0);
  bool any_open = false;
  for (size_t e = 0; e < aligned.size(); ++e) {
    const auto [a, b] = q.mesh.constrained_edges[e];
    const bool boundary = q.mesh.constrained_edge_curve[e] < kInteriorCurveBase;
    const bool open = boundary && !(q.mesh_supported[size_t(a)] && q.mesh_supported[size_t(b)]);
    aligned[e] = open;
    any_open = any_open || open;
  }
  if (!any_open)
    for (size_t e = 0; e < aligned.size(); ++e) aligned[e] = q.mesh.constrained_edge_curve[e] < kInteriorCurveBase;
  const Eigen::VectorXcd F2 = solve_rosy_field(q.mesh, aligned, 2);
  // F at the pattern vertices: nearest domain-mesh vertex (bucket grid).
  Eigen::MatrixX2d fdir(np, 2);
  {
    const double cell = std::max(q.mesh.mean_edge_length, 1e-12);
    std::map<std::pair<int, int>, std::vector<int>> grid;
    for (Eigen::Index v = 0; v < q.mesh.V.rows(); ++v)
      grid[{int(std::floor(q.mesh.V(v, 0) / cell)), int(std::floor(q.mesh.V(v, 1) / cell))}].push_back(int(v));
    for (Eigen::Index v = 0; v < np; ++v) {
      const Eigen::Vector2d p = q.form.vertices.row(v);
      const int ci = int(std::floor(p.x() / cell)), cj = int(std::floor(p.y() / cell));
      int best = -1;
      double bd = INFINITY;
      for (int r = 1; best < 0 && r < 64; ++r)
        for (int j = cj - r; j <= cj + r; ++j)
          for (int i = ci - r; i <= ci + r; ++i) {
            auto it = grid.find({i, j});
            if (it == grid.end()) continue;
            for (int w : it->second) {
              const double dd = (q.mesh.V.row(w).transpose() - p).squaredNorm();
              if (dd < bd) bd = dd, best = w;
            }
          }
      const double th = std::arg(F2[best]) / 2.0;
      fdir.row(v) << std::cos(th), std::sin(th);
    }
  }
  // Alignment score s(e) = |ê·F(e)| (Eq. 21, unit edge so scores compare across lengths).
  std::vector<double> score(edges.size());
  for (size_t e = 0; e < edges.size(); ++e) {
    const auto [a, b] = edges[e];
    const Eigen::Vector2d ed = (q.form.vertices.row(b) - q.form.vertices.row(a)).normalized();
    std::complex<double> fa = std::polar(1.0, 2 * std::atan2(fdir(a, 1), fdir(a, 0))),
                         fb = std::polar(1.0, 2 * std::atan2(fdir(b, 1), fdir(b, 0)));
    const double th = std::arg(fa + fb) / 2.0;
    score[e] = std::abs(ed.dot(Eigen::Vector2d(std::cos(th), std::sin(th))));
  }
  T.metrics.max_sliding_chain_quads = longest_sliding_chain(T.points, T.quads, on_open, fdir);
  auto convex_in_plan = [&](const std::vector<int>& loop) {  // within 10°: no L, U or zigzag blocks
    for (size_t k = 0; k < loop.size(); ++k) {
      const Eigen::Vector2d p0 = T.points.row(loop[(k + loop.size() - 1) % loop.size()]).head<2>(),
                            p1 = T.points.row(loop[k]).head<2>(), p2 = T.points.row(loop[(k + 1) % loop.size()]).head<2>();
      const Eigen::Vector2d u = p1 - p0, w = p2 - p1;
      if (u.x() * w.y() - u.y() * w.x() < -std::sin(10.0 * M_PI / 180.0) * u.norm() * w.norm()) return false;
    }
    return true;
  };
  StaggerResult st = stagger(T.quads, edges, score, convex_in_plan);
  T.removed = st.removed;
  T.metrics.removed_edges = int(st.removed.size());
  T.metrics.coloring_conflicts = st.conflicts;
  T.metrics.conflicts_kept = st.kept;
  // Past the paper: a straight head-joint line of two or more blocks from an open edge can still
  // slide out where Q's courses turn; it is broken by merging the two blocks on its second edge.
  std::vector<std::vector<int>> block_faces = st.faces;
  for (int it = 0; it < 200; ++it) {
    std::map<std::pair<int, int>, std::vector<int>> eb;
    for (size_t b = 0; b < block_faces.size(); ++b)
      for (size_t k = 0; k < block_faces[b].size(); ++k)
        eb[ukey(block_faces[b][k], block_faces[b][(k + 1) % block_faces[b].size()])].push_back(int(b));
    std::set<int> touched;
    bool changed = false;
    for (const auto& c : sliding_chains(T.points, block_faces, on_open, fdir)) {
      if (c.length < 2) continue;
      const auto it2 = eb.find(ukey(c.second[0], c.second[1]));
      if (it2 == eb.end() || it2->second.size() != 2) continue;
      const int i = it2->second[0], j = it2->second[1];
      if (touched.count(i) || touched.count(j)) continue;
      const std::vector<int> merged = merged_loop(block_faces, {i, j}, {ukey(c.second[0], c.second[1])});
      if (merged.empty() || merged.size() > 10 || !convex_in_plan(merged)) continue;
      block_faces[size_t(i)] = merged;
      block_faces[size_t(j)].clear();
      touched.insert(i), touched.insert(j);
      ++T.metrics.chain_breaks;
      changed = true;
    }
    block_faces.erase(std::remove_if(block_faces.begin(), block_faces.end(), [](const auto& f) { return f.empty(); }),
                      block_faces.end());
    if (!changed) break;
  }
  // Blocks that are not convex in plan (irregular faces of Q near its cones) self-intersect once
  // extruded along tilted normals: split them into convex pieces (ear clipping, then
  // Hertel–Mehlhorn merging of adjacent triangles while the union stays convex).
  {
    std::vector<std::vector<int>> split;
    for (const auto& f : block_faces) {
      if (convex_in_plan(f)) {
        split.push_back(f);
        continue;
      }
      std::vector<Eigen::Vector2d> q2;
      for (int v : f) q2.push_back(T.points.row(v).head<2>().transpose());
      std::vector<std::vector<int>> parts;
      for (const auto& tri : ear_clip(q2)) parts.push_back({f[size_t(tri[0])], f[size_t(tri[1])], f[size_t(tri[2])]});
      for (bool merged = true; merged;) {
        merged = false;
        for (size_t i = 0; i < parts.size() && !merged; ++i)
          for (size_t j = i + 1; j < parts.size() && !merged; ++j)
            for (size_t k = 0; k < parts[i].size() && !merged; ++k) {
              const int a = parts[i][k], b = parts[i][(k + 1) % parts[i].size()];
              bool shared = false;
              for (size_t l = 0; l < parts[j].size(); ++l)
                shared = shared || (parts[j][l] == b && parts[j][(l + 1) % parts[j].size()] == a);
              if (!shared) continue;
              const std::vector<int> m = merged_loop(parts, {int(i), int(j)}, {ukey(a, b)});
              if (m.empty() || !convex_in_plan(m)) continue;
              parts[i] = m;
              parts.erase(parts.begin() + long(j));
              merged = true;
            }
      }
      T.metrics.nonconvex_split += 1;
      for (auto& p2 : parts) split.push_back(std::move(p2));
    }
    block_faces = std::move(split);
  }
  T.metrics.max_sliding_chain = longest_sliding_chain(T.points, block_faces, on_open, fdir);
  st.faces = block_faces;
  const int nb = int(st.faces.size());
  T.metrics.blocks = nb;
  T.info.resize(size_t(nb));
  for (int b = 0; b < nb; ++b) {
    T.info[size_t(b)].id = b;
    T.info[size_t(b)].polygon = st.faces[size_t(b)];
    T.metrics.block_degree_histogram[int(st.faces[size_t(b)].size())]++;
    T.metrics.hexagons += st.faces[size_t(b)].size() == 6;
  }
  // Adjacency and courses.
  std::map<std::pair<int, int>, std::vector<int>> edge_blocks;
  for (int b = 0; b < nb; ++b) {
    const auto& f = st.faces[size_t(b)];
    for (size_t k = 0; k < f.size(); ++k) edge_blocks[ukey(f[k], f[(k + 1) % f.size()])].push_back(b);
  }
  std::vector<std::map<int, double>> nbr(static_cast<size_t>(nb));
  const double h = 0.5 * o.thickness;
  auto top = [&](int v) { return Eigen::Vector3d(T.points.row(v) + h * T.normals.row(v)); };
  auto bot = [&](int v) { return Eigen::Vector3d(T.points.row(v) - h * T.normals.row(v)); };
  std::vector<char> on_boundary(static_cast<size_t>(np), 0);
  for (const auto& [e, bs] : edge_blocks)
    if (bs.size() == 1) on_boundary[size_t(e.first)] = on_boundary[size_t(e.second)] = 1;
  for (const auto& [e, bs] : edge_blocks) {
    if (T.point_supported[size_t(e.first)] && T.point_supported[size_t(e.second)])
      for (int b : bs) T.info[size_t(b)].supported = true;  // boundary supports and walls
    if (bs.size() == 2) {
      const double area = 0.5 * (bot(e.second) - bot(e.first)).cross(top(e.first) - bot(e.first)).norm() +
                          0.5 * (top(e.second) - bot(e.second)).cross(top(e.first) - bot(e.second)).norm();
      nbr[size_t(bs[0])][bs[1]] += area;
      nbr[size_t(bs[1])][bs[0]] += area;
    }
  }
  for (int b = 0; b < nb; ++b)  // point supports (pillars) inside the domain
    for (int v : st.faces[size_t(b)])
      if (T.point_supported[size_t(v)] && !on_boundary[size_t(v)]) T.info[size_t(b)].supported = true;
  for (int b = 0; b < nb; ++b)
    for (const auto& [o2, a] : nbr[size_t(b)]) T.info[size_t(b)].neighbours.push_back(o2), T.info[size_t(b)].interface_area.push_back(a);
  {
    std::deque<int> qq;
    std::vector<int> depth(static_cast<size_t>(nb), -1);
    for (int b = 0; b < nb; ++b) {
      bool seed = false;
      for (int v : st.faces[size_t(b)]) seed = seed || (any_open ? on_open[size_t(v)] != 0 : T.point_supported[size_t(v)] != 0);
      if (seed) depth[size_t(b)] = 0, qq.push_back(b);
    }
    while (!qq.empty()) {
      const int b = qq.front();
      qq.pop_front();
      for (int o2 : T.info[size_t(b)].neighbours)
        if (depth[size_t(o2)] < 0) depth[size_t(o2)] = depth[size_t(b)] + 1, qq.push_back(o2);
    }
    for (int b = 0; b < nb; ++b) T.info[size_t(b)].course = std::max(0, depth[size_t(b)]);
  }
  // Open-edge chains (for pictures and manifests).
  for (const auto& [e, bs] : edge_blocks)
    if (bs.size() == 1 && on_open[size_t(e.first)] && on_open[size_t(e.second)] &&
        !(T.point_supported[size_t(e.first)] && T.point_supported[size_t(e.second)]))
      T.open_edge_points.push_back({e.first, e.second});
  T.metrics.time_pattern_s = since(tp);
  // --- solids -----------------------------------------------------------------------------
  const auto ts = Clock::now();
  T.solids.resize(size_t(nb));
  T.checks.resize(size_t(nb));
  T.layout.resize(size_t(nb));
  T.thickness = o.thickness;
  for (int b = 0; b < nb; ++b) {
    const auto& f = st.faces[size_t(b)];
    const int k = int(f.size());
    Block blk;
    blk.vertices.resize(2 * k + 2, 3);
    // Side faces along the vertex normals of S: neighbours share their side faces exactly (the
    // quads are twisted where the normals along an edge turn about it).
    for (int i = 0; i < k; ++i) {
      const int v = f[size_t(i)];
      blk.vertices.row(i) = top(v).transpose();
      blk.vertices.row(k + i) = bot(v).transpose();
    }
    // Extrados and intrados: fans around the block's centre lifted onto S ± t/2 (a fan from a
    // corner would make degenerate triangles at the straight corners of a merged hexagon).
    {
      Eigen::Vector2d c = Eigen::Vector2d::Zero();
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      for (int v : f) c += T.points.row(v).head<2>().transpose(), n += T.normals.row(v).transpose();
      c /= double(k);
      n.normalize();
      const Eigen::Vector3d pc(c.x(), c.y(), surface.height(c.x(), c.y()));
      blk.vertices.row(2 * k) = (pc + h * n).transpose();
      blk.vertices.row(2 * k + 1) = (pc - h * n).transpose();
    }
    bool star = true;
    {
      const Eigen::Vector2d c = blk.vertices.row(2 * k).head<2>();
      for (int i = 0; i < k && star; ++i) {
        const Eigen::Vector2d a = T.points.row(f[size_t(i)]).head<2>(), bq = T.points.row(f[size_t((i + 1) % k)]).head<2>();
        star = (a - c).x() * (bq - c).y() - (a - c).y() * (bq - c).x() > 1e-9 * d * d;
      }
    }
    ShellBlockLayout& lay = T.layout[size_t(b)];
    lay.corners = k;
    auto add_face = [&blk](std::vector<int>& role, std::vector<int> face) {
      role.push_back(int(blk.faces.size()));
      blk.faces.push_back(std::move(face));
    };
    if (star) {
      lay.extrados_centre = 2 * k, lay.intrados_centre = 2 * k + 1;
      for (int i = 0; i < k; ++i) add_face(lay.extrados_faces, {2 * k, i, (i + 1) % k});
      for (int i = 0; i < k; ++i) add_face(lay.intrados_faces, {2 * k + 1, k + (i + 1) % k, k + i});
    } else {  // not star-shaped from its centre: ear clipping in plan (centre vertices unused)
      std::vector<Eigen::Vector2d> q2;
      for (int v : f) q2.push_back(T.points.row(v).head<2>().transpose());
      for (const auto& tri : ear_clip(q2)) {
        add_face(lay.extrados_faces, {tri[0], tri[1], tri[2]});
        add_face(lay.intrados_faces, {k + tri[0], k + tri[2], k + tri[1]});
      }
      blk.vertices.conservativeResize(2 * k, 3);
    }
    for (int i = 0; i < k; ++i) {
      const int j = (i + 1) % k;
      // Side quad (b_i, b_j, t_j, t_i); the diagonal joins the bottom of the smaller global
      // vertex id to the top of the larger, so both neighbours split it the same way.
      if (f[size_t(i)] < f[size_t(j)]) {
        add_face(lay.side_faces, {k + i, k + j, j});
        add_face(lay.side_faces, {k + i, j, i});
      } else {
        add_face(lay.side_faces, {k + i, k + j, i});
        add_face(lay.side_faces, {k + j, j, i});
      }
    }
    BlockInfo& inf = T.info[size_t(b)];
    inf.mass = mass_properties(blk);
    // Concavity: largest distance of a vertex outside one of the block's face planes.
    double diam = 0, depth = 0;
    const int nvb = int(blk.vertices.rows());
    for (int i = 0; i < nvb; ++i)
      for (int j = i + 1; j < nvb; ++j) diam = std::max(diam, (blk.vertices.row(i) - blk.vertices.row(j)).norm());
    for (const auto& face : blk.faces) {
      const Eigen::Vector3d a = blk.vertices.row(face[0]), bb = blk.vertices.row(face[1]), c = blk.vertices.row(face[2]);
      const Eigen::Vector3d n = (bb - a).cross(c - a).normalized();
      for (int i = 0; i < nvb; ++i) depth = std::max(depth, n.dot(Eigen::Vector3d(blk.vertices.row(i)) - a));
    }
    inf.concavity = diam > 0 ? depth / diam : 0.0;
    inf.convex = inf.concavity <= o.convex_tolerance;
    T.metrics.non_convex_blocks += !inf.convex;
    T.metrics.volume_sum += inf.mass.volume;
    T.checks[size_t(b)] = check_solid(blk);
    T.metrics.invalid_solids += !T.checks[size_t(b)].ok() || inf.mass.volume <= 0;
    T.solids[size_t(b)] = std::move(blk);
  }
  T.metrics.shell_volume = surface_area * o.thickness;
  T.metrics.time_solids_s = since(ts);
  T.metrics.time_total_s = since(t0);
  return T;
}

}  // namespace masonry::gen
