#pragma once

// Eigenvalues and singular values of the small fixed-size matrices that the
// models and controllers analyse (linearizations, closed loops,
// controllability matrices), and the controllability of a linearization.
//
// Why a header and a source file of their own: Eigen's EigenSolver and
// JacobiSVD take some 20 s of compile time for every translation unit and
// matrix type that instantiates them. Every matrix up to 10 x 10 (eigen-
// values) and 10 x 30 (singular values) goes through one instantiation each,
// in linear_analysis.cpp, on matrices of dynamic size with those maxima:
// allocated on the stack, so none of these allocates. Larger sizes still
// work, instantiated where they are used.

#include <algorithm>
#include <complex>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

namespace amc::model {

template <int N>
using Eigenvalues = Eigen::Matrix<std::complex<double>, N, 1>;

namespace detail {
inline constexpr int kMaxSquare = 10;                 // eigenvalues of up to 10 x 10
inline constexpr int kMaxRows = 10, kMaxCols = 30;    // singular values of up to 10 x 30
using SmallSquare = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxSquare, kMaxSquare>;
using SmallEigenvalues = Eigen::Matrix<std::complex<double>, Eigen::Dynamic, 1, 0, kMaxSquare, 1>;
using SmallMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRows, kMaxCols>;
using SmallSingularValues = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, std::min(kMaxRows, kMaxCols), 1>;
// In linear_analysis.cpp: the one EigenSolver and the one JacobiSVD.
bool small_eigenvalues(const SmallSquare& A, SmallEigenvalues& lambda);
SmallSingularValues small_singular_values(const SmallMatrix& A);
}  // namespace detail

// The eigenvalues of A, in Eigen's order; false if the QR iteration did not converge.
template <int N>
bool eigenvalues(const Eigen::Matrix<double, N, N>& A, Eigenvalues<N>& lambda) {
  if constexpr (N <= detail::kMaxSquare) {
    detail::SmallEigenvalues small;
    if (!detail::small_eigenvalues(A, small)) return false;
    lambda = small;
    return true;
  } else {
    const Eigen::EigenSolver<Eigen::Matrix<double, N, N>> solver(A, /*computeEigenvectors=*/false);
    if (solver.info() != Eigen::Success) return false;
    lambda = solver.eigenvalues();
    return true;
  }
}

// max |lambda_i(A)|; NaN if the eigenvalue iteration did not converge.
template <int N>
double spectral_radius(const Eigen::Matrix<double, N, N>& A) {
  Eigenvalues<N> lambda;
  if (!eigenvalues<N>(A, lambda)) return std::numeric_limits<double>::quiet_NaN();
  return lambda.cwiseAbs().maxCoeff();
}

// The singular values of A, descending.
template <int R, int C>
Eigen::Matrix<double, std::min(R, C), 1> singularValues(const Eigen::Matrix<double, R, C>& A) {
  if constexpr (R <= detail::kMaxRows && C <= detail::kMaxCols) {
    return detail::small_singular_values(A);
  } else {
    return Eigen::JacobiSVD<Eigen::Matrix<double, R, C>>(A).singularValues();
  }
}

// How controllable the pair (A, B) is: the rank of the controllability
// matrix [B AB ... A^(N-1) B] counted as the singular values above
// relative_tolerance times the largest, and the smallest/largest singular
// value. Every column is scaled to unit norm first: the powers of A grow like
// |lambda|^k, and scaling keeps the rank while leaving entries of order one,
// so a relative tolerance means the same for every robot.
struct Controllability {
  int rank = 0;
  double singular_value_ratio = 0.0;
};

template <int N, int M>
Controllability controllability(const Eigen::Matrix<double, N, N>& A, const Eigen::Matrix<double, N, M>& B,
                                double relative_tolerance) {
  Eigen::Matrix<double, N, N * M> C;
  Eigen::Matrix<double, N, M> block = B;
  for (int k = 0; k < N; ++k) {
    C.template middleCols<M>(k * M) = block;
    block = (A * block).eval();
  }
  for (int j = 0; j < N * M; ++j) {
    const double norm = C.col(j).norm();
    if (norm > 0.0) C.col(j) /= norm;  // an exactly zero column stays zero and adds no rank
  }
  const auto sigma = singularValues<N, N * M>(C);  // descending
  Controllability c;
  for (Eigen::Index i = 0; i < sigma.size(); ++i) c.rank += sigma(i) > relative_tolerance * sigma(0) ? 1 : 0;
  c.singular_value_ratio = sigma(0) > 0.0 ? sigma(sigma.size() - 1) / sigma(0) : 0.0;
  return c;
}

}  // namespace amc::model
