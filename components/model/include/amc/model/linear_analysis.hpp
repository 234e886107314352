#pragma once

// Eigenvalues and singular values of the small fixed-size matrices that the
// models and controllers analyse (linearizations, closed loops,
// controllability matrices).
//
// Why a header of its own: Eigen's EigenSolver and JacobiSVD take some 20 s
// of compile time for every translation unit and size that instantiates
// them. The sizes of the shipped models (cart-pole 4, ballbot 10 states) are
// instantiated once, in linear_analysis.cpp, and declared extern here; any
// other size still works, instantiated where it is used. None of these
// allocates (fixed sizes throughout).

#include <algorithm>
#include <complex>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

namespace amc::model {

template <int N>
using Eigenvalues = Eigen::Matrix<std::complex<double>, N, 1>;

// The eigenvalues of A, in Eigen's order; false if the QR iteration did not converge.
template <int N>
bool eigenvalues(const Eigen::Matrix<double, N, N>& A, Eigenvalues<N>& lambda) {
  const Eigen::EigenSolver<Eigen::Matrix<double, N, N>> solver(A, /*computeEigenvectors=*/false);
  if (solver.info() != Eigen::Success) return false;
  lambda = solver.eigenvalues();
  return true;
}

// max |lambda_i(A)|; NaN if the eigenvalue iteration did not converge.
template <int N>
double spectralRadius(const Eigen::Matrix<double, N, N>& A) {
  Eigenvalues<N> lambda;
  if (!eigenvalues<N>(A, lambda)) return std::numeric_limits<double>::quiet_NaN();
  return lambda.cwiseAbs().maxCoeff();
}

// The singular values of A, descending.
template <int R, int C>
Eigen::Matrix<double, std::min(R, C), 1> singularValues(const Eigen::Matrix<double, R, C>& A) {
  return Eigen::JacobiSVD<Eigen::Matrix<double, R, C>>(A).singularValues();
}

// Instantiated in linear_analysis.cpp: 2 (the LQR tests), the cart-pole's and the ballbot's
// state sizes, and their controllability matrices [B AB ... A^(n-1) B].
extern template bool eigenvalues<2>(const Eigen::Matrix<double, 2, 2>&, Eigenvalues<2>&);
extern template bool eigenvalues<4>(const Eigen::Matrix<double, 4, 4>&, Eigenvalues<4>&);
extern template bool eigenvalues<10>(const Eigen::Matrix<double, 10, 10>&, Eigenvalues<10>&);
extern template double spectralRadius<2>(const Eigen::Matrix<double, 2, 2>&);
extern template double spectralRadius<4>(const Eigen::Matrix<double, 4, 4>&);
extern template double spectralRadius<10>(const Eigen::Matrix<double, 10, 10>&);
extern template Eigen::Matrix<double, 4, 1> singularValues<4, 4>(const Eigen::Matrix<double, 4, 4>&);
extern template Eigen::Matrix<double, 10, 1> singularValues<10, 20>(const Eigen::Matrix<double, 10, 20>&);
extern template Eigen::Matrix<double, 10, 1> singularValues<10, 30>(const Eigen::Matrix<double, 10, 30>&);

}  // namespace amc::model
