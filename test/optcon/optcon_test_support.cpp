// The shared test problems, compiled once for every optcon test file.
#include "optcon_test_support.hpp"

namespace amc::optcon::test {

template <class Model>
Problem<Model>::Problem(const Model& m, const QuadraticCost<Model::nx, Model::nu>& c, const State& x_eq)
    : model(m), rk4(m, kStep), cost(c) {
  Eigen::Matrix<double, Model::nx, Model::nx> Q;
  Eigen::Matrix<double, Model::nu, Model::nu> R;
  lqr_weights_from_cost(cost, kStep, Q, R);
  lqr = discrete_lqr(rk4, x_eq, Input::Zero(), Q, R);
  if (!lqr.ok()) throw std::runtime_error(std::string("test problem: LQR failed: ") + to_string(lqr.status));
}

template struct Problem<model::BallbotModel>;
template struct Problem<model::CartPoleModel>;

Problem<model::BallbotModel> ballbot_problem() {
  const model::BallbotModel m;
  const auto cost = paper_ballbot_cost(m.parameters().ball_radius);
  return Problem<model::BallbotModel>(m, cost, cost.goal());
}

std::array<model::BallbotModel::State, 3> ballbot_initial_states() {
  using I = model::BallbotModel::Index;
  const model::BallbotModel m;
  const double r = m.parameters().ball_radius;
  const auto goal = paper_ballbot_cost(r).goal();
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

Problem<model::CartPoleModel> cartpole_problem() {
  QuadraticCost<4, 1> cost;
  const Eigen::Vector4d upright(0.0, 0.0, M_PI, 0.0);
  cost.set_running_state_weight(Eigen::Vector4d(1.0, 0.1, 5.0, 0.1).asDiagonal());
  cost.set_running_input_weight(Eigen::Matrix<double, 1, 1>(0.1));
  cost.set_running_reference(upright, Eigen::Matrix<double, 1, 1>::Zero());
  cost.set_terminal_weight(Eigen::Vector4d(10.0, 1.0, 10.0, 1.0).asDiagonal());
  cost.set_terminal_scale(10.0);
  cost.set_goal(upright);
  return Problem<model::CartPoleModel>(model::CartPoleModel{}, cost, upright);
}

}  // namespace amc::optcon::test
