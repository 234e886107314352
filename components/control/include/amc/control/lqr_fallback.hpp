// The RT loop's LQR fallback for any robot: the LQR about the robot's goal
// state at a task point, at the tick's period, with the weights the MPC's
// cost implies (paper Sec. III-E), as a SaturatedLqr whose position error
// (the robot's position coordinates) is clipped at a distance in metres.
// Since the dynamics do not depend on the position coordinates (robot.hpp),
// K is the same for every goal and re-targeting is SaturatedLqr::with_goal.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "amc/model/rk4_discretization.hpp"
#include "amc/optcon/cost.hpp"
#include "amc/optcon/lqr.hpp"
#include "amc/optcon/mpc_config.hpp"
#include "amc/robots/robot.hpp"
#include "amc/control/fallback_law.hpp"

namespace amc::control {

template <robots::Robot R>
using FallbackOf = SaturatedLqr<R::Model::nx, R::Model::nu>;

// The position limit in the law's units: max_position_error_m over the
// metres per unit of the robot's position coordinates (which must agree in
// magnitude, so that a norm in the state is one in metres); infinity: none.
template <robots::Robot R>
typename FallbackOf<R>::Position position_limit(const R& robot, double max_position_error_m) {
  if (!(max_position_error_m > 0.0)) throw std::invalid_argument("fallback: max position error must be > 0");
  const robots::PositionCoordinates c = robot.position();
  typename FallbackOf<R>::Position p;
  const double unit = std::abs(c.metres_per_unit[0]);
  for (int k = 0; k < c.count; ++k) {
    if (std::abs(std::abs(c.metres_per_unit[static_cast<std::size_t>(k)]) - unit) > 1e-12 * unit) {
      throw std::invalid_argument("fallback: the robot's position coordinates have different units");
    }
    p.index[static_cast<std::size_t>(k)] = c.index[static_cast<std::size_t>(k)];
  }
  p.max_norm = max_position_error_m / unit;
  return p;
}

// discrete_lqr of the RK4 model at period_s about x_goal (an equilibrium
// under the robot's equilibrium input) with lqr_weights_from_cost(cost,
// period_s), clipped at max_position_error_m. Throws std::runtime_error when
// the LQR fails, std::invalid_argument for a limit not > 0.
template <robots::Robot R>
FallbackOf<R> lqr_fallback_about(const R& robot, const optcon::QuadraticCost<R::Model::nx, R::Model::nu>& cost,
                                 const typename R::Model::State& x_goal, double period_s,
                                 double max_position_error_m) {
  using Model = typename R::Model;
  Eigen::Matrix<double, Model::nx, Model::nx> Q;
  Eigen::Matrix<double, Model::nu, Model::nu> Rw;
  optcon::lqr_weights_from_cost(cost, period_s, Q, Rw);
  const model::Rk4Discretization<Model> rk4(robot.model(), period_s);
  const auto lqr = optcon::discrete_lqr(rk4, x_goal, robot.equilibrium_input(), Q, Rw);
  if (!lqr.ok()) {
    std::string what("LQR fallback: ");
    what += optcon::to_string(lqr.status);
    throw std::runtime_error(what);
  }
  // discrete_lqr's law is u = u_eq - K (x - x_eq).
  return FallbackOf<R>(-lqr.K, lqr.x_eq, lqr.u_eq, position_limit(robot, max_position_error_m));
}

// The same about the robot's goal state at task point `goal`.
template <robots::Robot R>
FallbackOf<R> lqr_fallback(const R& robot, const optcon::QuadraticCost<R::Model::nx, R::Model::nu>& cost,
                           const robots::TaskPoint& goal, double period_s, double max_position_error_m) {
  return lqr_fallback_about(robot, cost, robot.goal_state(goal), period_s, max_position_error_m);
}

// The same with the cost of the MPC's configuration (mpc.toml).
template <robots::Robot R>
FallbackOf<R> lqr_fallback(const R& robot, const optcon::MpcConfig& mpc, const robots::TaskPoint& goal,
                           double period_s, double max_position_error_m) {
  optcon::QuadraticCost<R::Model::nx, R::Model::nu> cost;
  optcon::apply_cost_config(mpc.cost, cost);
  return lqr_fallback(robot, cost, goal, period_s, max_position_error_m);
}

}  // namespace amc::control
