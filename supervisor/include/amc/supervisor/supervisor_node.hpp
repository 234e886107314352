// The supervisor as a node, for any robot: the adaptation layer, the
// watchdog and the task switching between messages and those classes. The
// robot is seen only through its RobotDescription (the task position of a
// state, the goal state of a task point). No transport, no clock:
// amc-supervisor drives it over DDS on the wall clock.
//
//   if (node.on_state(state)) settings_writer.write(node.settings_message());
//   node.on_mpc_status(now, status);            node.on_mode_command(command);
//   node.on_task_command(task_command, answer); result_writer.write(answer);
//   if (node.tick(now, mode_out)) mode_writer.write(mode_out);
//
// What it does worth a log line (task switches, refused files, live goals,
// its mode changes, ignored commands) goes to the Log callback.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <optional>
#include <string>
#include <vector>

#include "amc/common/control_mode.hpp"
#include "amc/common/log.hpp"
#include "amc/dds/component_health.hpp"
#include "amc/dds/types.hpp"
#include "amc/robots/registry.hpp"
#include "amc/supervisor/adaptation.hpp"
#include "amc/supervisor/supervisor_config.hpp"
#include "amc/supervisor/task.hpp"
#include "amc/supervisor/watchdog.hpp"

namespace amc::supervisor {

class SupervisorNode {
 public:
  // The issuer of the node's ModeCommands; commands with it are its own, not an operator's.
  static constexpr const char* kIssuer = "supervisor";
  using Log = std::function<void(log::Level, const std::string&)>;
  // Through amc::log.
  static void default_log(log::Level level, const std::string& line);

  // robot outlives the node. limits: the MPC's step and horizon and the
  // robot's sizes. Throws std::invalid_argument when the limits' sizes are
  // not the robot's or the task's goals are not in its task space.
  SupervisorNode(const robots::RobotDescription& robot, const MpcLimits& limits, const SupervisorConfig& config,
                 const Task& task, Log log = default_log);

  // --- inputs ----------------------------------------------------------------
  // A measured state: the adaptation at its task time (the first state after
  // a task was set is task time 0). True when new settings are to be
  // published (settings_message()). A state of another dimension or with a
  // non-finite value is ignored.
  bool on_state(const msg::State& m);
  // The newest settings: goal_state is the robot's goal state for the goal,
  // stamped with the state they were made from.
  msg::MpcSettings& settings_message() { return settings_msg_; }

  // The estimator's ModelEstimate: the robot file's robot with its values
  // balances leaning (a body CoM off the axis), and the adaptation's tilt is
  // measured from that equilibrium, not from upright, so a robot at rest
  // there is not taken for one recovering from a push. The settings' goal
  // states stay the robot file's (the MPC and the RT loop move them to their
  // estimate). An estimate for other parameters, or with a value that is not
  // finite, is refused (false) and changes nothing; `text` is the log line.
  bool on_model_estimate(const msg::ModelEstimate& m, std::string& text);
  // The estimate the tilt is measured from; 0: none (from upright).
  std::uint64_t model_version() const { return model_version_; }
  // The tilt the adaptation sees: from the estimate's equilibrium at x's task point.
  double tilt_from_equilibrium(std::span<const double> x);

  void on_mpc_status(std::uint64_t now_ns, const msg::MpcStatus& m);
  // The number of live MPC status writers changed (Watchdog::on_mpc_liveliness).
  void on_mpc_liveliness(std::uint64_t now_ns, int alive_writers);
  void on_mpc_deadline_missed(std::uint64_t now_ns);
  // An operator's mode command: the mode the watchdog now respects, nothing
  // for the node's own commands and for a mode this build does not know
  // (logged and ignored rather than guessed).
  std::optional<ControlMode> on_mode_command(const msg::ModeCommand& m);
  // TASK_LOAD_FILE: load_task with the limits, then switch; TASK_SET_GOAL: a
  // live goal of task_dim finite numbers. The answer (request id, accepted,
  // the task now running, why not) is filled for any command.
  void on_task_command(const msg::TaskCommand& m, msg::TaskResult& answer);
  // Re-reads the running task's file (SIGHUP); false (logged, the task goes on) when refused.
  bool reload_task();
  // Time passes: the watchdog's silence check; true when a ModeCommand is to be sent (out filled).
  bool tick(std::uint64_t now_ns, msg::ModeCommand& out);

  // --- for the heartbeat and the log -----------------------------------------
  bool has_state() const { return has_state_; }  // a valid state has come in
  const Task& task() const { return adaptation_.task(); }
  std::uint64_t settings_version() const { return adaptation_.settings().version; }
  double horizon_s() const { return adaptation_.settings().horizon_s; }
  // The goal of the newest settings; before the first, the task's goal.
  const robots::TaskPoint& goal() const;
  const std::string& fault() const { return watchdog_.fault(); }  // "" while the MPC is healthy
  std::uint64_t faults() const { return watchdog_.faults(); }
  std::uint64_t mode_commands() const { return mode_commands_; }
  const Adaptation& adaptation() const { return adaptation_; }
  const Watchdog& watchdog() const { return watchdog_; }
  const robots::RobotDescription& robot() const { return robot_; }
  // The heartbeat: the running task, degraded with the watchdog's fault
  // while the MPC is faulty; the settings in force, the goal (goal_<axis>_m)
  // and the counts of faults and mode commands.
  dds::ComponentHealth health() const;

 private:
  void switch_task(const Task& task, const char* how);
  // "" when accepted.
  std::string set_goal(const msg::TaskCommand& m);

  const robots::RobotDescription& robot_;
  MpcLimits limits_;
  Log log_;
  Adaptation adaptation_;
  Watchdog watchdog_;
  msg::MpcSettings settings_msg_;
  bool task_started_ = false;  // task time 0 is set
  std::uint64_t task_start_ns_ = 0;
  bool has_state_ = false;
  std::uint64_t mode_commands_ = 0;
  std::vector<std::string> goal_counters_;  // "goal_x_m": one per task axis
  std::unique_ptr<robots::RobotDescription> estimated_;  // the last estimate applied; null: none
  std::uint64_t model_version_ = 0;
  std::vector<double> shifted_, goal_file_, goal_estimated_;  // tilt_from_equilibrium's workspace
};

}  // namespace amc::supervisor
