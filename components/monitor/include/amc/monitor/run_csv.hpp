// The CSV files of a run, one schema for every robot and for both the
// monitor (amc-monitor summary --csv DIR: the running system's messages) and
// the experiments (amc-experiment: the same messages from the nodes on a
// simulated clock), so one plotting script reads both. Times are the
// messages' stamps minus origin_ns (0 for the monitor: CLOCK_MONOTONIC; the
// scenario's start for an experiment). Columns, for a robot with task axes
// (x, y), states s_1..s_n and inputs u_1..u_m (its names):
//
//   state.csv           stamp_ns, x_m, y_m, tilt_rad, s_1 .. s_n         (the true state)
//   applied_input.csv   stamp_ns, mode (0 MPC, 1 LQR, 2 HOLD), schedule_seq, saturated, u_1 .. u_m,
//                       fallback (control::Fallback's order, 0 none), schedule_age_s (-1: none)
//   mpc_settings.csv    received_ns, version, horizon_s, goal_x_m, goal_y_m, iterations, wanted_horizon_s
//                       (nan when the writer does not know it), terminal_cost_to_go, state_age_s (the age
//                       at received_ns of the state the settings were made from)
//   mpc_status.csv      stamp_ns, solve_seq, settings_version, success, solve_ms, iterations, budget_cut (1: the
//                       time budget ended the solve), cost, horizon_s,
//                       steps, measured_age_s, predicted_delay_s, measured_s, start_s, prediction_for_seq,
//                       prediction_error, prediction_error_without (-1: none)
//   model_estimates.csv stamp_ns, version, p_1, p_1_std .. p_k, p_k_std, transitions, residual_rms,
//                       residual_rms_nominal   (the estimator's ModelEstimate; the parameters p_i by the
//                       names of the first message, SI units; made at the first one)
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <amc/msg/estimator.h>
#include <amc/msg/mpc.h>
#include <amc/msg/robot.h>
#include "amc/monitor/csv_table.hpp"
#include "amc/robots/registry.hpp"

namespace amc::monitor {

class RunCsv {
 public:
  // Creates dir; throws std::runtime_error when a file cannot be written.
  RunCsv(const std::filesystem::path& dir, std::shared_ptr<const robots::RobotDescription> robot,
         std::uint64_t origin_ns = 0);

  // Samples of another dimension than the robot's are not written (false).
  bool state(const msg::State& m);
  bool applied_input(const msg::AppliedInput& m);
  bool settings(std::uint64_t received_ns, const msg::MpcSettings& m, double wanted_horizon_s);
  void status(const msg::MpcStatus& m);
  // The first estimate makes model_estimates.csv, with columns for its
  // parameter names; one with other names, or without a value and a
  // standard deviation per name, is not written (false).
  bool model_estimate(const msg::ModelEstimate& m);

  // Flushes every file; throws std::runtime_error naming one that could not be written.
  void close();

 private:
  std::shared_ptr<const robots::RobotDescription> robot_;
  std::uint64_t origin_ns_;
  std::filesystem::path dir_;
  CsvTable state_, input_, settings_, status_;
  std::unique_ptr<CsvTable> estimates_;  // at the first estimate
  std::vector<std::string> estimate_names_;
  std::vector<double> row_;  // reused
};

}  // namespace amc::monitor
