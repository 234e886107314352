// Writes a run as an MCAP file (run.mcap beside the CSV files), so that a
// simulated-clock run opens in the viewer a running system is watched with:
// the messages the nodes exchanged as the topics a running system has
// (PREFIX/sim/true_state, applied_input, mpc/settings, mpc/status: CDR with
// their OMG IDL schemas, monitor::McapRecordWriter; mpc/status of every
// status_every-th solve only, as predicted_paths.csv: each carries its
// predicted trajectory, 12 kB for the ballbot's 3 s), and the views of
// amc-monitor serve (PREFIX/view/scene, PREFIX/view/plot: monitor::LiveViews,
// drawn at the plant's true state, the scene at most scene_hz times a
// simulated second). Times are the simulated clock's.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include <amc/msg/mpc.h>
#include <amc/msg/robot.h>
#include "amc/dds/types.hpp"
#include "amc/experiment/runner.hpp"
#include "amc/monitor/live_views.hpp"
#include "amc/monitor/mcap_file.hpp"

namespace amc::experiment {

class McapRecorder : public RunObserver {
 public:
  // The file is made at once (RecordFileError naming it when it cannot be).
  McapRecorder(const std::filesystem::path& file, int status_every, std::string topic_prefix = "amc",
               double scene_hz = 30.0);

  void on_start(std::uint64_t origin_ns, const std::shared_ptr<const robots::RobotDescription>& robot) override;
  void on_tick(const msg::State& true_state, const msg::AppliedInput& input) override;
  void on_settings(std::uint64_t t_ns, const msg::MpcSettings& m, double wanted_horizon_s) override;
  void on_solve(const SolveRecord& s, const msg::MpcStatus& status, std::span<const double> first_gain) override;

  // Writes the summary and closes; RecordFileError if anything did not reach the file.
  void close();

 private:
  template <class T>
  void write(std::uint64_t log_ns, const char* topic, const T& m, dds::CdrSerializer<T>& serializer);

  monitor::McapRecordWriter file_;
  std::string prefix_;
  int status_every_;
  std::uint64_t solves_ = 0;
  std::uint64_t scene_period_ns_;
  std::uint64_t last_scene_ns_ = 0;
  bool scene_yet_ = false;
  std::unique_ptr<monitor::LiveViews> views_;
  dds::CdrSerializer<msg::State> state_cdr_;
  dds::CdrSerializer<msg::AppliedInput> input_cdr_;
  dds::CdrSerializer<msg::MpcSettings> settings_cdr_;
  dds::CdrSerializer<msg::MpcStatus> status_cdr_;
};

}  // namespace amc::experiment
