// One experiment on a simulated clock, for any robot: the nodes the
// processes run -- SimNode (amc-sim), RtLoopNode over a hardware port and a
// gain-schedule segment (amc-rt-loop), MpcNode (amc-mpc), SupervisorNode
// (amc-supervisor), and for a robot with estimated parameters EstimatorNode
// (amc-estimator) -- wired in one thread through the messages they
// exchange, time advanced in the simulator's steps (1 kHz) instead of read
// from a clock. Since the processes drive the same nodes, the two cannot drift.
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
// The simulator reads the input before the tick of the same instant, so a
// command acts from the next simulator step (amc-sim's race, on its worst side).
// The estimator gets each state and applied input state_latency_s after the
// tick and fits every update_period_s; a new estimate reaches the RT loop's
// fallback and the MPC (before its next solve) state_latency_s later: the
// fit's own computation time is not charged.
//
// The gain schedule and the hardware port are real shared-memory segments
// (unique names per run, removed after it): the hand-over is the one the
// processes use. Nothing else touches the machine.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "amc/common/control_mode.hpp"
#include "amc/dds/types.hpp"
#include "amc/estimator/estimator_settings.hpp"
#include "amc/estimator/input_corruption.hpp"
#include "amc/experiment/experiment_file.hpp"
#include "amc/monitor/run_summary.hpp"
#include "amc/optcon/mpc_config.hpp"
#include "amc/robots/registry.hpp"
#include "amc/rt_loop/rt_loop_config.hpp"
#include "amc/sim/plant.hpp"
#include "amc/sim/scenario.hpp"
#include "amc/sim/simulator.hpp"
#include "amc/supervisor/supervisor_config.hpp"
#include "amc/supervisor/task.hpp"

namespace amc::experiment {

// Everything a run is made of, loaded and checked.
struct RunSetup {
  std::filesystem::path robot_file;
  std::shared_ptr<const robots::RobotDescription> robot;  // of robot_file
  // The simulated plant's robot file (the same kind); empty: robot_file. The
  // MPC, the RT loop and the supervisor have robot_file's robot.
  std::filesystem::path plant_robot_file;
  // What integrates the plant: the robot's model, or MuJoCo on the MJCF
  // model the plant's robot file names ([mujoco]).
  sim::PlantEngineKind plant_engine = sim::PlantEngineKind::model;
  sim::Scenario scenario;
  supervisor::Task task;
  sim::SimConfig sim;
  rt_loop::RtLoopConfig rt_loop;
  optcon::MpcConfig mpc;
  supervisor::SupervisorConfig supervisor;
  std::filesystem::path estimator_file;    // empty: none (the defaults)
  estimator::EstimatorSettings estimator;  // of estimator_file
};

// The files of an experiment file loaded and checked against each other
// (the MPC's settings and the task for the robot's dimensions, the plant
// for its kind). Throws config::ConfigError or std::invalid_argument.
RunSetup load_run_setup(const ExperimentFile& file, const std::filesystem::path& task_file);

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
  // The estimator runs and hands its estimates to the MPC and the RT loop
  // (for a robot with estimated parameters and the MPC controller; off: the
  // robot file's model throughout).
  bool estimation = true;
  // What corrupts the states the estimator receives (not the RT loop's or
  // the MPC's): estimator::InputCorruption's specs, T from the run's start.
  std::vector<estimator::Corruption> estimator_corruption;
};

// One update of the estimator as the runner saw it (values in the robot's
// parameter order; NaN where there was too little data to fit).
struct EstimateRecord {
  bool proposed = false;       // a new version, handed to the MPC and the RT loop
  std::uint64_t version = 0;   // of this proposal, else of the one in force (0: the robot file's)
  std::vector<std::string_view> names, units;
  std::vector<double> values, std_devs, in_force;
  double holdout_rms = 0, holdout_rms_nominal = 0;  // one-step residual RMS on the held-out data
  int fit_transitions = 0, dropped_samples = 0, outliers = 0;
  std::string reason;          // why proposed or not, and what was dropped
};

// One MPC solve as the runner saw it (times on the simulated clock, ns).
struct SolveRecord {
  std::uint64_t began_ns = 0;      // when the solve started
  std::uint64_t published_ns = 0;  // began + computation time: when the schedule reached the RT loop
  double compute_s = 0;            // the computation time the runner charged
  double wall_s = 0;               // what the solve took on this machine
};

