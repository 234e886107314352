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

  Problem(const Model& m, const QuadraticCost<Model::nx, Model::nu>& c, const State& x_eq)
      : model(m), rk4(m, kStep), cost(c) {
    Eigen::Matrix<double, Model::nx, Model::nx> Q;
    Eigen::Matrix<double, Model::nu, Model::nu> R;
    lqrWeightsFromCost(cost, kStep, Q, R);
    lqr = discreteLqr(rk4, x_eq, Input::Zero(), Q, R);
    if (!lqr.ok()) throw std::runtime_error(std::string("test problem: LQR failed: ") + toString(lqr.status));
  }
};

// The paper's problem: Rezero, paper cost, goal x_d; LQR at the goal.
inline Problem<model::BallbotModel> ballbotProblem() {
  const model::BallbotModel m;
  const auto cost = paperBallbotCost(m.parameters().ball_radius);
  return Problem<model::BallbotModel>(m, cost, cost.goal());
}

// Pushed away from the goal (0.5 to 2 m) and tilted (up to 0.1 rad).
inline std::array<model::BallbotModel::State, 3> ballbotInitialStates() {
  using I = model::BallbotModel::Index;
  const model::BallbotModel m;
  const double r = m.parameters().ball_radius;
  const auto goal = paperBallbotCost(r).goal();
  std::array<model::BallbotModel::State, 3> x0s;
  x0s.fill(goal);
  x0s[0](I::phi_x) += 0.5 / r;
  x0s[0](I::theta_x) = 0.1;
  x0s[1](I::phi_x) -= 0.8 / r;
  x0s[1](I::phi_y) += 0.8 / r;  // 1.13 m
  x0s[1](I::theta_y) = -0.1;
  x0s[1](I::theta_x_rate) = 0.2;
  x0s[2](I::phi_y) -= 2.0 / r;
  x0s[2](I::theta_x) = -0.05;
  x0s[2](I::theta_y) = 0.08;
  x0s[2](I::theta_z) = 0.1;
  return x0s;
}

// Cart-pole balancing upright (th = pi) at the rail's origin.
inline Problem<model::CartPoleModel> cartPoleProblem() {
  QuadraticCost<4, 1> cost;
  const Eigen::Vector4d upright(0.0, 0.0, M_PI, 0.0);
  cost.setRunningStateWeight(Eigen::Vector4d(1.0, 0.1, 5.0, 0.1).asDiagonal());
  cost.setRunningInputWeight(Eigen::Matrix<double, 1, 1>(0.1));
  cost.setRunningReference(upright, Eigen::Matrix<double, 1, 1>::Zero());
  cost.setTerminalWeight(Eigen::Vector4d(10.0, 1.0, 10.0, 1.0).asDiagonal());
  cost.setTerminalScale(10.0);
  cost.setGoal(upright);
  return Problem<model::CartPoleModel>(model::CartPoleModel{}, cost, upright);
}

inline model::CartPoleModel::State cartPoleInitialState() { return {0.5, 0.0, M_PI - 0.3, 0.0}; }

// First-order optimality, measured in closed loop: the derivative of J along
// a perturbation of the feedforward of a time-varying affine policy,
//   u_k = G_k [1; x] + eps d_k,   dJ/deps at 0 by central differences.
// (The open-loop gradient dJ/du_k is a poor measure on an unstable robot:
// rounding in the adjoint recursion grows like the unstable mode over the
// horizon, about e^(7/s * 3 s) for the ballbot.) d_k is a fixed pseudo-random
// direction with entries in [-1, 1].
template <class Model, class Cost, class GainAt>
double closedLoopDerivative(const model::Rk4Discretization<Model>& rk4, const Cost& cost,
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
      applyAffineGain<Model::nx, Model::nu>(gain_at(k), x, u);
      for (int i = 0; i < Model::nu; ++i) u(i) += e * next();
      total += rk4.stepLength() * cost.running(x, u);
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
double maxInputGradient(const model::Rk4Discretization<Model>& rk4, const Cost& cost,
                        const std::vector<typename Model::State>& x, const std::vector<typename Model::Input>& u) {
  const int steps = static_cast<int>(u.size());
  TerminalCostDerivatives<Model::nx> t;
  cost.terminalDerivatives(x.back(), t);
  typename Model::State lambda = t.hx;
  RunningCostDerivatives<Model::nx, Model::nu> d;
  model::Rk4Workspace<Model> ws;
  typename Model::State x_next;
  typename Model::StateMatrix A;
  typename Model::InputMatrix B;
  double max_gradient = 0.0;
  for (int k = steps - 1; k >= 0; --k) {
    const auto i = static_cast<std::size_t>(k);
    rk4.stepWithJacobians(x[i], u[i], x_next, A, B, ws);
    cost.runningDerivatives(x[i], u[i], d);
    const typename Model::Input g = rk4.stepLength() * d.lu + B.transpose() * lambda;
    max_gradient = std::max(max_gradient, g.cwiseAbs().maxCoeff());
    lambda = rk4.stepLength() * d.lx + A.transpose() * lambda;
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

inline IlqgSettings convergedSettings() {
  IlqgSettings s;
  s.mode = IterationMode::to_convergence;
  s.max_iterations = 200;
  s.tolerance = 1e-14;
  return s;
}

}  // namespace amc::optcon::test
