#pragma once

// A simulation scenario (config/scenarios/*.toml): how long it runs, the goal
// the robot must reach or hold, where it starts, and the pushes it gets.
//
//   name = "push_recovery"
//   description = "..."
//   duration_s = 60
//   goal_m = [0.0, 0.0]                 # world (X, Y) of the ball centre (m)
//   initial_state = [0, 0, ...]         # optional, 10 numbers (BallbotModel order); default all zero
//   [[push]]
//   time_s = 5.0                        # scenario time, in [0, duration_s)
//   kind = "body_rate"                  # or "force", "place"
//   x = 0.1                             # world x component: rad/s (body_rate), N (force), m (place)
//   y = 0.0                             # world y component
//   duration_s = 0.2                    # force only (required there, refused for body_rate)
//
// Every value is checked; a bad file is refused with
// "file:line:column: key: problem" (amc::config::ConfigError).

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "amc/config/reader.hpp"

namespace amc::sim {

struct PushEvent {
  enum class Kind { body_rate, force, place };
  double time_s = 0.0;  // scenario time (s); ignored by BallbotSimulator::push, which acts now
  Kind kind = Kind::body_rate;
  // World-frame (x, y): the change of the body angular velocity (rad/s) for
  // body_rate, the horizontal force on the body CoM (N) for force, the ball
  // position (m) for place: the robot carried there and set down upright and
  // at rest (the paper's "perturb the robot manually to various distances").
  double x = 0.0;
  double y = 0.0;
  double duration_s = 0.0;  // force only, > 0; 0 for body_rate
};

struct Scenario {
  std::string name;
  std::string description;
  double duration_s = 0.0;
  Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();  // world ball position the robot must hold/reach
  std::vector<double> initial_state;                 // empty = all zero; else BallbotModel::nx numbers
  std::vector<PushEvent> pushes;                     // sorted by time (stable: file order among equal times)
};

// The scenario keys of an open document. finish() is the caller's, so a
// larger file (an experiment) can add its own tables; load_scenario refuses
// everything else.
Scenario read_scenario(config::TableReader& root);

// Load and check a scenario file; throws config::ConfigError. An experiment
// file (config/scenarios/experiment1.toml) is a scenario too: its
// [experiment] and [sweep] tables are amc-experiment's, not checked here.
Scenario load_scenario(const std::filesystem::path& file);

}  // namespace amc::sim
