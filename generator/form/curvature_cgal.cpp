// Principal curvatures by jet fitting (CGAL Monge_via_jet_fitting). Own translation unit.
#include <CGAL/Monge_via_jet_fitting.h>
#include <CGAL/Simple_cartesian.h>

#include <chrono>

#include "generator/form/flow.h"

namespace masonry::gen {

Curvature principal_curvatures(const DomainMesh& mesh, const HeightField& target) {
  using DK = CGAL::Simple_cartesian<double>;
  using Monge = CGAL::Monge_via_jet_fitting<DK>;
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::Index n = mesh.V.rows();
  std::vector<std::vector<int>> adj(static_cast<size_t>(n));
  for (Eigen::Index t = 0; t < mesh.F.rows(); ++t)
    for (int k = 0; k < 3; ++k) {
      adj[size_t(mesh.F(t, k))].push_back(mesh.F(t, (k + 1) % 3));
      adj[size_t(mesh.F(t, k))].push_back(mesh.F(t, (k + 2) % 3));
    }
  for (auto& a : adj) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  Eigen::VectorXd z(n);
  for (Eigen::Index i = 0; i < n; ++i) z[i] = target.height(mesh.V(i, 0), mesh.V(i, 1));
  Curvature c;
  c.k_min.setZero(n);
  c.k_max.setZero(n);
  c.dir_min.setZero(n, 2);
  std::vector<int> mark(size_t(n), -1), ring;
  std::vector<DK::Point_3> pts;
  Monge fit;
  for (Eigen::Index i = 0; i < n; ++i) {
    ring.assign(1, int(i));
    mark[size_t(i)] = int(i);
    for (int depth = 0; depth < 4 && (depth < 2 || ring.size() < 10); ++depth) {
      const size_t end = ring.size();
      for (size_t r = 0; r < end; ++r)
        for (int j : adj[size_t(ring[r])])
          if (mark[size_t(j)] != int(i)) mark[size_t(j)] = int(i), ring.push_back(j);
    }
    pts.clear();
    for (int j : ring) pts.emplace_back(mesh.V(j, 0), mesh.V(j, 1), z[j]);
    const Monge::Monge_form m = fit(pts.begin(), pts.end(), 2, 2);
    double k1 = m.principal_curvatures(0), k2 = m.principal_curvatures(1);
    DK::Vector_3 d1 = m.maximal_principal_direction(), d2 = m.minimal_principal_direction();
    if (m.normal_direction().z() < 0) {  // orient to +z: curvatures change sign, roles swap
      const double t1 = -k2, t2 = -k1;
      std::swap(d1, d2);
      k1 = t1, k2 = t2;
    }
    c.k_max[i] = k1;
    c.k_min[i] = k2;
    Eigen::Vector2d d(d2.x(), d2.y());
    const double dn = d.norm();
    c.dir_min.row(i) = dn > 0 ? Eigen::Vector2d(d / dn) : Eigen::Vector2d(1, 0);
  }
  c.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return c;
}

}  // namespace masonry::gen
