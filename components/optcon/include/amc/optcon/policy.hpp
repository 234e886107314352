#pragma once

// The affine control law of the paper's eq. (2), u = K(t)^T [1; x]:
// feedforward and state feedback in one matrix per time step. AMC stores the
// transpose of the paper's K(t), G = K(t)^T, an nu x (nx + 1) matrix whose
// column 0 is the feedforward and whose other columns are the state feedback:
//   u = G [1; x] = G.col(0) + G.rightCols(nx) x.

#include <Eigen/Core>

namespace amc::optcon {

template <int NX, int NU>
using AffineGain = Eigen::Matrix<double, NU, NX + 1>;

// u = G [1; x]
template <int NX, int NU>
void apply_affine_gain(const AffineGain<NX, NU>& G, const Eigen::Matrix<double, NX, 1>& x,
                     Eigen::Matrix<double, NU, 1>& u) {
  u = G.col(0);
  u.noalias() += G.template rightCols<NX>().lazyProduct(x);
}

// The affine form of u = u_ref + K (x - x_ref): feedback K, feedforward u_ref - K x_ref.
template <int NX, int NU, class FeedbackDerived>
void affine_gain_around(const Eigen::MatrixBase<FeedbackDerived>& K, const Eigen::Matrix<double, NX, 1>& x_ref,
                      const Eigen::Matrix<double, NU, 1>& u_ref, AffineGain<NX, NU>& G) {
  static_assert(FeedbackDerived::RowsAtCompileTime == NU && FeedbackDerived::ColsAtCompileTime == NX);
  G.col(0) = u_ref;
  G.col(0).noalias() -= K.lazyProduct(x_ref);
  G.template rightCols<NX>() = K;
}

}  // namespace amc::optcon
