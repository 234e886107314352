// Writes a run into a folder of CSV files (first column: ns since the
// scenario's start, exact), for plots (tools/plot_experiment.py) and tests.
// state.csv, applied_input.csv, mpc_settings.csv and mpc_status.csv are
// monitor::RunCsv's, the files `amc-monitor summary --csv` writes, so one
// plotting script reads both; the others only an experiment can write:
//
//   gains.csv            every solve: the schedule's first gain G_0 (u = G [1; x]), row by row
//   predicted_paths.csv  every path_every-th solve: its nominal trajectory (task position, tilt)
//   pushes.csv           the pushes (kind 0 body_rate, 1 force, 2 place)
//   mode_requests.csv    the watchdog's mode requests (0 MPC, 1 LQR, 2 HOLD)
//   estimates.csv        every update of the estimator: proposed (1) or not, the version in force,
//                        each parameter's fit, standard deviation and value in force (SI units),
//                        the held-out one-step residual RMS with the fit and with the robot file's model
//
// mpc_status.csv's solve_ms is the computation time charged (the wall time
// only with --delay measured: nothing machine-dependent goes into the files
// of a fixed-delay run).
#pragma once

#include <filesystem>
#include <memory>
#include <optional>

#include "amc/experiment/runner.hpp"
#include "amc/monitor/csv_table.hpp"
#include "amc/monitor/run_csv.hpp"

namespace amc::experiment {

class CsvRecorder : public RunObserver {
 public:
  // The files are made at on_start (the robot's columns); dir is created.
  CsvRecorder(std::filesystem::path dir, int path_every);

  void on_start(std::uint64_t origin_ns, const std::shared_ptr<const robots::RobotDescription>& robot) override;
  void on_tick(const msg::State& true_state, const msg::AppliedInput& input) override;
  void on_push(std::uint64_t t_ns, const sim::PushEvent& p) override;
  void on_settings(std::uint64_t t_ns, const msg::MpcSettings& m, double wanted_horizon_s) override;
  void on_solve(const SolveRecord& s, const msg::MpcStatus& status, std::span<const double> first_gain) override;
  void on_mode_request(std::uint64_t t_ns, ControlMode mode, const std::string& reason) override;
  void on_estimate(std::uint64_t t_ns, const EstimateRecord& e) override;

  // Flushes everything; throws std::runtime_error naming a file that could not be written.
  void close();

 private:
  std::filesystem::path dir_;
  int path_every_;
  std::uint64_t origin_ns_ = 0;
  std::shared_ptr<const robots::RobotDescription> robot_;
  std::unique_ptr<monitor::RunCsv> run_;
  std::unique_ptr<monitor::CsvTable> gains_, paths_, pushes_, modes_, estimates_;  // estimates_: at the first update
  std::vector<double> row_;
};

}  // namespace amc::experiment
