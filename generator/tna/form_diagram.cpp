#include "generator/tna/form_diagram.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <queue>
#include <set>

#include "generator/core/errors.h"

namespace masonry::gen {
namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) { return parent[a] == a ? a : parent[a] = find(parent[a]); }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

double face_area(const Eigen::MatrixX2d& V, const std::vector<int>& f) {
  double a = 0.0;
  for (size_t k = 0; k < f.size(); ++k) {
    const Eigen::Vector2d p = V.row(f[k]), q = V.row(f[(k + 1) % f.size()]);
    a += cross2(p, q);
  }
  return 0.5 * a;
}

int orient(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c, double eps) {
  const double v = cross2(b - a, c - a);
  return v > eps ? 1 : (v < -eps ? -1 : 0);
}

// Proper crossing or overlap of two segments that share no endpoint, or collinear overlap
// of segments sharing one endpoint.
bool bad_pair(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c, const Eigen::Vector2d& d,
              bool share, double eps) {
  auto within = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
    return std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) && std::min(p.y(), q.y()) <= r.y() &&
           r.y() <= std::max(p.y(), q.y());
  };
  const int o1 = orient(a, b, c, eps), o2 = orient(a, b, d, eps), o3 = orient(c, d, a, eps), o4 = orient(c, d, b, eps);
  if (share) {
    if (o1 != 0 || o2 != 0) return false;
    // collinear, sharing an endpoint: overlap if they point the same way
    const Eigen::Vector2d s = (a == c || a == d) ? a : b;
    const Eigen::Vector2d u = ((a == s) ? b : a) - s, v = ((c == s) ? d : c) - s;
    return u.dot(v) > 0;
  }
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == 0 && within(a, b, c)) || (o2 == 0 && within(a, b, d)) || (o3 == 0 && within(c, d, a)) ||
         (o4 == 0 && within(c, d, b));
}

void check_no_crossings(const Eigen::MatrixX2d& V, const std::vector<std::array<int, 2>>& edges,
                        const std::string& where) {
  if (edges.empty()) return;
  const Eigen::Vector2d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
  const double scale = std::max((hi - lo).norm(), 1e-300);
  const double eps = 1e-13 * scale * scale;
  const int n = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(edges.size()))));
  const Eigen::Vector2d cell = ((hi - lo) / n).cwiseMax(1e-300);
  std::vector<std::vector<int>> buckets(static_cast<size_t>(n) * n);
  auto idx = [&](double v, int axis) {
    return std::clamp(static_cast<int>(std::floor((v - lo[axis]) / cell[axis])), 0, n - 1);
  };
  for (size_t e = 0; e < edges.size(); ++e) {
    const Eigen::Vector2d a = V.row(edges[e][0]), b = V.row(edges[e][1]);
    for (int i = idx(std::min(a.x(), b.x()), 0); i <= idx(std::max(a.x(), b.x()), 0); ++i)
      for (int j = idx(std::min(a.y(), b.y()), 1); j <= idx(std::max(a.y(), b.y()), 1); ++j)
        buckets[static_cast<size_t>(j) * n + i].push_back(static_cast<int>(e));
  }
  std::set<std::pair<int, int>> tested;
  for (const auto& bucket : buckets)
    for (size_t p = 0; p < bucket.size(); ++p)
      for (size_t q = p + 1; q < bucket.size(); ++q) {
        const int e = bucket[p], f = bucket[q];
        if (!tested.insert({e, f}).second) continue;
        const auto &E = edges[e], &G = edges[f];
        const bool share = E[0] == G[0] || E[0] == G[1] || E[1] == G[0] || E[1] == G[1];
        if (bad_pair(V.row(E[0]), V.row(E[1]), V.row(G[0]), V.row(G[1]), share, eps))
          throw InvalidInput(where + ": edges (" + std::to_string(E[0]) + "," + std::to_string(E[1]) + ") and (" +
                             std::to_string(G[0]) + "," + std::to_string(G[1]) + ") cross or overlap");
      }
}

}  // namespace

