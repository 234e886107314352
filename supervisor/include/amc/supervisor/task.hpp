// A task: what the robot is asked to do, as a file (config/tasks/*.toml).
//
// It fixes the adaptation law of the horizon, T = clamp(k_T d, T_min, T_max)
// with d the ball's distance to the goal (paper Sec. V-B), optional scales of
// the MPC's cost weights, and where the goal is over time: fixed (station
// keeping, experiment 1), a profile of steps and ramps (experiment 2, the
// joystick replaced by a script), or a tour of waypoints.
//
// load_task() checks the whole file, including against the MPC's limits
// (T_max within its max_horizon), before anything takes effect: a refused
// file throws config::ConfigError with file:line:column and the caller keeps
// the task it had.
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <vector>

#include "amc/config/reader.hpp"

namespace amc::supervisor {

// What the MPC accepts, for checking tasks against it.
struct MpcLimits {
  double step_s = 0.02;       // the MPC's step: horizons are whole numbers of it
  double max_horizon_s = 5.0; // the solver's capacity
  int nx = 10, nu = 3;        // lengths of the weight-scale vectors
};

struct HorizonLaw {
  double gain_s_per_m = 1.5;  // k_T
  double min_s = 0.5;         // T_min (paper V-B: 0.5 s)
  double max_s = 3.0;         // T_max
  double horizon(double distance_m) const;
};

// One change of the goal in a profile: at `at_s` (task time), jump (step) or
// move linearly over duration_s (ramp) from wherever the goal then is to `to_m`.
struct GoalSegment {
  enum class Kind { step, ramp };
  double at_s = 0;
  Kind kind = Kind::step;
  Eigen::Vector2d to_m = Eigen::Vector2d::Zero();
  double duration_s = 0;  // ramps only
};

struct Waypoint {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double tolerance_m = 0.05;  // reached when the ball is this close ...
  double dwell_s = 1.0;       // ... for this long
};

struct Task {
  enum class GoalKind { fixed, profile, waypoints };

  std::string name;
  std::string description;
  std::filesystem::path file;  // where it was loaded from ("" for built-in)
  HorizonLaw horizon;
  int iterations = 4;          // iLQG iterations per solve; 0: to convergence
  // Empty: as configured in mpc.toml; else nx / nu / nx factors on the diagonals.
  std::vector<double> state_weight_scales, input_weight_scales, terminal_weight_scales;

  GoalKind goal_kind = GoalKind::fixed;
  Eigen::Vector2d start_goal_m = Eigen::Vector2d::Zero();  // fixed: the goal; profile: before the first segment
  std::vector<GoalSegment> segments;                       // profile, sorted by at_s, not overlapping
  std::vector<Waypoint> waypoints;                         // waypoints, in order
  bool loop = false;                                       // waypoints: start over after the last
};

const char* to_string(Task::GoalKind k);

Task read_task(config::TableReader& root, const MpcLimits& limits);
Task load_task(const std::filesystem::path& file, const MpcLimits& limits);

// Where the goal is, as the task runs. Plain value, no clock: the caller
// passes task time (s since the task started) and the ball's position.
class GoalTracker {
 public:
  explicit GoalTracker(const Task& task);

  // The goal now. Waypoints advance when the ball has stayed within a
  // waypoint's tolerance for its dwell time (call at least at the state rate).
  Eigen::Vector2d update(double t_s, const Eigen::Vector2d& ball_m);
  // A live goal (amc-ctl goal X Y): from now on the goal stays there; the
  // task's horizon law and costs stay in force.
  void set_goal(const Eigen::Vector2d& goal_m);

  const Eigen::Vector2d& goal() const { return goal_; }
  // Profile: past its last segment; waypoints: the last one reached (never with loop); fixed: never.
  bool finished() const { return finished_; }
  int waypoint_index() const { return waypoint_; }

 private:
  Task::GoalKind kind_;
  std::vector<GoalSegment> segments_;
  std::vector<Waypoint> waypoints_;
  bool loop_;
  Eigen::Vector2d start_;
  Eigen::Vector2d goal_;
  bool overridden_ = false;
  bool finished_ = false;
  int waypoint_ = 0;
  double inside_since_s_ = -1;  // task time the ball entered the current waypoint's tolerance; -1: outside
};

}  // namespace amc::supervisor
