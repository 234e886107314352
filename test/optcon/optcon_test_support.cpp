// The shared test problems, compiled once for every optcon test file.
#include "optcon_test_support.hpp"

namespace amc::optcon::test {

template <class Model>
Problem<Model>::Problem(const Model& m, const QuadraticCost<Model::nx, Model::nu>& c, const State& x_eq)
    : model(m), rk4(m, kStep), cost(c) {
  Eigen::Matrix<double, Model::nx, Model::nx> Q;
  Eigen::Matrix<double, Model::nu, Model::nu> R;
  lqrWeightsFromCost(cost, kStep, Q, R);
  lqr = discreteLqr(rk4, x_eq, Input::Zero(), Q, R);
  if (!lqr.ok()) throw std::runtime_error(std::string("test problem: LQR failed: ") + toString(lqr.status));
}

template struct Problem<model::BallbotModel>;
template struct Problem<model::CartPoleModel>;

Problem<model::BallbotModel> ballbotProblem() {
  const model::BallbotModel m;
  const auto cost = paperBallbotCost(m.parameters().ball_radius);
  return Problem<model::BallbotModel>(m, cost, cost.goal());
}

std::array<model::BallbotModel::State, 3> ballbotInitialStates() {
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

Problem<model::CartPoleModel> cartPoleProblem() {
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

}  // namespace amc::optcon::test
