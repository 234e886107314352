#pragma once

// M = L D L^T (unit lower L, diagonal D) of a small fixed-size symmetric
// matrix, with solves for many right-hand sides at once. Why not Eigen's LLT:
// for a 5x5 it costs ~110 ns (factor + one solve) in its generic code, for a
// 3x3 with 11 right-hand sides ~160 ns; this unrollable version a fraction of
// that, and avoiding square roots (one division per pivot) shortens the
// dependency chain. The ballbot model solves with its 5x5 mass matrix on every
// evaluation, iLQG with its nu x nu Q_uu at every step of the backward pass.

#include <cmath>

#include <Eigen/Core>

#include "amc/model/lanes.hpp"

namespace amc::model {

template <int N>
class SmallLdlt {
 public:
  // Not factored: positive_definite() is false until compute().
  SmallLdlt() = default;
  // Reads the lower triangle of M.
  explicit SmallLdlt(const Eigen::Matrix<double, N, N>& M) { compute(M); }

  void compute(const Eigen::Matrix<double, N, N>& M) {
    positive_definite_ = true;
    double d[N];
    for (int j = 0; j < N; ++j) {
      double dj = M(j, j);
      for (int k = 0; k < j; ++k) dj -= L_(j, k) * L_(j, k) * d[k];
      d[j] = dj;
      inv_d_[j] = 1.0 / dj;
      positive_definite_ = positive_definite_ && dj > 0.0 && std::isfinite(dj);
      for (int i = j + 1; i < N; ++i) {
        double s = M(i, j);
        for (int k = 0; k < j; ++k) s -= L_(i, k) * L_(j, k) * d[k];
        L_(i, j) = s * inv_d_[j];
      }
    }
  }

  // Whether every pivot is positive and finite: M is positive definite (to
  // rounding) exactly then. The solves are meaningless otherwise.
  bool positive_definite() const { return positive_definite_; }

  // X <- M^-1 X. A multi-column X is row-major so that each substitution step
  // is one vectorized operation on a whole row (all right-hand sides at once).
  template <int C>
  void solveInPlace(Eigen::Matrix<double, N, C, (C == 1 ? Eigen::ColMajor : Eigen::RowMajor)>& X) const {
    for (int i = 0; i < N; ++i)
      for (int k = 0; k < i; ++k) X.row(i) -= L_(i, k) * X.row(k);
    for (int i = 0; i < N; ++i) X.row(i) *= inv_d_[i];
    for (int i = N - 1; i >= 0; --i)
      for (int k = i + 1; k < N; ++k) X.row(i) -= L_(k, i) * X.row(k);
  }

 private:
  Eigen::Matrix<double, N, N> L_;  // strictly lower part used
  double inv_d_[N];
  bool positive_definite_ = false;
};

// The same factorization and solves on four matrices at once, one per lane,
// with SmallLdlt's operations in SmallLdlt's order (T: Lanes, or a counting
// scalar).
template <int N, class T = Lanes>
class LaneLdlt {
 public:
  explicit LaneLdlt(const LaneMatrix<N, N, T>& M) {
    T d[N];
    for (int j = 0; j < N; ++j) {
      T dj = M(j, j);
      for (int k = 0; k < j; ++k) dj -= L_(j, k) * L_(j, k) * d[k];
      d[j] = dj;
      inv_d_[j] = 1.0 / dj;
      for (int i = j + 1; i < N; ++i) {
        T s = M(i, j);
        for (int k = 0; k < j; ++k) s -= L_(i, k) * L_(j, k) * d[k];
        L_(i, j) = s * inv_d_[j];
      }
    }
  }

  template <int C>
  void solveInPlace(LaneMatrix<N, C, T>& X) const {
    for (int i = 0; i < N; ++i)
      for (int k = 0; k < i; ++k)
        for (int c = 0; c < C; ++c) X(i, c) -= L_(i, k) * X(k, c);
    for (int i = 0; i < N; ++i)
      for (int c = 0; c < C; ++c) X(i, c) *= inv_d_[i];
    for (int i = N - 1; i >= 0; --i)
      for (int k = i + 1; k < N; ++k)
        for (int c = 0; c < C; ++c) X(i, c) -= L_(k, i) * X(k, c);
  }

 private:
  LaneMatrix<N, N, T> L_;  // strictly lower part used
  T inv_d_[N];
};

}  // namespace amc::model
