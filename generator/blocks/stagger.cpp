#include "generator/blocks/stagger.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <set>

#include "generator/blocks/polygons.h"

namespace masonry::gen {
namespace {

using EdgeIds = std::map<std::pair<int, int>, int>;

// Faces on each side of every edge (one for boundary edges).
std::vector<std::vector<int>> faces_of_edges(const std::vector<std::vector<int>>& faces, const EdgeIds& eid, int ne) {
  std::vector<std::vector<int>> edge_faces(static_cast<size_t>(ne));
  for (size_t f = 0; f < faces.size(); ++f)
    for (size_t k = 0; k < faces[f].size(); ++k)
      edge_faces[size_t(eid.at(edge_key(faces[f][k], faces[f][(k + 1) % faces[f].size()])))].push_back(int(f));
  return edge_faces;
}

// G: per face and per interior vertex, the two incident edges of lowest score are linked.
std::vector<std::vector<int>> staggering_graph(const std::vector<std::vector<int>>& faces,
                                               const std::vector<std::array<int, 2>>& edges, const std::vector<double>& score,
                                               const EdgeIds& eid, const std::vector<std::vector<int>>& edge_faces) {
  const int ne = int(edges.size());
  std::vector<std::vector<int>> g(static_cast<size_t>(ne));
  auto link_lowest = [&](std::vector<int> es) {
    if (es.size() < 3) return;
    std::stable_sort(es.begin(), es.end(), [&](int a, int b) { return score[size_t(a)] < score[size_t(b)]; });
    g[size_t(es[0])].push_back(es[1]);
    g[size_t(es[1])].push_back(es[0]);
  };
  for (const auto& f : faces) {
    std::vector<int> es;
    for (size_t k = 0; k < f.size(); ++k) es.push_back(eid.at(edge_key(f[k], f[(k + 1) % f.size()])));
    link_lowest(es);
  }
  std::map<int, std::vector<int>> vertex_edges;
  for (int e = 0; e < ne; ++e) vertex_edges[edges[size_t(e)][0]].push_back(e), vertex_edges[edges[size_t(e)][1]].push_back(e);
  for (auto& [v, es] : vertex_edges) {
    bool boundary = false;
    for (int e : es) boundary = boundary || edge_faces[size_t(e)].size() < 2;
    if (!boundary) link_lowest(es);
  }
  return g;
}

// Breadth-first 2-colouring of G; the start of every component gets the first colour. Nodes
// without links stay uncoloured (-1). `conflicts` counts links joining two nodes of one colour.
std::vector<int> two_colouring(const std::vector<std::vector<int>>& g, int& conflicts) {
  const int ne = int(g.size());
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
        else if (colour[size_t(o)] == colour[size_t(e)] && e < o) ++conflicts;
      }
    }
  }
  return colour;
}

