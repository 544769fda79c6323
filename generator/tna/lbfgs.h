#pragma once
// Limited-memory BFGS direction (Nocedal & Wright, Alg. 7.4: two-loop recursion), shared by
// the best-fit descents. Internal to masonry_tna.
#include <Eigen/Core>
#include <deque>
#include <vector>

namespace masonry::gen::detail {

class Lbfgs {
 public:
  explicit Lbfgs(int memory) : memory_(memory) {}
  /// Direction -H g at (x, g), H built from the (s, y) pairs of the previous calls. Pairs
  /// with s·y <= 1e-12 |s||y| (no positive curvature) are skipped; when the result is not a
  /// descent direction the memory is cleared and -g returned.
  Eigen::VectorXd direction(const Eigen::VectorXd& x, const Eigen::VectorXd& g) {
    constexpr double kCurvaturePair = 1e-12;
    if (x_prev_.size() == x.size()) {
      const Eigen::VectorXd sk = x - x_prev_, yk = g - g_prev_;
      if (sk.dot(yk) > kCurvaturePair * sk.norm() * yk.norm()) {
        S_.push_back(sk);
        Y_.push_back(yk);
        if (static_cast<int>(S_.size()) > memory_) S_.pop_front(), Y_.pop_front();
      }
    }
    x_prev_ = x;
    g_prev_ = g;
    Eigen::VectorXd d = -g;
    if (!S_.empty()) {
      std::vector<double> alpha(S_.size());
      Eigen::VectorXd q = g;
      for (int k = static_cast<int>(S_.size()) - 1; k >= 0; --k) {
        alpha[k] = S_[k].dot(q) / Y_[k].dot(S_[k]);
        q -= alpha[k] * Y_[k];
      }
      q *= S_.back().dot(Y_.back()) / Y_.back().squaredNorm();
      for (size_t k = 0; k < S_.size(); ++k) q += (alpha[k] - Y_[k].dot(q) / Y_[k].dot(S_[k])) * S_[k];
      d = -q;
    }
    if (!(g.dot(d) < 0)) {
      d = -g;
      S_.clear();
      Y_.clear();
    }
    return d;
  }
  /// True when no curvature pair is stored (the caller scales its first step).
  bool empty() const { return S_.empty(); }
  /// Forget all pairs and the previous point (the objective changed).
  void reset() {
    S_.clear();
    Y_.clear();
    x_prev_.resize(0);
  }

 private:
  int memory_;
  std::deque<Eigen::VectorXd> S_, Y_;
  Eigen::VectorXd x_prev_, g_prev_;
};

}  // namespace masonry::gen::detail