void apply_supports(FormDiagram& form, const std::vector<SupportSpec>& supports, double tol) {
  const int n = static_cast<int>(form.vertices.rows());
  // Boundary loops of the diagram: undirected edges used by one face.
  std::map<std::pair<int, int>, int> count;
  for (const auto& f : form.faces)
    for (size_t k = 0; k < f.size(); ++k) {
      const int a = f[k], b = f[(k + 1) % f.size()];
      count[{std::min(a, b), std::max(a, b)}]++;
    }
  UnionFind uf(n);
  std::vector<char> on_boundary(n, 0);
  for (const auto& [e, c] : count)
    if (c == 1) {
      uf.unite(e.first, e.second);
      on_boundary[e.first] = on_boundary[e.second] = 1;
    }
  std::map<int, std::pair<Eigen::Vector2d, Eigen::Vector2d>> box;  // loop root -> bbox
  for (int i = 0; i < n; ++i)
    if (on_boundary[i]) {
      const Eigen::Vector2d p = form.vertices.row(i);
      auto it = box.find(uf.find(i));
      if (it == box.end()) box[uf.find(i)] = {p, p};
      else it->second = {it->second.first.cwiseMin(p), it->second.second.cwiseMax(p)};
    }
  int outer = -1;
  double best = -1;
  for (const auto& [root, b] : box) {
    const Eigen::Vector2d d = b.second - b.first;
    if (d.x() * d.y() > best) best = d.x() * d.y(), outer = root;
  }
  for (size_t s = 0; s < supports.size(); ++s) {
    const auto& spec = supports[s];
    int caught = 0;
    for (int i = 0; i < n; ++i) {
      bool hit = false;
      switch (spec.kind) {
        case SupportSpec::Kind::BoundaryOuter: hit = on_boundary[i] && uf.find(i) == outer; break;
        case SupportSpec::Kind::BoundaryAll: hit = on_boundary[i]; break;
        case SupportSpec::Kind::Polyline: hit = polyline_distance(spec.points, form.vertices.row(i)) <= tol; break;
        case SupportSpec::Kind::Point: break;
      }
      if (hit) form.supported[i] = form.pinned[i] = 1, ++caught;
    }
    if (spec.kind == SupportSpec::Kind::Point) {
      int nearest = -1;
      double d = INFINITY;
      for (int i = 0; i < n; ++i) {
        const double di = (form.vertices.row(i).transpose() - spec.points[0]).norm();
        if (di < d) d = di, nearest = i;
      }
      if (nearest >= 0 && d <= tol) form.supported[nearest] = form.pinned[nearest] = 1, ++caught;
    }
    if (caught == 0)
      throw InvalidInput("supports/" + std::to_string(s) + ": no form-diagram vertex within " + std::to_string(tol) +
                         " of this support (outside the domain?)");
  }
}

FormDiagram make_grid_form_diagram(const Domain& domain, int nx, int ny, const std::vector<SupportSpec>& supports,
                                   double snap_tolerance) {
  if (nx < 1 || ny < 1) throw InvalidInput("form_diagram/grid: nx and ny must be >= 1");
  Eigen::Vector2d lo = domain.outer[0], hi = domain.outer[0];
  for (const auto& p : domain.outer) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector2d h((hi.x() - lo.x()) / nx, (hi.y() - lo.y()) / ny);
  const double tol = 1e-9 * (hi - lo).norm();
  auto node = [&](int i, int j) { return Eigen::Vector2d(lo.x() + i * h.x(), lo.y() + j * h.y()); };
  std::vector<char> inside(static_cast<size_t>(nx + 1) * (ny + 1));
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) inside[static_cast<size_t>(j) * (nx + 1) + i] = contains(domain, node(i, j), tol);
  auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  std::vector<std::vector<int>> cells;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      std::vector<int> c = {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)};
      bool ok = true;
      for (int v : c) ok = ok && inside[v];
      // the cell centre must be inside too (cells spanning a hole)
      ok = ok && contains(domain, node(i, j) + 0.5 * h, tol);
      if (ok) cells.push_back(c);
    }
  if (cells.empty()) throw InvalidInput("form_diagram/grid: no grid cell lies inside the domain (increase nx, ny)");
  std::map<int, int> remap;
  for (const auto& c : cells)
    for (int v : c) remap.emplace(v, 0);
  FormDiagram f;
  f.vertices.resize(static_cast<Eigen::Index>(remap.size()), 2);
  int k = 0;
  for (auto& [old, nw] : remap) {
    nw = k;
    f.vertices.row(k++) = node(old % (nx + 1), old / (nx + 1));
  }
  for (auto& c : cells)
    for (int& v : c) v = remap[v];
  f.faces = cells;
  f.face_loaded.assign(cells.size(), 1);
  f.supported.assign(k, 0);
  f.pinned.assign(k, 0);
  f.support_z = Eigen::VectorXd::Zero(k);
  f.load_factor = Eigen::VectorXd::Ones(k);
  apply_supports(f, supports, snap_tolerance > 0 ? snap_tolerance : 0.5 * h.minCoeff());
  return f;
}

