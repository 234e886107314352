#pragma once

// Helpers shared by the model tests: seeded random states, central finite
// differences, and an entry-wise relative error.

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Core>

#include "amc/model/ballbot.hpp"
#include "amc/model/model.hpp"
#include "amc/model/rk4_discretization.hpp"

namespace amc::model::test {

// Largest |a_ij - b_ij| / max(|b_ij|, 1): relative for entries of size > 1,
// absolute below (FD noise on entries that are exactly zero is ~1e-10).
template <class DA, class DB>
double max_relative_error(const Eigen::MatrixBase<DA>& a, const Eigen::MatrixBase<DB>& b) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < a.cols(); ++j)
      worst = std::max(worst, std::abs(a(i, j) - b(i, j)) / std::max(std::abs(b(i, j)), 1.0));
  return worst;
}

// Fourth-order central differences of a map g: (State, Input) -> State,
//   g'(x) ~ (g(x - 2h) - 8 g(x - h) + 8 g(x + h) - g(x + 2h)) / (12 h).
// With h = 1e-3 the truncation (~h^4 |g^(5)|) and rounding (~1e-16 |g| / h)
// errors are both ~1e-10 relative here, so a 1e-6 tolerance has a wide margin
// (plain two-point differences at h = 1e-6 reach ~2e-7 on the ballbot from rounding).
template <int NX, int NU, class G>
void central_differences(const G& g, const Eigen::Matrix<double, NX, 1>& x, const Eigen::Matrix<double, NU, 1>& u,
                        Eigen::Matrix<double, NX, NX>& dx, Eigen::Matrix<double, NX, NU>& du, double h = 1e-3) {
  Eigen::Matrix<double, NX, 1> m2, m1, p1, p2;
  auto stencil = [&]() -> Eigen::Matrix<double, NX, 1> { return (m2 - 8 * m1 + 8 * p1 - p2) / (12 * h); };
  for (int j = 0; j < NX; ++j) {
    auto shifted = [&](double s, Eigen::Matrix<double, NX, 1>& out) {
      Eigen::Matrix<double, NX, 1> y = x;
      y(j) += s;
      g(y, u, out);
    };
    shifted(-2 * h, m2);
    shifted(-h, m1);
    shifted(h, p1);
    shifted(2 * h, p2);
    dx.col(j) = stencil();
  }
  for (int j = 0; j < NU; ++j) {
    auto shifted = [&](double s, Eigen::Matrix<double, NX, 1>& out) {
      Eigen::Matrix<double, NU, 1> v = u;
      v(j) += s;
      g(x, v, out);
    };
    shifted(-2 * h, m2);
    shifted(-h, m1);
    shifted(h, p1);
    shifted(2 * h, p2);
    du.col(j) = stencil();
  }
}

inline double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// The test range of the issue: tilts up to 0.5 rad, any yaw and ball angles, rates up to 2 rad/s.
inline BallbotModel::State random_ballbot_state(std::mt19937& rng) {
  using I = BallbotModel::Index;
  BallbotModel::State x;
  x(I::theta_x) = uniform(rng, -0.5, 0.5);
  x(I::theta_y) = uniform(rng, -0.5, 0.5);
  x(I::theta_z) = uniform(rng, -3.14159, 3.14159);
  x(I::phi_x) = uniform(rng, -10.0, 10.0);
  x(I::phi_y) = uniform(rng, -10.0, 10.0);
  for (int i : {I::theta_x_rate, I::theta_y_rate, I::theta_z_rate, I::phi_x_rate, I::phi_y_rate})
    x(i) = uniform(rng, -2.0, 2.0);
  return x;
}

inline BallbotModel::Input random_ballbot_input(std::mt19937& rng) {
  return BallbotModel::Input(uniform(rng, -10, 10), uniform(rng, -10, 10), uniform(rng, -10, 10));
}

// Controllability matrix [B AB ... A^(n-1) B] with every column scaled to unit
// norm (the powers of A grow like lambda^k; scaling does not change the rank).
template <int NX, int NU>
Eigen::Matrix<double, NX, NX * NU> controllability_matrix(const Eigen::Matrix<double, NX, NX>& A,
                                                         const Eigen::Matrix<double, NX, NU>& B) {
  Eigen::Matrix<double, NX, NX * NU> C;
  Eigen::Matrix<double, NX, NU> block = B;
  for (int k = 0; k < NX; ++k) {
    C.template middleCols<NU>(k * NU) = block;
    block = (A * block).eval();
  }
  for (int j = 0; j < NX * NU; ++j) C.col(j).normalize();
  return C;
}

}  // namespace amc::model::test
