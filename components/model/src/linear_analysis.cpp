#include "amc/model/linear_analysis.hpp"

namespace amc::model::detail {

bool small_eigenvalues(const SmallSquare& A, SmallEigenvalues& lambda) {
  const Eigen::EigenSolver<SmallSquare> solver(A, /*computeEigenvectors=*/false);
  if (solver.info() != Eigen::Success) return false;
  lambda = solver.eigenvalues();
  return true;
}

SmallSingularValues small_singular_values(const SmallMatrix& A) {
  return Eigen::JacobiSVD<SmallMatrix>(A).singularValues();
}

}  // namespace amc::model::detail
