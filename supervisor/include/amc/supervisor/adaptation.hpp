// The adaptation layer (paper Sec. III-D, Fig. 1's red box): on each new
// state, what the MPC should solve next.
//
//   horizon  T = clamp(k_T d + k_tilt tilt, T_min, T_max), d = |position -
//            goal| (the Euclidean distance in the robot's task space), tilt
//            the robot's (HorizonLaw), rounded to whole MPC steps
//   goal     the task's goal now (GoalTracker), a task point; the caller
//            makes the terminal cost's x_d from it (RobotDescription::goal_state)
//   costs    the task's weight scales; the terminal cost's share w of the
//            LQR's cost-to-go from the task's TerminalCostLaw at the horizon
//
// Each change worth telling the MPC (the horizon by at least one step, the
// goal by more than goal_resolution_m, a new task) makes a new version of
// the settings; between changes the version stays, so the MPC is not asked
// to re-apply what it has. Plain class, no clock, no transport.
#pragma once

#include <cstdint>
#include <vector>

#include "amc/supervisor/task.hpp"

namespace amc::supervisor {

// What goes into an MpcSettings message.
struct MpcSettingsValues {
  std::uint64_t version = 0;
  double horizon_s = 0;
  robots::TaskPoint goal;  // in the task space; the state x_d is made from it
  std::vector<double> state_weight_scales, input_weight_scales, terminal_weight_scales;
  double terminal_cost_to_go = 0;  // w of the terminal cost, from the task's TerminalCostLaw at horizon_s
  std::uint32_t iterations = 0;
  double max_solve_time_s = 0;  // the task's iLQG time budget; 0: the MPC's configured one

  bool operator==(const MpcSettingsValues&) const = default;
};

class Adaptation {
 public:
  struct Settings {
    double goal_resolution_m = 1e-3;  // goal moves smaller than this (task-space distance) wait for a larger one
  };
  // Throws std::invalid_argument when a goal position of the task does not
  // have limits.task_dim numbers (load_task refuses such files already).
  Adaptation(const Task& task, const MpcLimits& limits, const Settings& settings);
  Adaptation(const Task& task, const MpcLimits& limits) : Adaptation(task, limits, Settings{}) {}

  // A new task (already checked by load_task): from task time 0, new version.
  // Throws std::invalid_argument as the constructor; the running task then stays.
  void set_task(const Task& task);
  // A live goal for the running task. Throws std::invalid_argument for a
  // point of another dimension than the task space's.
  void set_goal(const robots::TaskPoint& goal);

  // A new measured state at task time t_s with the robot at `position` in
  // the task space, leaning by tilt_rad. Returns true when the settings
  // changed (a new version to publish). Throws std::invalid_argument for a
  // position of another dimension.
  bool update(double t_s, const robots::TaskPoint& position, double tilt_rad = 0.0);

  const MpcSettingsValues& settings() const { return settings_; }
  const Task& task() const { return task_; }
  const GoalTracker& goal() const { return tracker_; }
  const MpcLimits& limits() const { return limits_; }
  // The horizon the law asks for right now, before rounding to steps.
  double wanted_horizon_s() const { return wanted_horizon_s_; }

 private:
  double round_to_steps(double horizon_s) const;

  Task task_;
  MpcLimits limits_;
  Settings config_;
  GoalTracker tracker_;
  MpcSettingsValues settings_;
  bool force_ = true;  // the next update publishes whatever it computes
  double wanted_horizon_s_ = 0;
};

}  // namespace amc::supervisor
