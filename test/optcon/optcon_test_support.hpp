// Problems shared by the optcon tests: the paper's ballbot problem, a
// cart-pole balancing problem, their LQR initializations, and the adjoint
// gradient of the discrete cost (a solver-independent optimality check).
#pragma once

#include <array>
#include <cstdint>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "amc/model/ballbot.hpp"
#include "amc/model/cartpole.hpp"
#include "amc/model/rk4_discretization.hpp"
#include "amc/optcon/ballbot_cost.hpp"
#include "amc/optcon/ilqg.hpp"
#include "amc/optcon/lqr.hpp"

namespace amc::optcon::test {

inline constexpr double kStep = 0.02;

template <class Model>
struct Problem {
  using State = typename Model::State;
  using Input = typename Model::Input;
  Model model;
  model::Rk4Discretization<Model> rk4;
  QuadraticCost<Model::nx, Model::nu> cost;
  LqrController<Model> lqr;

  // The LQR about x_eq at kStep with the cost's weights; throws if it fails.
  // Defined in optcon_test_support.cpp for the two models: compiled once,
  // not in every test file (the LQR's instantiation is heavy).
  Problem(const Model& m, const QuadraticCost<Model::nx, Model::nu>& c, const State& x_eq);
};
extern template struct Problem<model::BallbotModel>;
extern template struct Problem<model::CartPoleModel>;

// The paper's problem: Rezero, paper cost, goal x_d; LQR at the goal.
Problem<model::BallbotModel> ballbot_problem();

// Pushed away from the goal (0.5 to 2 m) and tilted (up to 0.1 rad).
std::array<model::BallbotModel::State, 3> ballbot_initial_states();

// Cart-pole balancing upright (th = pi) at the rail's origin.
Problem<model::CartPoleModel> cartpole_problem();

inline model::CartPoleModel::State cartpole_initial_state() { return {0.5, 0.0, M_PI - 0.3, 0.0}; }

// First-order optimality, measured in closed loop: the derivative of J along
// a perturbation of the feedforward of a time-varying affine policy,
//   u_k = G_k [1; x] + eps d_k,   dJ/deps at 0 by central differences.
// (The open-loop gradient dJ/du_k is a poor measure on an unstable robot:
// rounding in the adjoint recursion grows like the unstable mode over the
// horizon, about e^(7/s * 3 s) for the ballbot.) d_k is a fixed pseudo-random
// direction with entries in [-1, 1].
template <class Model, class Cost, class GainAt>
double closed_loop_derivative(const model::Rk4Discretization<Model>& rk4, const Cost& cost,
                            const typename Model::State& x0, int steps, GainAt&& gain_at, double eps = 1e-4) {
  auto J = [&](double e) {
    std::uint32_t seed = 12345;
    auto next = [&seed] {  // a small LCG: the same direction for both signs of e
      seed = seed * 1664525u + 1013904223u;
      return static_cast<double>(seed >> 8) / static_cast<double>(1u << 24) * 2.0 - 1.0;
    };
    typename Model::State x = x0, x_next;
    typename Model::Input u;
    double total = 0.0;
    for (int k = 0; k < steps; ++k) {
      apply_affine_gain<Model::nx, Model::nu>(gain_at(k), x, u);
      for (int i = 0; i < Model::nu; ++i) u(i) += e * next();
      total += rk4.step_length() * cost.running(x, u);
      rk4.step(x, u, x_next);
      x = x_next;
    }
    return total + cost.terminal(x);
  };
  return (J(eps) - J(-eps)) / (2 * eps);
}

// The open-loop gradient max_k |dJ/du_k| of J = h(x_N) + sum dt l(x_k, u_k)
// along (x, u), by the adjoint recursion lambda_N = h_x,
// lambda_k = dt l_x + A_k^T lambda_{k+1}, dJ/du_k = dt l_u + B_k^T lambda_{k+1}.
template <class Model, class Cost>
double max_input_gradient(const model::Rk4Discretization<Model>& rk4, const Cost& cost,
                        const std::vector<typename Model::State>& x, const std::vector<typename Model::Input>& u) {
  const int steps = static_cast<int>(u.size());
  TerminalCostDerivatives<Model::nx> t;
  cost.terminal_derivatives(x.back(), t);
  typename Model::State lambda = t.hx;
  RunningCostDerivatives<Model::nx, Model::nu> d;
  model::Rk4Workspace<Model> ws;
  typename Model::State x_next;
  typename Model::StateMatrix A;
  typename Model::InputMatrix B;
  double max_gradient = 0.0;
  for (int k = steps - 1; k >= 0; --k) {
    const auto i = static_cast<std::size_t>(k);
    rk4.step_with_jacobians(x[i], u[i], x_next, A, B, ws);
    cost.running_derivatives(x[i], u[i], d);
    const typename Model::Input g = rk4.step_length() * d.lu + B.transpose() * lambda;
    max_gradient = std::max(max_gradient, g.cwiseAbs().maxCoeff());
    lambda = rk4.step_length() * d.lx + A.transpose() * lambda;
  }
  return max_gradient;
}

// The solver's nominal trajectory as vectors.
template <class Solver>
void nominal(const Solver& s, std::vector<typename Solver::State>& x, std::vector<typename Solver::Input>& u) {
  x.resize(static_cast<std::size_t>(s.steps()) + 1);
  u.resize(static_cast<std::size_t>(s.steps()));
  for (int k = 0; k <= s.steps(); ++k) x[static_cast<std::size_t>(k)] = s.state(k);
  for (int k = 0; k < s.steps(); ++k) u[static_cast<std::size_t>(k)] = s.input(k);
}

inline IlqgSettings converged_settings() {
  IlqgSettings s;
  s.mode = IterationMode::to_convergence;
  s.max_iterations = 200;
  s.tolerance = 1e-14;
  return s;
}

}  // namespace amc::optcon::test
