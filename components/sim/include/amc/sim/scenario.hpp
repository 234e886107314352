#pragma once

// A simulation scenario (config/scenarios/*.toml), for any robot: how long it runs, the goal
// the robot must reach or hold, where it starts, and the pushes it gets.
//
//   name = "push_recovery"
//   description = "..."
//   duration_s = 60
//   goal_m = [0.0, 0.0]                 # the task-space goal: the robot's task_dim numbers (ballbot: ball X, Y in m)
//   initial_state = [0, 0, ...]         # optional, nx numbers (the model's state order); default: the goal state at the origin
//   [[push]]
//   time_s = 5.0                        # scenario time, in [0, duration_s)
//   kind = "body_rate"                  # or "force", "place": what each means is the robot's (robot.hpp, PushKind)
//   x = 0.1                             # the push's first number (ballbot: world x of rad/s, N or m)
//   y = 0.0                             # its second (optional for a one-dimensional robot: 0)
//   duration_s = 0.2                    # force only (required there, refused for body_rate)
//
// Every value is checked; a bad file is refused with
// "file:line:column: key: problem" (amc::config::ConfigError).

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "amc/config/reader.hpp"
#include "amc/robots/robot.hpp"

namespace amc::sim {

struct PushEvent {
  // body_rate is the robot's velocity push (robots::PushKind::velocity).
  enum class Kind { body_rate, force, place };
  double time_s = 0.0;  // scenario time (s); ignored by BallbotSimulator::push, which acts now
  Kind kind = Kind::body_rate;
  // The push's two numbers, as the robot reads them (ballbot, world frame:
  // the change of the body angular velocity in rad/s for body_rate, the
  // horizontal force on the body CoM in N for force, the ball position in m
  // for place: carried there and set down balanced (upright without a CoM
  // offset) and at rest, the paper's "perturb the robot manually to various
  // distances").
  double x = 0.0;
  double y = 0.0;
  double duration_s = 0.0;  // force only, > 0; 0 for body_rate
};

struct Scenario {
  std::string name;
  std::string description;
  double duration_s = 0.0;
  robots::TaskPoint goal_m;             // the task-space goal the robot must hold or reach
  std::vector<double> initial_state;    // empty: the goal state at the origin; else nx numbers
  std::vector<PushEvent> pushes;                     // sorted by time (stable: file order among equal times)
};

// The scenario keys of an open document. finish() is the caller's, so a
// larger file (an experiment) can add its own tables; load_scenario refuses
// everything else.
// nx and task_dim are the robot's (robots::RobotDescription).
Scenario read_scenario(config::TableReader& root, int nx, int task_dim);

// Load and check a scenario file; throws config::ConfigError. An experiment
// file (config/scenarios/experiment1.toml) is a scenario too: its
// [experiment] and [sweep] tables are amc-experiment's, not checked here.
Scenario load_scenario(const std::filesystem::path& file, int nx, int task_dim);

// "scenario push_recovery (12 pushes over 60.000000 s, goal (0, 0))"; "no
// scenario" for the empty one (no name).
std::string describe(const Scenario& s);

}  // namespace amc::sim