// Removes first-colour interior edges, merging at most one removal per face and keeping every
// merged block a simple polygon, then completes the pairs the colouring left; fills out.faces,
// out.removed, out.kept and out.completed.
void remove_first_colour(const std::vector<std::vector<int>>& faces, const std::vector<std::array<int, 2>>& edges,
                         const std::vector<double>& score, const EdgeIds& eid,
                         const std::vector<std::vector<int>>& edge_faces, const std::vector<int>& colour,
                         const std::function<bool(const std::vector<int>&)>& accept, StaggerResult& out) {
  UnionFind uf(int(faces.size()));
  std::vector<std::vector<int>> members(faces.size());
  for (size_t f = 0; f < faces.size(); ++f) members[f] = {int(f)};
  std::vector<int> removals_in_face(faces.size(), 0);
  std::set<std::pair<int, int>> removed;
  // Two faces merge when the block has at most six corners (two quads into the paper's hexagon,
  // or a triangle of Q with a quad or a pentagon): larger merges of Q's irregular faces give 7-
  // and 8-gons of twice a block's area.
  auto mergeable = [&](int fa, int fb) { return faces[size_t(fa)].size() + faces[size_t(fb)].size() <= 8; };
  // Removes edge e between faces fa and fb (groups ga, gb) when the merged block is one simple
  // loop that `accept` takes; false (nothing changed) otherwise.
  auto try_merge = [&](int e, int fa, int fb, int ga, int gb) {
    std::vector<int> group = members[size_t(ga)];
    group.insert(group.end(), members[size_t(gb)].begin(), members[size_t(gb)].end());
    const auto key = edge_key(edges[size_t(e)][0], edges[size_t(e)][1]);
    removed.insert(key);
    const std::vector<int> loop = merged_loop(faces, group, removed);
    if (loop.empty() || (accept && !accept(loop))) {
      removed.erase(key);
      return false;
    }
    uf.p[size_t(gb)] = ga;
    members[size_t(ga)] = group;
    members[size_t(gb)].clear();
    removals_in_face[size_t(fa)] = removals_in_face[size_t(fb)] = 1;
    out.removed.push_back(edges[size_t(e)]);
    return true;
  };
  for (int e = 0; e < int(edges.size()); ++e) {
    if (colour[size_t(e)] != 0) continue;
    if (edge_faces[size_t(e)].size() != 2) {
      ++out.kept;
      continue;
    }
    const int fa = edge_faces[size_t(e)][0], fb = edge_faces[size_t(e)][1];
    const int ga = uf.find(fa), gb = uf.find(fb);
    if (ga == gb || removals_in_face[size_t(fa)] || removals_in_face[size_t(fb)] || !mergeable(fa, fb)) {
      ++out.kept;
      continue;
    }
    if (!try_merge(e, fa, fb, ga, gb)) ++out.kept;
  }
  // Completion (past the paper): a colouring conflict, a course end or a vetoed merge leaves two
  // neighbouring quads of one course both unmerged (or a triangle of Q beside a quad or
  // pentagon: the same `mergeable` rule). Each such pair across a head joint — an edge among the
  // two lowest-score edges of both faces, the edges G links per face — is merged, in
  // order of increasing score (the joints most across the course first). Removing a head joint
  // cannot align joints of neighbouring courses or lengthen a straight joint line, so the
  // staggering is kept; what changes is that such pairs become hexagons instead of two half-size
  // blocks.
  std::vector<std::array<int, 2>> lowest(faces.size(), {-1, -1});
  for (size_t f = 0; f < faces.size(); ++f) {
    if (faces[f].size() < 3) continue;
    std::vector<int> es;
    for (size_t k = 0; k < faces[f].size(); ++k) es.push_back(eid.at(edge_key(faces[f][k], faces[f][(k + 1) % faces[f].size()])));
    std::stable_sort(es.begin(), es.end(), [&](int a, int b) { return score[size_t(a)] < score[size_t(b)]; });
    lowest[f] = {es[0], es[1]};
  }
  std::vector<int> order(edges.size());
  for (size_t e = 0; e < edges.size(); ++e) order[e] = int(e);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return score[size_t(a)] < score[size_t(b)]; });
  auto head_joint_of = [&](int f, int e) { return lowest[size_t(f)][0] == e || lowest[size_t(f)][1] == e; };
  for (int e : order) {
    if (edge_faces[size_t(e)].size() != 2) continue;
    const int fa = edge_faces[size_t(e)][0], fb = edge_faces[size_t(e)][1];
    if (removals_in_face[size_t(fa)] || removals_in_face[size_t(fb)] || !mergeable(fa, fb) || !head_joint_of(fa, e) || !head_joint_of(fb, e)) continue;
    const int ga = uf.find(fa), gb = uf.find(fb);
    if (ga == gb) continue;
    if (try_merge(e, fa, fb, ga, gb)) ++out.completed;
  }
  for (size_t f = 0; f < faces.size(); ++f)
    if (uf.find(int(f)) == int(f)) out.faces.push_back(members[f].size() == 1 ? faces[f] : merged_loop(faces, members[f], removed));
}

struct Chain {
  int length = 0;
  std::array<int, 2> second{-1, -1};  // the chain's second edge (where it can be broken)
};

