#include "generator/tna/vertical.h"

#include "generator/tna/spd.h"

namespace masonry::gen {

struct VerticalSolver::Impl {
  detail::SpdSolver solver;
  detail::SpMat L;  // L_UU
  std::vector<int> slot;  // per edge: value positions filled on refactor
};

VerticalSolver::VerticalSolver(const TnaTopology& topo) : impl_(std::make_unique<Impl>()), topo_(topo) {
  const int nu = static_cast<int>(topo.unsupported.size());
  std::vector<Eigen::Triplet<double>> trip;
  for (int u = 0; u < nu; ++u) trip.emplace_back(u, u, 1.0);
  for (const auto& [i, j] : topo.edges) {
    const int a = topo.unknown_of_vertex[i], b = topo.unknown_of_vertex[j];
    if (a >= 0 && b >= 0) trip.emplace_back(std::max(a, b), std::min(a, b), 1.0);
  }
  impl_->L.resize(nu, nu);
  impl_->L.setFromTriplets(trip.begin(), trip.end());
  impl_->L.makeCompressed();
  if (nu > 0) impl_->solver.analyze(impl_->L);
}

VerticalSolver::~VerticalSolver() = default;

bool VerticalSolver::factorize(const Eigen::VectorXd& w) {
  w_ = w;
  auto& L = impl_->L;
  for (int k = 0; k < L.outerSize(); ++k)
    for (detail::SpMat::InnerIterator it(L, k); it; ++it) it.valueRef() = 0.0;
  for (size_t e = 0; e < topo_.edges.size(); ++e) {
    const auto [i, j] = topo_.edges[e];
    const int a = topo_.unknown_of_vertex[i], b = topo_.unknown_of_vertex[j];
    if (a >= 0) L.coeffRef(a, a) += w[e];
    if (b >= 0) L.coeffRef(b, b) += w[e];
    if (a >= 0 && b >= 0) L.coeffRef(std::max(a, b), std::min(a, b)) -= w[e];
  }
  ++factorizations_;
  if (L.rows() == 0) return true;
  return impl_->solver.factorize(L);
}

Eigen::VectorXd VerticalSolver::solve(const Eigen::VectorXd& p, const Eigen::VectorXd& z_fixed, int refinements) const {
  const int nu = static_cast<int>(topo_.unsupported.size());
  Eigen::VectorXd z = z_fixed;
  Eigen::VectorXd rhs(nu);
  for (int u = 0; u < nu; ++u) rhs[u] = p[topo_.unsupported[u]];
  for (size_t e = 0; e < topo_.edges.size(); ++e) {  // - L_UB z_B
    const auto [i, j] = topo_.edges[e];
    const int a = topo_.unknown_of_vertex[i], b = topo_.unknown_of_vertex[j];
    if (a >= 0 && b < 0) rhs[a] += w_[e] * z_fixed[j];
    if (b >= 0 && a < 0) rhs[b] += w_[e] * z_fixed[i];
  }
  Eigen::VectorXd zu = solve_unknowns(rhs);
  for (int k = 0; k < refinements && nu > 0; ++k) {
    const Eigen::VectorXd res = rhs - impl_->L.selfadjointView<Eigen::Lower>() * zu;
    zu += solve_unknowns(res);
  }
  for (int u = 0; u < nu; ++u) z[topo_.unsupported[u]] = zu[u];
  return z;
}

Eigen::VectorXd VerticalSolver::solve_unknowns(const Eigen::VectorXd& b) const {
  if (b.size() == 0) return b;
  ++solves_;
  return impl_->solver.solve(b).col(0);
}

ScaleResult optimal_scale(const VerticalSolver& solver, const TnaTopology& topo, const Eigen::VectorXd& p,
                          const Eigen::VectorXd& z_fixed, const Eigen::VectorXd& h) {
  ScaleResult s;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(p.size());
  const Eigen::VectorXd b = solver.solve(zero, z_fixed);  // supports only
  Eigen::VectorXd zf0 = Eigen::VectorXd::Zero(p.size());
  const Eigen::VectorXd a = solver.solve(p, zf0);         // loads only, supports at 0
  double num = 0.0, den = 0.0;
  for (int v : topo.unsupported) num += a[v] * (h[v] - b[v]), den += a[v] * a[v];
  s.r = den > 0 ? num / den : 0.0;
  s.reachable = s.r > 0;
  s.z = s.r * a + b;
  return s;
}

}  // namespace masonry::gen