namespace {

constexpr double kMinScale = 1e-300;     // guards the plan diagonal of a degenerate diagram
constexpr double kZeroArea = 1e-14;      // × diag²: a face with less |area| is degenerate
constexpr double kZeroLength = 1e-12;    // × diag: an edge shorter than this is degenerate

// Per-vertex and per-face arrays sized to the diagram (missing entries: unsupported, loaded,
// z = 0, load factor 1); supports are pinned.
void normalise_arrays(FormDiagram& form, const std::string& where) {
  const int n = static_cast<int>(form.vertices.rows());
  if (n == 0) throw InvalidInput(where + ": form diagram has no vertices");
  if (!form.vertices.allFinite()) throw InvalidInput(where + ": form diagram has non-finite vertex coordinates");
  if (form.supported.size() != static_cast<size_t>(n)) form.supported.resize(n, 0);
  if (form.pinned.size() != static_cast<size_t>(n)) form.pinned.resize(n, 0);
  if (form.face_loaded.size() != form.faces.size()) form.face_loaded.resize(form.faces.size(), 1);
  if (form.support_z.size() != n) form.support_z = Eigen::VectorXd::Zero(n);
  if (form.load_factor.size() != n) form.load_factor = Eigen::VectorXd::Ones(n);
  for (int i = 0; i < n; ++i)
    if (form.supported[i]) form.pinned[i] = 1;
}

// Checks each face (>= 3 distinct vertices in range, non-zero area), orients it counter-
// clockwise and returns directed edge -> face (each directed edge used once).
std::map<std::pair<int, int>, int> orient_faces(FormDiagram& form, double diag, const std::string& where) {
  const int n = static_cast<int>(form.vertices.rows());
  std::map<std::pair<int, int>, int> half;
  for (size_t fi = 0; fi < form.faces.size(); ++fi) {
    auto& f = form.faces[fi];
    const std::string fw = where + ": faces/" + std::to_string(fi);
    if (f.size() < 3) throw InvalidInput(fw + ": a face needs at least 3 vertices");
    for (int v : f)
      if (v < 0 || v >= n) throw InvalidInput(fw + ": vertex index " + std::to_string(v) + " out of range");
    if (std::set<int>(f.begin(), f.end()).size() != f.size()) throw InvalidInput(fw + ": repeated vertex");
    const double a = face_area(form.vertices, f);
    if (std::abs(a) <= kZeroArea * diag * diag) throw InvalidInput(fw + ": face has zero area");
    if (a < 0) std::reverse(f.begin(), f.end());
    for (size_t k = 0; k < f.size(); ++k) {
      const int a0 = f[k], b0 = f[(k + 1) % f.size()];
      if (!half.emplace(std::make_pair(a0, b0), static_cast<int>(fi)).second)
        throw InvalidInput(fw + ": edge (" + std::to_string(a0) + "," + std::to_string(b0) +
                           ") is shared with another face in the same direction (overlapping faces)");
    }
  }
  return half;
}

// Undirected edges in face order, oriented as first met (the face on their left), with their
// (left, right) faces (right -1 on the boundary).
struct UndirectedEdges {
  std::vector<std::array<int, 2>> edges;
  std::vector<std::array<int, 2>> faces;
};

UndirectedEdges undirected_edges(const FormDiagram& form, const std::map<std::pair<int, int>, int>& half,
                                 double diag, const std::string& where) {
  UndirectedEdges u;
  std::set<std::pair<int, int>> seen;
  for (size_t fi = 0; fi < form.faces.size(); ++fi) {
    const auto& f = form.faces[fi];
    for (size_t k = 0; k < f.size(); ++k) {
      const int a = f[k], b = f[(k + 1) % f.size()];
      if (!seen.insert({std::min(a, b), std::max(a, b)}).second) continue;
      auto tw = half.find({b, a});
      u.edges.push_back({a, b});
      u.faces.push_back({static_cast<int>(fi), tw == half.end() ? -1 : tw->second});
      if ((form.vertices.row(a) - form.vertices.row(b)).norm() <= kZeroLength * diag)
        throw InvalidInput(where + ": edge (" + std::to_string(a) + "," + std::to_string(b) + ") has zero length");
    }
  }
  return u;
}

// V_U (unknown_of_vertex, unsupported), E_U (edges with an unsupported end) with their dual
// edges and open flags, and the E_U star of every vertex.
void unsupported_graph(const FormDiagram& form, const UndirectedEdges& all, const std::string& where, TnaTopology& t) {
  const int n = t.num_vertices;
  t.unknown_of_vertex.assign(n, -1);
  int num_supported = 0;
  for (int i = 0; i < n; ++i) {
    if (form.supported[i]) {
      ++num_supported;
      continue;
    }
    t.unknown_of_vertex[i] = static_cast<int>(t.unsupported.size());
    t.unsupported.push_back(i);
  }
  if (num_supported == 0) throw InvalidInput(where + ": the form diagram has no supported vertex");
  for (size_t e = 0; e < all.edges.size(); ++e) {
    const auto [a, b] = all.edges[e];
    if (form.supported[a] && form.supported[b]) continue;
    t.edges.push_back(all.edges[e]);
    t.open_edge.push_back(all.faces[e][1] < 0);
    t.dual_edges.push_back({all.faces[e][0], all.faces[e][1]});
  }
  const int m = static_cast<int>(t.edges.size());
  t.vertex_edges.assign(n, {});
  for (int e = 0; e < m; ++e)
    for (int k = 0; k < 2; ++k) t.vertex_edges[t.edges[e][k]].push_back(e);
}

// Open-edge chains: open edges joined through unsupported vertices; each is one dual vertex
// after the faces (the right end of its edges' dual edges).
void open_edge_chains(const std::string& where, TnaTopology& t) {
  const int m = static_cast<int>(t.edges.size());
  UnionFind uf(m);
  for (int v : t.unsupported) {
    std::vector<int> open;
    for (int e : t.vertex_edges[v])
      if (t.open_edge[e]) open.push_back(e);
    if (open.size() != 0 && open.size() != 2)
      throw InvalidInput(where + ": unsupported vertex " + std::to_string(v) +
                         " has a non-manifold boundary (" + std::to_string(open.size()) + " open edges)");
    if (open.size() == 2) uf.unite(open[0], open[1]);
  }
  std::map<int, int> chain_of_root;
  for (int e = 0; e < m; ++e) {
    if (!t.open_edge[e]) continue;
    auto [it, fresh] = chain_of_root.emplace(uf.find(e), static_cast<int>(t.chains.size()));
    if (fresh) t.chains.emplace_back();
    t.chains[it->second].push_back(e);
    t.dual_edges[e][1] = t.num_faces + it->second;
  }
  t.num_dual_vertices = t.num_faces + static_cast<int>(t.chains.size());
}

// Supported groups around which Γ* closes: every dual endpoint of the group's E_U star
// appears exactly twice.
void closed_support_groups(const FormDiagram& form, const UndirectedEdges& all, TnaTopology& t) {
  const int n = t.num_vertices;
  UnionFind groups(n);
  for (const auto& [a, b] : all.edges)
    if (form.supported[a] && form.supported[b]) groups.unite(a, b);
  std::map<int, std::vector<int>> members;
  for (int i = 0; i < n; ++i)
    if (form.supported[i]) members[groups.find(i)].push_back(i);
  for (const auto& [root, vs] : members) {
    std::map<int, int> seen_dual;
    for (int v : vs)
      for (int e : t.vertex_edges[v]) seen_dual[t.dual_edges[e][0]]++, seen_dual[t.dual_edges[e][1]]++;
    bool closed = !seen_dual.empty();
    for (const auto& [dv, c] : seen_dual) closed = closed && c == 2;
    if (closed) t.closed_support_groups.push_back(vs);
  }
}

// Unsupported vertices: degree >= 2, and every component reaches a support.
void check_unsupported_reach(const FormDiagram& form, const TnaTopology& t, const std::string& where) {
  const int n = t.num_vertices;
  for (int v : t.unsupported) {
    if (t.vertex_edges[v].size() < 2)
      throw InvalidInput(where + ": unsupported vertex " + std::to_string(v) +
                         (t.vertex_edges[v].empty() ? " is on no edge" : " is dangling (one edge)"));
  }
  std::vector<char> reached(n, 0);
  std::queue<int> q;
  for (int i = 0; i < n; ++i)
    if (form.supported[i]) reached[i] = 1, q.push(i);
  while (!q.empty()) {
    const int v = q.front();
    q.pop();
    for (int e : t.vertex_edges[v]) {
      const int o = t.edges[e][0] == v ? t.edges[e][1] : t.edges[e][0];
      if (!reached[o]) reached[o] = 1, q.push(o);
    }
  }
  for (int v : t.unsupported)
    if (!reached[v])
      throw InvalidInput(where + ": unsupported vertex " + std::to_string(v) +
                         " belongs to a component that touches no support");
}

// Dual components: pin one vertex of each (Eq. 13 per component).
void pin_dual_components(TnaTopology& t) {
  std::vector<std::vector<int>> dual_adj(t.num_dual_vertices);
  for (size_t e = 0; e < t.edges.size(); ++e) {
    dual_adj[t.dual_edges[e][0]].push_back(t.dual_edges[e][1]);
    dual_adj[t.dual_edges[e][1]].push_back(t.dual_edges[e][0]);
  }
  std::vector<char> dseen(t.num_dual_vertices, 0);
  std::queue<int> q;
  for (int s = 0; s < t.num_dual_vertices; ++s) {
    if (dseen[s]) continue;
    t.dual_pins.push_back(s);
    dseen[s] = 1;
    q.push(s);
    while (!q.empty()) {
      const int v = q.front();
      q.pop();
      for (int o : dual_adj[v])
        if (!dseen[o]) dseen[o] = 1, q.push(o);
    }
  }
}

}  // namespace

