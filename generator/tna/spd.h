#pragma once
// Private: CHOLMOD (via Eigen) SPD solver with the symbolic analysis done once per pattern.
#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>

#include "generator/core/errors.h"

namespace masonry::gen::detail {

using SpMat = Eigen::SparseMatrix<double>;

class SpdSolver {
 public:
  // Simplicial LL^T: no BLAS threads, so results are bit-for-bit reproducible.
  void analyze(const SpMat& A) {
    llt_.analyzePattern(A);
    analyzed_ = true;
  }
  bool factorize(const SpMat& A) {
    if (!analyzed_) analyze(A);
    llt_.factorize(A);
    ++factorizations;
    return llt_.info() == Eigen::Success;
  }
  template <class Rhs>
  Eigen::MatrixXd solve(const Rhs& b) const {
    ++solves;
    Eigen::MatrixXd x = llt_.solve(b);
    if (llt_.info() != Eigen::Success) throw SolverError("CHOLMOD solve failed");
    return x;
  }
  mutable int solves = 0;
  int factorizations = 0;

 private:
  Eigen::CholmodSimplicialLLT<SpMat, Eigen::Lower> llt_;
  bool analyzed_ = false;
};

}  // namespace masonry::gen::detail
