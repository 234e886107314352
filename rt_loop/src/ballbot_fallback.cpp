#include "amc/rt_loop/ballbot_fallback.hpp"

#include <stdexcept>
#include <string>

#include "amc/model/rk4_discretization.hpp"
#include "amc/optcon/lqr.hpp"

namespace amc::rt_loop {

using Model = model::BallbotModel;

Model::State ballbot_goal_state(const Model& model, const Eigen::Vector2d& goal_m) {
  Model::State x = Model::State::Zero();
  model.setBallPosition(x, goal_m);
  return x;
}

BallbotFallback::Position ballbot_position_limit(const Model& model, double max_position_error_m) {
  if (!(max_position_error_m > 0.0)) throw std::invalid_argument("fallback: max position error must be > 0");
  return {Model::Index::phi_x, Model::Index::phi_y, max_position_error_m / model.parameters().ball_radius};
}

BallbotFallback ballbot_lqr_fallback(const Model& model, const optcon::QuadraticCost<10, 3>& cost,
                                     const Eigen::Vector2d& goal_m, double period_s, double max_position_error_m) {
  Eigen::Matrix<double, Model::nx, Model::nx> Q;
  Eigen::Matrix<double, Model::nu, Model::nu> R;
  optcon::lqrWeightsFromCost(cost, period_s, Q, R);
  const model::Rk4Discretization<Model> rk4(model, period_s);
  const auto lqr = optcon::discreteLqr(rk4, ballbot_goal_state(model, goal_m), Model::Input::Zero(), Q, R);
  if (!lqr.ok()) {
    std::string what("LQR fallback: ");
    what += optcon::toString(lqr.status);
    throw std::runtime_error(what);
  }
  // discreteLqr's law is u = u_eq - K (x - x_eq).
  return BallbotFallback(-lqr.K, lqr.x_eq, lqr.u_eq, ballbot_position_limit(model, max_position_error_m));
}

BallbotFallback ballbot_lqr_fallback(const Model& model, const optcon::MpcConfig& mpc, const Eigen::Vector2d& goal_m,
                                     double period_s, double max_position_error_m) {
  optcon::QuadraticCost<10, 3> cost;
  optcon::applyCostConfig(mpc.cost, cost);
  return ballbot_lqr_fallback(model, cost, goal_m, period_s, max_position_error_m);
}

}  // namespace amc::rt_loop