TnaTopology prepare_form_diagram(FormDiagram& form, const std::string& where) {
  normalise_arrays(form, where);
  const Eigen::Vector2d lo = form.vertices.colwise().minCoeff(), hi = form.vertices.colwise().maxCoeff();
  const double diag = std::max((hi - lo).norm(), kMinScale);
  const std::map<std::pair<int, int>, int> half = orient_faces(form, diag, where);
  const UndirectedEdges all = undirected_edges(form, half, diag, where);
  check_no_crossings(form.vertices, all.edges, where);
  TnaTopology t;
  t.num_vertices = static_cast<int>(form.vertices.rows());
  t.num_faces = static_cast<int>(form.faces.size());
  unsupported_graph(form, all, where, t);
  open_edge_chains(where, t);
  closed_support_groups(form, all, t);
  check_unsupported_reach(form, t, where);
  pin_dual_components(t);
  return t;
}

Eigen::SparseMatrix<double> connectivity(const TnaTopology& topo) {
  std::vector<Eigen::Triplet<double>> trip;
  for (size_t e = 0; e < topo.edges.size(); ++e) {
    trip.emplace_back(static_cast<int>(e), topo.edges[e][0], 1.0);
    trip.emplace_back(static_cast<int>(e), topo.edges[e][1], -1.0);
  }
  Eigen::SparseMatrix<double> C(static_cast<int>(topo.edges.size()), topo.num_vertices);
  C.setFromTriplets(trip.begin(), trip.end());
  return C;
}

