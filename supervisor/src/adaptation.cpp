#include "amc/supervisor/adaptation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace amc::supervisor {

namespace {

void check_dim(const robots::TaskPoint& p, int dim, const char* what) {
  if (p.size() != dim) {
    throw std::invalid_argument(std::string(what) + " has " + std::to_string(p.size()) +
                                " coordinate(s); the task space has " + std::to_string(dim));
  }
}

const Task& checked(const Task& task, int dim) {
  if (!has_task_dim(task, dim)) {
    throw std::invalid_argument("task " + task.name + ": its goal positions do not have " + std::to_string(dim) +
                                " coordinate(s)");
  }
  return task;
}

}  // namespace

Adaptation::Adaptation(const Task& task, const MpcLimits& limits, const Settings& settings)
    : task_(checked(task, limits.task_dim)), limits_(limits), config_(settings), tracker_(task_) {
  set_task(task);
}

void Adaptation::set_task(const Task& task) {
  task_ = checked(task, limits_.task_dim);
  tracker_ = GoalTracker(task_);
  settings_.state_weight_scales = task_.state_weight_scales;
  settings_.input_weight_scales = task_.input_weight_scales;
  settings_.terminal_weight_scales = task_.terminal_weight_scales;
  settings_.iterations = static_cast<std::uint32_t>(task_.iterations);
  settings_.max_solve_time_s = task_.max_solve_time_s;
  force_ = true;
}

void Adaptation::set_goal(const robots::TaskPoint& goal) {
  check_dim(goal, limits_.task_dim, "goal");
  tracker_.set_goal(goal);
  force_ = true;
}

double Adaptation::round_to_steps(double horizon_s) const {
  const double steps = std::max(1.0, std::round(horizon_s / limits_.step_s));
  return std::min(steps * limits_.step_s, limits_.max_horizon_s);
}

bool Adaptation::update(double t_s, const robots::TaskPoint& position, double tilt_rad) {
  check_dim(position, limits_.task_dim, "position");
  const robots::TaskPoint goal = tracker_.update(t_s, position);
  wanted_horizon_s_ = task_.horizon.horizon(distance(position, goal), tilt_rad);
  const double horizon = round_to_steps(wanted_horizon_s_);
  const bool horizon_moved = std::abs(horizon - settings_.horizon_s) > 0.5 * limits_.step_s;
  // Before the first version there is no published goal to compare with.
  const bool goal_moved =
      settings_.goal.size() != goal.size() || distance(goal, settings_.goal) > config_.goal_resolution_m;
  if (!force_ && !horizon_moved && !goal_moved) return false;
  force_ = false;
  settings_.horizon_s = horizon;
  settings_.terminal_cost_to_go = task_.terminal.weight(horizon, task_.horizon);
  settings_.goal = goal;
  ++settings_.version;
  return true;
}

}  // namespace amc::supervisor