// Sliding chains (see SlidingChainCriteria) of the pattern `faces`, one per vertical interior
// edge leaving an open-edge vertex.
std::vector<Chain> sliding_chains(const Eigen::MatrixX3d& P, const std::vector<std::vector<int>>& faces,
                                  const std::vector<char>& on_open, const Eigen::MatrixX2d& fdir,
                                  const SlidingChainCriteria& criteria) {
  std::map<int, std::set<int>> adj;
  std::set<std::pair<int, int>> boundary;
  std::map<std::pair<int, int>, int> count;
  for (const auto& f : faces)
    for (size_t k = 0; k < f.size(); ++k) {
      const int a = f[k], b = f[(k + 1) % f.size()];
      adj[a].insert(b), adj[b].insert(a), count[edge_key(a, b)]++;
    }
  for (const auto& [e, c] : count)
    if (c == 1) boundary.insert(e);
  auto dir = [&](int a, int b) { return Eigen::Vector3d(P.row(b) - P.row(a)).normalized(); };
  auto vertical = [&](int a, int b) {  // across the courses: small |e·F|
    const Eigen::Vector2d e = (P.row(b).head<2>() - P.row(a).head<2>()).normalized();
    const Eigen::Vector2d F = (0.5 * (fdir.row(a) + fdir.row(b))).normalized();
    return std::abs(e.dot(F)) < criteria.vertical_score;
  };
  const double straight = std::cos(criteria.straightness_deg * M_PI / 180.0);
  constexpr int kMaxChainSteps = 100000;  // guard only: a chain cannot be longer than the edge count
  std::vector<Chain> out;
  for (int s = 0; s < int(on_open.size()); ++s) {
    if (!on_open[size_t(s)] || !adj.count(s)) continue;
    for (int t : adj[s]) {
      if (boundary.count(edge_key(s, t)) || !vertical(s, t)) continue;
      Chain ch;
      int a = s, b = t;
      ch.length = 1;
      for (int guard = 0; guard < kMaxChainSteps; ++guard) {
        const Eigen::Vector3d d = dir(a, b);
        int nxt = -1;
        double bestc = straight;
        for (int c : adj[b]) {
          if (c == a || boundary.count(edge_key(b, c))) continue;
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

// One pass of break_sliding_chains: returns the merges made (merged-away blocks removed).
int break_chains_once(std::vector<std::vector<int>>& blocks, const Eigen::MatrixX3d& points,
                      const std::vector<char>& on_open, const Eigen::MatrixX2d& fdir, const SlidingChainCriteria& criteria,
                      int max_corners, const std::function<bool(const std::vector<int>&)>& accept) {
  std::map<std::pair<int, int>, std::vector<int>> eb;
  for (size_t b = 0; b < blocks.size(); ++b)
    for (size_t k = 0; k < blocks[b].size(); ++k) eb[edge_key(blocks[b][k], blocks[b][(k + 1) % blocks[b].size()])].push_back(int(b));
  std::set<int> touched;
  int merges = 0;
  for (const auto& c : sliding_chains(points, blocks, on_open, fdir, criteria)) {
    if (c.length < 2) continue;
    const auto it = eb.find(edge_key(c.second[0], c.second[1]));
    if (it == eb.end() || it->second.size() != 2) continue;
    const int i = it->second[0], j = it->second[1];
    if (touched.count(i) || touched.count(j)) continue;
    const std::vector<int> merged = merged_loop(blocks, {i, j}, {edge_key(c.second[0], c.second[1])});
    if (merged.empty() || int(merged.size()) > max_corners || (accept && !accept(merged))) continue;
    blocks[size_t(i)] = merged;
    blocks[size_t(j)].clear();
    touched.insert(i), touched.insert(j);
    ++merges;
  }
  blocks.erase(std::remove_if(blocks.begin(), blocks.end(), [](const auto& f) { return f.empty(); }), blocks.end());
  return merges;
}

// Area of the lifted polygon `loop` (vector area of its fan).
double lifted_area(const Eigen::MatrixX3d& P, const std::vector<int>& loop) {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  const Eigen::Vector3d o = P.row(loop[0]).transpose();
  for (size_t k = 1; k + 1 < loop.size(); ++k)
    a += (P.row(loop[k]).transpose() - o).cross(P.row(loop[k + 1]).transpose() - o);
  return 0.5 * a.norm();
}

int merge_small_once(std::vector<std::vector<int>>& blocks, const Eigen::MatrixX3d& P, double min_fraction, double max_fraction,
                     int max_corners, const std::function<bool(const std::vector<int>&)>& accept) {
  std::vector<double> area(blocks.size());
  for (size_t b = 0; b < blocks.size(); ++b) area[b] = lifted_area(P, blocks[b]);
  std::vector<double> sorted = area;
  if (sorted.empty()) return 0;
  std::nth_element(sorted.begin(), sorted.begin() + long(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  std::map<std::pair<int, int>, std::vector<int>> eb;
  for (size_t b = 0; b < blocks.size(); ++b)
    for (size_t k = 0; k < blocks[b].size(); ++k) eb[edge_key(blocks[b][k], blocks[b][(k + 1) % blocks[b].size()])].push_back(int(b));
  std::vector<int> order;
  for (size_t b = 0; b < blocks.size(); ++b)
    if (area[b] < min_fraction * median) order.push_back(int(b));
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return area[size_t(a)] < area[size_t(b)]; });
  std::vector<char> touched(blocks.size(), 0);
  int merges = 0;
  for (int i : order) {
    if (touched[size_t(i)]) continue;
    int best = -1;
    double best_area = INFINITY;
    std::vector<int> best_loop;
    const auto& f = blocks[size_t(i)];
    for (size_t k = 0; k < f.size(); ++k) {
      const auto e = edge_key(f[k], f[(k + 1) % f.size()]);
      const auto& owners = eb[e];
      if (owners.size() != 2) continue;
      const int j = owners[0] == i ? owners[1] : owners[0];
      if (touched[size_t(j)] || area[size_t(i)] + area[size_t(j)] >= best_area ||
          area[size_t(i)] + area[size_t(j)] > max_fraction * median)
        continue;
      // every edge the two blocks share is removed
      std::set<std::pair<int, int>> shared;
      for (size_t m = 0; m < f.size(); ++m) {
        const auto em = edge_key(f[m], f[(m + 1) % f.size()]);
        const auto& o = eb[em];
        if (o.size() == 2 && (o[0] == j || o[1] == j)) shared.insert(em);
      }
      const std::vector<int> loop = merged_loop(blocks, {i, j}, shared);
      if (loop.empty() || int(loop.size()) > max_corners || (accept && !accept(loop))) continue;
      best = j, best_area = area[size_t(i)] + area[size_t(j)], best_loop = loop;
    }
    if (best < 0) continue;
    blocks[size_t(i)] = best_loop;
    blocks[size_t(best)].clear();
    touched[size_t(i)] = touched[size_t(best)] = 1;
    ++merges;
  }
  blocks.erase(std::remove_if(blocks.begin(), blocks.end(), [](const auto& f) { return f.empty(); }), blocks.end());
  return merges;
}

}  // namespace

int merge_small_blocks(std::vector<std::vector<int>>& blocks, const Eigen::MatrixX3d& points, double min_fraction,
                       double max_fraction, int max_corners, const std::function<bool(const std::vector<int>&)>& accept) {
  constexpr int kMaxPasses = 200;  // guard only: every pass that changes something removes a block
  int merges = 0;
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    const int m = merge_small_once(blocks, points, min_fraction, max_fraction, max_corners, accept);
    merges += m;
    if (m == 0) break;
  }
  return merges;
}

StaggerResult stagger(const std::vector<std::vector<int>>& faces, const std::vector<std::array<int, 2>>& edges,
                      const std::vector<double>& score, const std::function<bool(const std::vector<int>&)>& accept) {
  StaggerResult out;
  const int ne = int(edges.size());
  EdgeIds eid;
  for (int e = 0; e < ne; ++e) eid[edge_key(edges[size_t(e)][0], edges[size_t(e)][1])] = e;
  const std::vector<std::vector<int>> edge_faces = faces_of_edges(faces, eid, ne);
  const std::vector<std::vector<int>> g = staggering_graph(faces, edges, score, eid, edge_faces);
  const std::vector<int> colour = two_colouring(g, out.conflicts);
  remove_first_colour(faces, edges, score, eid, edge_faces, colour, accept, out);
  return out;
}

int longest_sliding_chain(const Eigen::MatrixX3d& P, const std::vector<std::vector<int>>& faces,
                          const std::vector<char>& on_open, const Eigen::MatrixX2d& fdir, const SlidingChainCriteria& criteria) {
  int best = 0;
  for (const auto& c : sliding_chains(P, faces, on_open, fdir, criteria)) best = std::max(best, c.length);
  return best;
}

int break_sliding_chains(std::vector<std::vector<int>>& blocks, const Eigen::MatrixX3d& points,
                         const std::vector<char>& on_open, const Eigen::MatrixX2d& fdir, const SlidingChainCriteria& criteria,
                         int max_corners, const std::function<bool(const std::vector<int>&)>& accept) {
  constexpr int kMaxPasses = 200;  // guard only: every pass that changes something removes a block
  int merges = 0;
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    const int m = break_chains_once(blocks, points, on_open, fdir, criteria, max_corners, accept);
    merges += m;
    if (m == 0) break;
  }
  return merges;
}

}  // namespace masonry::gen