Eigen::MatrixX2d initial_dual(const FormDiagram& form, const TnaTopology& topo) {
  Eigen::MatrixX2d W(topo.num_dual_vertices, 2);
  for (int f = 0; f < topo.num_faces; ++f) {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (int v : form.faces[f]) c += form.vertices.row(v).transpose();
    W.row(f) = c / static_cast<double>(form.faces[f].size());
  }
  for (size_t c = 0; c < topo.chains.size(); ++c) {
    Eigen::Vector2d mid = Eigen::Vector2d::Zero(), out = Eigen::Vector2d::Zero();
    double len = 0.0;
    for (int e : topo.chains[c]) {
      const Eigen::Vector2d a = form.vertices.row(topo.edges[e][0]), b = form.vertices.row(topo.edges[e][1]);
      const Eigen::Vector2d d = b - a;
      mid += 0.5 * (a + b);
      out += Eigen::Vector2d(d.y(), -d.x()).normalized();
      len += d.norm();
    }
    const double k = static_cast<double>(topo.chains[c].size());
    const Eigen::Vector2d dir = out.norm() > 1e-12 * k ? Eigen::Vector2d(out.normalized()) : Eigen::Vector2d::Zero();
    W.row(topo.num_faces + static_cast<int>(c)) = mid / k + dir * (len / k);
  }
  Eigen::MatrixX2d U(W.rows(), 2);  // rotate by -90°: (x, y) -> (y, -x)
  U.col(0) = W.col(1);
  U.col(1) = -W.col(0);
  return U;
}

}  // namespace masonry::gen
