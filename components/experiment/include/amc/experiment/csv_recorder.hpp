// Writes a run into a folder of CSV files (first column: ns since the
// scenario's start, exact), for plots (tools/plot_experiment.py) and tests.
// state.csv, applied_input.csv and mpc_settings.csv have the columns of
// `amc-monitor summary --csv`, so one plotting script reads both.
//
//   state.csv            every RT tick: the plant's true state, ball position, tilt
//   applied_input.csv    every RT tick: mode (0 MPC, 1 LQR, 2 hold), schedule, torques, why not MPC
//   mpc_settings.csv     every new version of the adaptation layer's settings (horizon, goal)
//   mpc_status.csv       every solve: times (s), success, iterations, cost, horizon, delay, prediction error;
//                        solve_ms is the computation time charged (the wall time only with --delay measured:
//                        nothing machine-dependent goes into the files of a fixed-delay run)
//   gains.csv            every solve: the schedule's first gain G_0 (u = G [1; x]), row by row
//   predicted_paths.csv  every path_every-th solve: its nominal trajectory (ball, tilt) over the horizon
//   pushes.csv           the pushes (kind 0 body_rate, 1 force, 2 place)
//   mode_requests.csv    the watchdog's mode requests
#pragma once

#include <filesystem>
#include <memory>

#include "amc/experiment/runner.hpp"
#include "amc/monitor/csv_table.hpp"

namespace amc::experiment {

class CsvRecorder : public RunObserver {
 public:
  // Creates dir if needed; throws std::runtime_error when a file cannot be written.
  CsvRecorder(const std::filesystem::path& dir, const Model& model, int path_every);

  void on_tick(std::uint64_t t_ns, const Model::State& x, const TickRecord& r) override;
  void on_push(std::uint64_t t_ns, const sim::PushEvent& p) override;
  void on_settings(std::uint64_t t_ns, const supervisor::MpcSettingsValues& v, double wanted_horizon_s) override;
  void on_solve(const SolveRecord& s, const mpc::MpcSolver& solver) override;
  void on_mode_request(std::uint64_t t_ns, supervisor::RequestedMode mode, const std::string& reason) override;

  // Flushes everything; throws std::runtime_error naming a file that could not be written.
  void close();

 private:
  Model model_;  // for the ball position of a state
  int path_every_;
  monitor::CsvTable state_, input_, settings_, status_, gains_, paths_, pushes_, modes_;
};

}  // namespace amc::experiment
