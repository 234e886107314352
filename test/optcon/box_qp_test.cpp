// The box-constrained QP of the control-limited backward pass against an
// exhaustive solution: for N variables every one of the 3^N assignments
// (free, at its lower bound, at its upper bound) is solved as an equality-
// constrained QP, and the best feasible point satisfying the KKT conditions
// is the optimum (H positive definite: exactly one).

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include <Eigen/Cholesky>

#include "amc/optcon/box_qp.hpp"

namespace {

using namespace amc::optcon;

template <int N>
struct Exhaustive {
  Eigen::Matrix<double, N, 1> x;
  std::uint32_t at_bound = 0;  // bit i: x_i on a bound with a non-zero multiplier
};

template <int N>
Exhaustive<N> exhaustive_box_qp(const Eigen::Matrix<double, N, N>& H, const Eigen::Matrix<double, N, 1>& g,
                                const Eigen::Matrix<double, N, 1>& lower, const Eigen::Matrix<double, N, 1>& upper) {
  using Vector = Eigen::Matrix<double, N, 1>;
  Exhaustive<N> best;
  double best_value = std::numeric_limits<double>::infinity();
  int assignments = 1;
  for (int i = 0; i < N; ++i) assignments *= 3;
  for (int a = 0; a < assignments; ++a) {
    int code = a;
    int state[N];  // 0 free, 1 lower, 2 upper
    for (int i = 0; i < N; ++i, code /= 3) state[i] = code % 3;
    Vector x = Vector::Zero();
    Eigen::Matrix<double, N, N> M = H;
    Vector rhs = -g;
    for (int i = 0; i < N; ++i) {
      if (state[i] == 0) continue;
      const double b = state[i] == 1 ? lower(i) : upper(i);
      M.row(i).setZero();
      M(i, i) = 1.0;
      rhs(i) = b;
    }
    x = M.partialPivLu().solve(rhs);
    bool feasible = true;
    for (int i = 0; i < N; ++i) feasible = feasible && x(i) >= lower(i) - 1e-12 && x(i) <= upper(i) + 1e-12;
    if (!feasible) continue;
    const Vector grad = g + H * x;
    bool kkt = true;
    std::uint32_t at_bound = 0;
    for (int i = 0; i < N; ++i) {
      if (state[i] == 1) kkt = kkt && grad(i) >= -1e-12;
      if (state[i] == 2) kkt = kkt && grad(i) <= 1e-12;
      if (state[i] != 0 && std::abs(grad(i)) > 1e-9) at_bound |= 1u << i;
    }
    const double value = x.dot(g) + 0.5 * x.dot(H * x);
    if (kkt && value < best_value) {
      best_value = value;
      best.x = x;
      best.at_bound = at_bound;
    }
  }
  return best;
}

template <int N>
void check_random_problems(int count, unsigned seed) {
  using Vector = Eigen::Matrix<double, N, 1>;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  auto random_vector = [&] { return Vector::NullaryExpr([&] { return uniform(rng); }); };
  int with_clamped = 0;
  for (int trial = 0; trial < count; ++trial) {
    Eigen::Matrix<double, N, N> A = Eigen::Matrix<double, N, N>::NullaryExpr([&] { return uniform(rng); });
    const Eigen::Matrix<double, N, N> H = A * A.transpose() + 0.05 * Eigen::Matrix<double, N, N>::Identity();
    const double scale = 3.0 * std::abs(uniform(rng));  // small ones keep the minimum inside the box
    const Vector g = scale * random_vector();
    const Vector centre = 0.5 * random_vector();
    const Vector half_width = (0.2 + random_vector().array().abs()).matrix();
    const Vector lower = centre - half_width;
    const Vector upper = centre + half_width;
    BoxQpSolution<N> qp;
    solve_box_qp<N>(H, g, lower, upper, random_vector(), qp);
    const Exhaustive<N> reference = exhaustive_box_qp<N>(H, g, lower, upper);
    INFO("trial " << trial << ", status " << static_cast<int>(qp.status) << ", iterations " << qp.iterations);
    REQUIRE(qp.ok());
    CHECK((qp.x - reference.x).cwiseAbs().maxCoeff() < 1e-9);
    CHECK(qp.clamped == reference.at_bound);
    CHECK(((qp.x.array() >= lower.array()) && (qp.x.array() <= upper.array())).all());
    if (qp.clamped != 0) ++with_clamped;
  }
  // The problems are drawn so that bounds bind in most of them, not all.
  CHECK(with_clamped > count / 2);
  CHECK(with_clamped < count);
}

}  // namespace

TEST_CASE("the box QP finds the exhaustive optimum and its clamped set", "[optcon][box_qp]") {
  check_random_problems<1>(200, 1);
  check_random_problems<3>(500, 2);
  check_random_problems<4>(300, 3);
}

TEST_CASE("the box QP's free factor solves the free block and keeps the clamped entries", "[optcon][box_qp]") {
  Eigen::Matrix3d H;
  H << 4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0;
  const Eigen::Vector3d g(-10.0, 1.0, 0.5);
  const Eigen::Vector3d lower = Eigen::Vector3d::Constant(-1.0);
  const Eigen::Vector3d upper = Eigen::Vector3d::Constant(1.0);
  BoxQpSolution<3> qp;
  solve_box_qp<3>(H, g, lower, upper, Eigen::Vector3d::Zero(), qp);
  REQUIRE(qp.ok());
  // The unconstrained minimum has x_0 = 3.1 > 1: x_0 is clamped at 1.
  REQUIRE(qp.clamped == 1u);
  CHECK(qp.x(0) == 1.0);
  Eigen::Matrix<double, 3, 2, Eigen::RowMajor> X;
  X << 7.0, -7.0, 1.0, 2.0, 3.0, 4.0;
  qp.free_factor.solveInPlace(X);
  const Eigen::Matrix2d H_free = H.bottomRightCorner<2, 2>();
  const Eigen::Matrix2d expected = H_free.inverse() * (Eigen::Matrix2d() << 1.0, 2.0, 3.0, 4.0).finished();
  CHECK(X(0, 0) == 7.0);
  CHECK(X(0, 1) == -7.0);
  CHECK((X.bottomRows<2>() - expected).cwiseAbs().maxCoeff() < 1e-14);
}

TEST_CASE("the box QP refuses a matrix that is not positive definite on the free set", "[optcon][box_qp]") {
  Eigen::Matrix2d H;
  H << 1.0, 2.0, 2.0, 1.0;  // eigenvalues 3 and -1
  BoxQpSolution<2> qp;
  solve_box_qp<2>(H, Eigen::Vector2d(0.1, 0.1), Eigen::Vector2d::Constant(-1.0), Eigen::Vector2d::Constant(1.0),
                  Eigen::Vector2d::Zero(), qp);
  CHECK(qp.status == BoxQpStatus::not_positive_definite);
  CHECK_FALSE(qp.ok());
}
