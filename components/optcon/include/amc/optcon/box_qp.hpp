#pragma once

// A small box-constrained quadratic program
//   min_x  g^T x + 1/2 x^T H x   s.t.  lower <= x <= upper   (H positive definite)
// by projected Newton (Bertsekas 1982), as the control-limited backward pass
// of Tassa, Mansard & Todorov 2014 ("Control-limited differential dynamic
// programming") solves it at every step. Each iteration fixes the variables
// at a bound that the gradient pushes against (the clamped set), takes the
// Newton step of the others, and backtracks along the projection of that step
// onto the box. The factorization of H restricted to the free variables is
// part of the result: the backward pass solves the feedback gains with it.
//
// N is small (a robot's inputs), so the restriction to the free set is kept
// at full size: H with the clamped rows and columns replaced by those of the
// identity. Its factorization solves the free block and leaves the clamped
// entries of a right-hand side as they are. Allocates nothing.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "amc/model/small_ldlt.hpp"

namespace amc::optcon {

struct BoxQpSettings {
  int max_iterations = 50;
  double min_gradient = 1e-13;        // stop when |free gradient|_inf <= min_gradient * max(1, |g|_inf)
  double min_relative_improvement = 1e-15;
  double armijo = 0.1;                // accept a step size when the decrease is this share of the predicted one
  double step_factor = 0.6;           // backtracking factor
  double min_step = 1e-20;
};

enum class BoxQpStatus {
  converged,           // the free gradient vanished, or no further improvement
  all_clamped,         // every variable at a bound the gradient pushes against
  iteration_limit,     // max_iterations ran; x is feasible and better than the start
  not_positive_definite,
  no_descent,          // the line search found no decrease (rounding or a bad H)
};

template <int N>
struct BoxQpSolution {
  using Vector = Eigen::Matrix<double, N, 1>;
  Vector x;
  std::uint32_t clamped = 0;          // bit i: x_i is at a bound and the gradient pushes against it
  BoxQpStatus status = BoxQpStatus::converged;
  int iterations = 0;
  model::SmallLdlt<N> free_factor;    // of H with the clamped rows and columns replaced by the identity's

  bool ok() const { return status != BoxQpStatus::not_positive_definite && status != BoxQpStatus::no_descent; }
};

namespace detail {

template <int N>
std::uint32_t clamped_set(const Eigen::Matrix<double, N, 1>& x, const Eigen::Matrix<double, N, 1>& grad,
                         const Eigen::Matrix<double, N, 1>& lower, const Eigen::Matrix<double, N, 1>& upper) {
  std::uint32_t clamped = 0;
  for (int i = 0; i < N; ++i) {
    if ((x(i) <= lower(i) && grad(i) > 0.0) || (x(i) >= upper(i) && grad(i) < 0.0)) clamped |= 1u << i;
  }
  return clamped;
}

}  // namespace detail

// H with the rows and columns of the variables in `clamped` replaced by those of the identity.
template <int N>
void restrict_to_free(const Eigen::Matrix<double, N, N>& H, std::uint32_t clamped, Eigen::Matrix<double, N, N>& M) {
  M = H;
  for (int i = 0; i < N; ++i) {
    if (!(clamped & (1u << i))) continue;
    M.row(i).setZero();
    M.col(i).setZero();
    M(i, i) = 1.0;
  }
}

// Solves from x0 (projected onto the box first, e.g. the previous solution).
template <int N>
void solve_box_qp(const Eigen::Matrix<double, N, N>& H, const Eigen::Matrix<double, N, 1>& g,
                  const Eigen::Matrix<double, N, 1>& lower, const Eigen::Matrix<double, N, 1>& upper,
                  const Eigen::Matrix<double, N, 1>& x0, BoxQpSolution<N>& out, const BoxQpSettings& settings = {}) {
  using Vector = Eigen::Matrix<double, N, 1>;
  constexpr std::uint32_t all = N >= 32 ? ~0u : (1u << N) - 1u;
  auto value_of = [&](const Vector& x) { return x.dot(g) + 0.5 * x.dot(H.lazyProduct(x)); };

  Vector& x = out.x;
  x = x0.cwiseMax(lower).cwiseMin(upper);
  double value = value_of(x);
  const double gradient_scale = std::max(1.0, g.cwiseAbs().maxCoeff());
  std::uint32_t factored = ~0u;  // the clamped set free_factor belongs to (none yet)
  Eigen::Matrix<double, N, N> M;
  out.status = BoxQpStatus::iteration_limit;
  out.iterations = 0;
  double old_value = value;
  for (int iteration = 0; iteration < settings.max_iterations; ++iteration) {
    if (iteration > 0 && old_value - value <= settings.min_relative_improvement * std::abs(old_value)) {
      out.status = BoxQpStatus::converged;
      break;
    }
    old_value = value;
    Vector grad = g;
    grad.noalias() += H.lazyProduct(x);
    const std::uint32_t clamped = detail::clamped_set<N>(x, grad, lower, upper);
    out.clamped = clamped;
    if (clamped == all) {
      out.status = BoxQpStatus::all_clamped;
      break;
    }
    if (clamped != factored) {
      restrict_to_free<N>(H, clamped, M);
      out.free_factor.compute(M);
      factored = clamped;
      if (!out.free_factor.positive_definite()) {
        out.status = BoxQpStatus::not_positive_definite;
        return;
      }
    }
    double free_gradient = 0.0;
    for (int i = 0; i < N; ++i) {
      if (!(clamped & (1u << i))) free_gradient = std::max(free_gradient, std::abs(grad(i)));
    }
    if (free_gradient <= settings.min_gradient * gradient_scale) {
      out.status = BoxQpStatus::converged;
      break;
    }
    ++out.iterations;
    // The Newton point of the free variables with the clamped ones held:
    // H_ff y_f = -(g_f + H_fc x_c), y_c = x_c.
    Vector x_clamped = Vector::Zero();
    for (int i = 0; i < N; ++i) {
      if (clamped & (1u << i)) x_clamped(i) = x(i);
    }
    Vector y = g;
    y.noalias() += H.lazyProduct(x_clamped);
    y = -y;
    for (int i = 0; i < N; ++i) {
      if (clamped & (1u << i)) y(i) = x(i);
    }
    out.free_factor.solveInPlace(y);
    const Vector search = y - x;
    const double slope = search.dot(grad);
    if (!(slope < 0.0)) {
      // No descent along the Newton direction: x is the minimum to rounding.
      out.status = BoxQpStatus::converged;
      break;
    }
    double step = 1.0;
    Vector candidate = (x + search).cwiseMax(lower).cwiseMin(upper);
    double candidate_value = value_of(candidate);
    while ((candidate_value - value) > settings.armijo * step * slope) {
      step *= settings.step_factor;
      if (step < settings.min_step) {
        out.status = BoxQpStatus::no_descent;
        return;
      }
      candidate = (x + step * search).cwiseMax(lower).cwiseMin(upper);
      candidate_value = value_of(candidate);
    }
    x = candidate;
    value = candidate_value;
  }
  // The clamped set and its factorization at the returned x.
  Vector grad = g;
  grad.noalias() += H.lazyProduct(x);
  out.clamped = detail::clamped_set<N>(x, grad, lower, upper);
  if (out.clamped != factored) {
    restrict_to_free<N>(H, out.clamped, M);
    out.free_factor.compute(M);
    if (!out.free_factor.positive_definite()) out.status = BoxQpStatus::not_positive_definite;
  }
}

}  // namespace amc::optcon
