// One experiment on a simulated clock: the classes the processes run --
// BallbotSimulator (amc-sim), FeedbackLoop with RtController and its LQR
// fallback over a hardware port and a gain-schedule segment (amc-rt-loop),
// MpcSolver with its state prediction (amc-mpc), Adaptation and Watchdog
// (amc-supervisor) -- wired in one thread, time advanced in the simulator's
// steps (1 kHz) instead of read from a clock.
//
// What the processes get from DDS arrives here after fixed latencies: the RT
// loop's state reaches the MPC and the supervisor state_latency_s after the
// tick; settings, schedules and mode requests act from the time they are
// made. The MPC solves when it is free and a state newer than the last one
// it solved is there, as amc-mpc does; a solve started at t publishes its
// schedule (and its status) at t + its computation time: a fixed delay
// (deterministic) or the solve's measured wall time. Meanwhile the RT loop
// applies the schedule before it, and the solve's state prediction assumes
// exactly that (delta = mpc.toml's fixed delay + the last computation time).
// The simulator reads the torque before the tick of the same instant, so a
// command acts from the next simulator step (amc-sim's race, on its worst side).
//
// The gain schedule and the hardware port are real shared-memory segments
// (unique names per run, removed after it): the hand-over is the one the
// processes use. Nothing else touches the machine.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "amc/experiment/experiment_file.hpp"
#include "amc/model/ballbot.hpp"
#include "amc/model/robot_file.hpp"
#include "amc/monitor/run_summary.hpp"
#include "amc/mpc/mpc_solver.hpp"
#include "amc/optcon/mpc_config.hpp"
#include "amc/rt_loop/feedback_loop.hpp"
#include "amc/rt_loop/rt_loop_config.hpp"
#include "amc/sim/scenario.hpp"
#include "amc/sim/simulator.hpp"
#include "amc/supervisor/adaptation.hpp"
#include "amc/supervisor/supervisor_config.hpp"
#include "amc/supervisor/task.hpp"
#include "amc/supervisor/watchdog.hpp"

namespace amc::experiment {

using Model = model::BallbotModel;
using TickRecord = rt_loop::TickRecord<Model::nx, Model::nu>;

// Everything a run is made of, loaded and checked.
struct RunSetup {
  sim::Scenario scenario;
  supervisor::Task task;
  sim::SimConfig sim;
  rt_loop::RtLoopConfig rt_loop;
  optcon::MpcConfig mpc;
  supervisor::SupervisorConfig supervisor;
  model::BallbotParameters robot;
};

enum class DelayModel { fixed, measured };

struct RunOptions {
  Controller controller = Controller::mpc;
  DelayModel delay = DelayModel::fixed;
  // The MPC's computation time under DelayModel::fixed: a 3 s-horizon solve
  // with its hand-over, rounded up (amc-bench: 1.9 ms; amc-mpc's status
  // counts the publish too).
  double fixed_delay_s = 0.003;
  // From the RT tick to the MPC and the supervisor having the state: half of
  // amc-rt-loop's 2 ms publishing poll, DDS over shared memory on top.
  double state_latency_s = 0.001;
  // Segment names: <segment_prefix>_port and <segment_prefix>_gains.
  std::string segment_prefix = "/amc_experiment";
};

// One MPC solve as the runner saw it (times in ns from the scenario's start).
struct SolveRecord {
  std::uint64_t measured_ns = 0;   // the state's stamp (t_m)
  std::uint64_t began_ns = 0;      // when the solve started
  std::uint64_t published_ns = 0;  // began + computation time: when the schedule reached the RT loop
  std::uint64_t start_ns = 0;      // t_m + delta: the schedule's first step
  std::uint64_t seq = 0;
  bool success = false;
  const char* message = "";
  int iterations = 0;
  double cost = 0;
  double horizon_s = 0;
  int steps = 0;
  std::uint64_t settings_version = 0;
  double delta_s = 0;      // the prediction horizon the solve used
  double compute_s = 0;    // the computation time the runner charged
  double wall_s = 0;       // what the solve took on this machine
  bool has_prediction_error = false;
  std::uint64_t prediction_for_seq = 0;
  double prediction_error = 0, prediction_error_without = 0;
};

// What the runner tells as it goes (times in ns from the scenario's start).
// The solver is passed so an observer can read the nominal trajectory and
// the schedule's gains of the solve just published.
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  // Every RT tick: the plant's true state at the tick and what the tick did.
  virtual void on_tick(std::uint64_t, const Model::State&, const TickRecord&) {}
  virtual void on_push(std::uint64_t, const sim::PushEvent&) {}
  // A new version of the adaptation layer's settings, as published.
  virtual void on_settings(std::uint64_t, const supervisor::MpcSettingsValues&, double /*wanted_horizon_s*/) {}
  virtual void on_solve(const SolveRecord&, const mpc::MpcSolver&) {}
  // The watchdog asked the RT loop for another mode.
  virtual void on_mode_request(std::uint64_t, supervisor::RequestedMode, const std::string& /*reason*/) {}
};

struct RunResult {
  monitor::Summary summary;  // as the demo's (RT period figures: exact in simulated time)
  double simulated_s = 0;
  double wall_s = 0;
  double speed_factor = 0;   // simulated / wall
  bool fell = false;
  double settle_s = -1;      // first time from which the ball stays within 5 cm of the final goal; -1: never
  std::uint64_t settings_refused = 0;
  std::uint64_t mode_requests = 0;
  double compute_s_median = 0;     // the computation time charged per solve
  double solve_wall_s_median = 0;  // what a solve took on this machine
  Eigen::Vector2d final_goal_m = Eigen::Vector2d::Zero();
};

class ExperimentRunner {
 public:
  static constexpr double kSettledWithin_m = 0.05;

  // Throws std::invalid_argument for options out of range.
  ExperimentRunner(const RunSetup& setup, const RunOptions& options);

  // Runs the scenario to its end, or until the robot falls (its tilt beyond
  // sim.toml's fall_tilt_rad): the run ends there. progress, if
  // given, gets the simulated time every 0.1 s of it. Throws
  // std::runtime_error when the segments or the solver cannot be set up.
  RunResult run(RunObserver& observer, const std::function<void(double)>& progress = {});

  const RunSetup& setup() const { return setup_; }
  const RunOptions& options() const { return options_; }

 private:
  RunSetup setup_;
  RunOptions options_;
};

}  // namespace amc::experiment
