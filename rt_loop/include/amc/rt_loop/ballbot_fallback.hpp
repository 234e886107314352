// The ballbot's LQR fallback for the RT loop, shared by amc-rt-loop and its
// tests: the LQR about the upright robot at rest at a goal position, at the
// tick's period, with the weights the MPC's cost implies (paper Sec. III-E),
// as a SaturatedLqr whose ball-position error is clipped.
#pragma once

#include <Eigen/Core>

#include "amc/model/ballbot.hpp"
#include "amc/optcon/cost.hpp"
#include "amc/optcon/mpc_config.hpp"
#include "amc/rt_loop/fallback_law.hpp"

namespace amc::rt_loop {

using BallbotFallback = SaturatedLqr<model::BallbotModel::nx, model::BallbotModel::nu>;

// Upright, at rest, ball centre at goal_m (world X, Y in m).
model::BallbotModel::State ballbot_goal_state(const model::BallbotModel& model, const Eigen::Vector2d& goal_m);

// The position limit in the law's units: the ball angles (phi_x, phi_y) are
// the ball position / r, so max_position_error_m / r rad; infinity: none.
BallbotFallback::Position ballbot_position_limit(const model::BallbotModel& model, double max_position_error_m);

// discreteLqr of the RK4 model at period_s about ballbot_goal_state(goal_m)
// with lqrWeightsFromCost(cost, period_s), clipped at max_position_error_m.
// K does not depend on goal_m (the dynamics do not depend on phi), so
// re-targeting is BallbotFallback::with_goal. Throws std::runtime_error when
// the LQR fails, std::invalid_argument for a limit not > 0.
BallbotFallback ballbot_lqr_fallback(const model::BallbotModel& model, const optcon::QuadraticCost<10, 3>& cost,
                                     const Eigen::Vector2d& goal_m, double period_s, double max_position_error_m);
// The same with the cost of config/mpc.toml.
BallbotFallback ballbot_lqr_fallback(const model::BallbotModel& model, const optcon::MpcConfig& mpc,
                                     const Eigen::Vector2d& goal_m, double period_s, double max_position_error_m);

}  // namespace amc::rt_loop
