#include "generator/blocks/quad_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "generator/blocks/polygons.h"

namespace masonry::gen {
namespace {

using EdgeCount = std::map<std::pair<int, int>, int>;

EdgeCount count_edges(const std::vector<std::vector<int>>& faces) {
  EdgeCount cnt;
  for (const auto& f : faces)
    for (size_t k = 0; k < f.size(); ++k) cnt[edge_key(f[k], f[(k + 1) % f.size()])]++;
  return cnt;
}

// A loop without consecutive repeats into loops without any repeat: split at a vertex met twice
// (a collapsed edge two corners apart turns a quad [a, b, c, d] with c → a into [a, b, a, d]),
// keeping the pieces of three or more corners; a piece of two is a spike (there and back along
// one edge, zero area) and goes.
void split_at_repeats(std::vector<int> g, std::vector<std::vector<int>>& out) {
  for (size_t i = 0; i < g.size(); ++i)
    for (size_t j = i + 1; j < g.size(); ++j)
      if (g[i] == g[j]) {
        std::vector<int> a(g.begin() + long(i), g.begin() + long(j)), b(g.begin() + long(j), g.end());
        b.insert(b.end(), g.begin(), g.begin() + long(i));
        split_at_repeats(std::move(a), out);
        split_at_repeats(std::move(b), out);
        return;
      }
  if (g.size() >= 3) out.push_back(std::move(g));
}

// Faces renumbered by the union-find roots, repeated vertices dropped, degenerate faces (fewer
// than three corners) and spikes removed.
std::vector<std::vector<int>> relabel_faces(const std::vector<std::vector<int>>& faces, UnionFind& uf) {
  std::vector<std::vector<int>> nf;
  for (auto f : faces) {
    std::vector<int> g;
    for (int v : f) {
      const int r = uf.find(v);
      if (g.empty() || g.back() != r) g.push_back(r);
    }
    while (g.size() > 1 && g.front() == g.back()) g.pop_back();
    split_at_repeats(std::move(g), nf);
  }
  return nf;
}

}  // namespace

int collapse_short_edges(Eigen::MatrixX3d& points, std::vector<std::vector<int>>& faces,
                         const std::vector<char>& supported, double min_length, const HeightField& surface) {
  const Eigen::Index np = points.rows();
  const EdgeCount cnt = count_edges(faces);
  std::vector<char> bnd(static_cast<size_t>(np), 0);
  for (const auto& [e, c] : cnt)
    if (c == 1) bnd[size_t(e.first)] = bnd[size_t(e.second)] = 1;
  UnionFind uf{static_cast<int>(np)};
  int collapsed = 0;
  for (const auto& [e, c] : cnt) {
    const int a = uf.find(e.first), b = uf.find(e.second);
    if (a == b || (points.row(e.first) - points.row(e.second)).norm() >= min_length) continue;
    if (bnd[size_t(a)] != bnd[size_t(b)] || supported[size_t(a)] != supported[size_t(b)]) {
      const int keep = (bnd[size_t(a)] || supported[size_t(a)]) ? a : b, drop = keep == a ? b : a;
      uf.p[size_t(drop)] = keep;
    } else {
      points.row(a) = 0.5 * (points.row(a) + points.row(b));
      points(a, 2) = surface.height(points(a, 0), points(a, 1));
      uf.p[size_t(b)] = a;
    }
    ++collapsed;
  }
  faces = relabel_faces(faces, uf);
  return collapsed;
}

VertexNormals vertex_normals(const Eigen::MatrixX3d& points, const std::vector<std::vector<int>>& faces) {
  const Eigen::Index np = points.rows();
  VertexNormals out;
  out.normals = Eigen::MatrixX3d::Zero(np, 3);
  for (const auto& f : faces) {
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < f.size(); ++k) n += Eigen::Vector3d(points.row(f[k])).cross(Eigen::Vector3d(points.row(f[(k + 1) % f.size()])));
    out.area += 0.5 * n.norm();
    for (int v : f) out.normals.row(v) += 0.5 * n.transpose();
  }
  for (Eigen::Index v = 0; v < np; ++v) {
    Eigen::Vector3d n = out.normals.row(v);
    if (n.z() < 0) n = -n;
    out.normals.row(v) = n.norm() > 0 ? n.normalized() : Eigen::Vector3d(0, 0, 1);
  }
  return out;
}

MeshEdges mesh_edges(const std::vector<std::vector<int>>& faces, const std::vector<char>& supported, int vertices) {
  MeshEdges out;
  out.on_open.assign(static_cast<size_t>(vertices), 0);
  for (const auto& [e, c] : count_edges(faces)) {
    out.edges.push_back({e.first, e.second});
    if (c == 1 && !(supported[size_t(e.first)] && supported[size_t(e.second)]))
      out.on_open[size_t(e.first)] = out.on_open[size_t(e.second)] = 1;
  }
  return out;
}

double min_radius_of_curvature(const Eigen::MatrixX3d& points, const Eigen::MatrixX3d& normals,
                               const std::vector<std::array<int, 2>>& edges, double min_edge_length, double crease_deg) {
  double kmax = 0;
  for (const auto& e : edges) {
    const double ang = std::acos(std::clamp(normals.row(e[0]).dot(normals.row(e[1])), -1.0, 1.0));
    const double len = (points.row(e[0]) - points.row(e[1])).norm();
    if (ang < crease_deg * M_PI / 180.0 && len >= min_edge_length) kmax = std::max(kmax, 2.0 * std::sin(0.5 * ang) / len);
  }
  return kmax > 0 ? 1.0 / kmax : std::numeric_limits<double>::infinity();
}

}  // namespace masonry::gen
