// An experiment file (config/scenarios/*.toml): a scenario -- duration, goal,
// initial state, pushes: sim::Scenario's keys -- and what drives the robot:
//
//   [experiment]
//   task = "../tasks/station_keeping.toml"  # relative to this file; a fixed-goal task's goal becomes goal_m
//   controller = "mpc"                      # "mpc", "lqr" (the RT loop's clipped LQR) or "plain_lqr"
//   robot = "../robots/cartpole.toml"       # optional, relative to this file: the robot (default: the caller's)
//   plant_robot = "../robots/rezero_mismatch.toml"  # optional, relative to this file: the simulated plant's
//                                           # robot file, the same kind as robot's (default: the robot file); the
//                                           # MPC, RT loop and supervisor keep the robot file
//   mpc = "../cartpole/mpc.toml"            # optional: the MPC's settings; likewise sim, rt_loop, supervisor,
//                                           # estimator (default: <the caller's config folder>/<name>.toml)
//
//   [sweep]                                 # optional: one run per distance and controller
//   distances_m = [0.5, 1, 2, 3]            # goal at goal_m + (d, 0), the robot starting where initial_state puts it
//   controllers = ["plain_lqr", "lqr", "mpc"]
//
// Every key is checked; a bad file is refused with file:line:column
// (config::ConfigError), and so is a task file the MPC could not take.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "amc/robots/registry.hpp"
#include "amc/sim/scenario.hpp"
#include "amc/supervisor/task.hpp"

namespace amc::experiment {

// What applies the torques: the MPC's schedule through the RT loop (with the
// RT loop's own fallbacks and the supervisor's watchdog), or the RT loop's
// LQR fallback alone, with its ball-position error clipped as rt_loop.toml
// says (lqr) or not clipped at all (plain_lqr: Rezero's original LQR).
enum class Controller { mpc, lqr, plain_lqr };
const char* to_string(Controller c);
// "mpc", "lqr", "plain_lqr" (also "plain-lqr"); throws std::invalid_argument otherwise.
Controller controller_from_string(const std::string& s);

struct Sweep {
  std::vector<double> distances_m;     // > 0, in the file's order
  std::vector<Controller> controllers;
  bool empty() const { return distances_m.empty(); }
};

struct ExperimentFile {
  std::filesystem::path file;
  std::shared_ptr<const robots::RobotDescription> robot;  // of robot_file
  sim::Scenario scenario;           // read for the robot's dimensions
  std::filesystem::path task_file;  // resolved against the experiment file's folder
  std::filesystem::path robot_file, mpc_file, sim_file, rt_loop_file, supervisor_file, estimator_file;
  std::filesystem::path plant_robot_file;  // resolved; empty: the plant is the robot file's robot
  Controller controller = Controller::mpc;
  Sweep sweep;
};

// Reads the experiment file, once; the task and configuration files are
// only named here (resolved: the file's own, else default_robot_file and
// config_dir/<name>.toml). The robot file is loaded: the scenario is read
// for the robot's dimensions.
ExperimentFile load_experiment_file(const std::filesystem::path& file, const std::filesystem::path& config_dir,
                                    const std::filesystem::path& default_robot_file);

}  // namespace amc::experiment
