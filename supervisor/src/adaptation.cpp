#include "amc/supervisor/adaptation.hpp"

#include <algorithm>
#include <cmath>

namespace amc::supervisor {

Adaptation::Adaptation(const Task& task, const MpcLimits& limits, const Settings& settings)
    : task_(task), limits_(limits), config_(settings), tracker_(task) {
  set_task(task);
}

void Adaptation::set_task(const Task& task) {
  task_ = task;
  tracker_ = GoalTracker(task_);
  settings_.state_weight_scales = task_.state_weight_scales;
  settings_.input_weight_scales = task_.input_weight_scales;
  settings_.terminal_weight_scales = task_.terminal_weight_scales;
  settings_.iterations = static_cast<std::uint32_t>(task_.iterations);
  force_ = true;
}

void Adaptation::set_goal(const Eigen::Vector2d& goal_m) {
  tracker_.set_goal(goal_m);
  force_ = true;
}

double Adaptation::round_to_steps(double horizon_s) const {
  const double steps = std::max(1.0, std::round(horizon_s / limits_.step_s));
  return std::min(steps * limits_.step_s, limits_.max_horizon_s);
}

bool Adaptation::update(double t_s, const Eigen::Vector2d& ball_m) {
  const Eigen::Vector2d goal = tracker_.update(t_s, ball_m);
  wanted_horizon_s_ = task_.horizon.horizon((ball_m - goal).norm());
  const double horizon = round_to_steps(wanted_horizon_s_);
  const bool horizon_moved = std::abs(horizon - settings_.horizon_s) > 0.5 * limits_.step_s;
  const bool goal_moved = (goal - settings_.goal_m).norm() > config_.goal_resolution_m;
  if (!force_ && !horizon_moved && !goal_moved) return false;
  force_ = false;
  settings_.horizon_s = horizon;
  settings_.goal_m = goal;
  ++settings_.version;
  return true;
}

}  // namespace amc::supervisor