// What the runner tells as it goes: the messages the nodes exchanged, with
// their stamps, and the times t_ns of the events, on the simulated
// CLOCK_MONOTONIC; on_start gives its value at the scenario's start.
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  virtual void on_start(std::uint64_t /*origin_ns*/, const std::shared_ptr<const robots::RobotDescription>&) {}
  // Every RT tick: the plant's true state at the tick and what the tick applied.
  virtual void on_tick(const msg::State& /*true_state*/, const msg::AppliedInput&) {}
  virtual void on_push(std::uint64_t /*t_ns*/, const sim::PushEvent&) {}
  // A new version of the supervisor's settings, as published.
  virtual void on_settings(std::uint64_t /*t_ns*/, const msg::MpcSettings&, double /*wanted_horizon_s*/) {}
  // A finished solve: its status (with its nominal trajectory) and, when it
  // succeeded, its schedule's first gain G_0 (u = G_0 [1; x], nu x (nx + 1), row-major).
  virtual void on_solve(const SolveRecord&, const msg::MpcStatus&, std::span<const double> /*first_gain*/) {}
  // The watchdog asked the RT loop for another mode.
  virtual void on_mode_request(std::uint64_t /*t_ns*/, ControlMode, const std::string& /*reason*/) {}
  // An update of the estimator (every update_period_s while it runs).
  virtual void on_estimate(std::uint64_t /*t_ns*/, const EstimateRecord&) {}
};

// Several observers as one, each told in the order given.
class ObserverList final : public RunObserver {
 public:
  explicit ObserverList(std::vector<RunObserver*> observers) : observers_(std::move(observers)) {}
  void on_start(std::uint64_t origin_ns, const std::shared_ptr<const robots::RobotDescription>& robot) override {
    for (RunObserver* o : observers_) o->on_start(origin_ns, robot);
  }
  void on_tick(const msg::State& true_state, const msg::AppliedInput& input) override {
    for (RunObserver* o : observers_) o->on_tick(true_state, input);
  }
  void on_push(std::uint64_t t_ns, const sim::PushEvent& p) override {
    for (RunObserver* o : observers_) o->on_push(t_ns, p);
  }
  void on_settings(std::uint64_t t_ns, const msg::MpcSettings& m, double wanted_horizon_s) override {
    for (RunObserver* o : observers_) o->on_settings(t_ns, m, wanted_horizon_s);
  }
  void on_solve(const SolveRecord& s, const msg::MpcStatus& status, std::span<const double> first_gain) override {
    for (RunObserver* o : observers_) o->on_solve(s, status, first_gain);
  }
  void on_mode_request(std::uint64_t t_ns, ControlMode mode, const std::string& reason) override {
    for (RunObserver* o : observers_) o->on_mode_request(t_ns, mode, reason);
  }
  void on_estimate(std::uint64_t t_ns, const EstimateRecord& e) override {
    for (RunObserver* o : observers_) o->on_estimate(t_ns, e);
  }

 private:
  std::vector<RunObserver*> observers_;
};

struct RunResult {
  monitor::Summary summary;  // as the demo's (RT period figures: exact in simulated time)
  std::string plant;  // what integrated the plant (Simulator::describe_plant)
  double simulated_s = 0;
  double wall_s = 0;
  double speed_factor = 0;   // simulated / wall
  bool fell = false;
  double settle_s = -1;      // first time from which the robot stays within 5 cm of the final goal; -1: never
  std::uint64_t settings_refused = 0;
  std::uint64_t mode_requests = 0;
  double compute_s_median = 0;     // the computation time charged per solve
  double solve_wall_s_median = 0;  // what a solve took on this machine
  robots::TaskPoint final_goal;
  // The estimator (for a robot with estimated parameters): whether it ran,
  // the plant's true values, the last update and what the MPC and the RT
  // loop applied or refused.
  bool estimation = false;
  std::vector<double> plant_parameters;
  EstimateRecord last_estimate;
  std::uint64_t estimates_applied = 0, estimates_refused = 0;
};

class ExperimentRunner {
 public:
  static constexpr double kSettledWithin_m = 0.05;
  // Simulated CLOCK_MONOTONIC at the scenario's start: stamps of 0 mean
  // "none" to the port and the schedule, so the clock starts well after 0.
  static constexpr std::uint64_t kClockStartNs = 1'000'000'000;

  // Throws std::invalid_argument for options out of range.
  ExperimentRunner(const RunSetup& setup, const RunOptions& options);

  // Runs the scenario to its end, or until the robot falls (its tilt beyond
  // the fall limit once it had been up): the run ends there. progress, if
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
