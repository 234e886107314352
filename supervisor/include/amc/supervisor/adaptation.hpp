// The adaptation layer (paper Sec. III-D, Fig. 1's red box): on each new
// state, what the MPC should solve next.
//
//   horizon  T = clamp(k_T d, T_min, T_max), d = |ball - goal|, rounded to
//            whole MPC steps
//   goal     the task's goal now (GoalTracker), as the terminal cost's x_d
//   costs    the task's weight scales
//
// Each change worth telling the MPC (the horizon by at least one step, the
// goal by more than goal_resolution_m, a new task) makes a new version of
// the settings; between changes the version stays, so the MPC is not asked
// to re-apply what it has. Plain class, no clock, no transport.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "amc/supervisor/task.hpp"

namespace amc::supervisor {

// What goes into an MpcSettings message.
struct MpcSettingsValues {
  std::uint64_t version = 0;
  double horizon_s = 0;
  Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();  // ball position; the state x_d is made from it
  std::vector<double> state_weight_scales, input_weight_scales, terminal_weight_scales;
  std::uint32_t iterations = 0;

  bool operator==(const MpcSettingsValues&) const = default;
};

class Adaptation {
 public:
  struct Settings {
    double goal_resolution_m = 1e-3;  // goal moves smaller than this wait for a larger one
  };
  Adaptation(const Task& task, const MpcLimits& limits, const Settings& settings);
  Adaptation(const Task& task, const MpcLimits& limits) : Adaptation(task, limits, Settings{}) {}

  // A new task (already checked by load_task): from task time 0, new version.
  void set_task(const Task& task);
  // A live goal for the running task.
  void set_goal(const Eigen::Vector2d& goal_m);

  // A new measured state at task time t_s with the ball at ball_m. Returns
  // true when the settings changed (a new version to publish).
  bool update(double t_s, const Eigen::Vector2d& ball_m);

  const MpcSettingsValues& settings() const { return settings_; }
  const Task& task() const { return task_; }
  const GoalTracker& goal() const { return tracker_; }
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
