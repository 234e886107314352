// What a run of the system looked like, from what its components publish,
// for any robot (its robots::RobotDescription): the simulator's true state
// (tilt, falls, swing-up, distance to the goal in task space), the MPC's
// status (rate, solve time, prediction errors), the RT loop's applied inputs
// and tick statistics (fallback time, period error, overruns), and the
// components' heartbeats (restarts), and the estimator's last ModelEstimate.
// A plain class fed with samples and a clock by the shell; the demo prints
// its status lines and summary.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <amc/msg/estimator.h>
#include <amc/msg/status.h>
#include "amc/common/control_mode.hpp"
#include "amc/robots/registry.hpp"

namespace amc::monitor {

// A ModelEstimate as the summary keeps it: the parameters in the estimator's order, SI units.
struct ModelEstimateSummary {
  std::uint64_t version = 0;
  std::vector<std::string> names;
  std::vector<double> values, std_devs;
};

// The robot side's reports of a schedule link (two hosts): its counters at
// the last report, and its windows' figures over the run.
struct ScheduleLinkSummary {
  std::uint64_t reports = 0;
  std::uint64_t received = 0, applied = 0, lost = 0, out_of_order = 0, stale = 0, refused = 0;
  double arrival_rate_hz_median = 0;  // of the windows
  double slack_s_p01_min = 0;         // the worst window's 1st percentile (negative: applied after its start)
  double slack_s_p50_median = 0;
  double slack_s_p99_max = 0;
  double latency_s_p50_median = 0;
  double latency_s_p99_max = 0;
  double transit_s_p50_median = 0;
};

struct Summary {
  double duration_s = 0;
  int falls = 0;
  double max_tilt_rad = 0;            // the robot's tilt from upright (its tilt_name), after it was first up
  double swing_up_s = -1;             // first time from which the tilt stays within 0.1 rad for 1 s; -1: never
  double final_goal_distance_m = -1;  // in task space; -1: no state seen
  double mpc_rate_hz_median = 0;
  double mpc_solve_ms_median = 0;
  double rt_period_error_us_p99 = 0;
  std::uint64_t rt_overruns = 0;
  double fallback_s = 0;
  double prediction_error_median = -1;          // -1: none reported
  double prediction_error_without_median = -1;
  int restarts = 0;
  // Beyond the required fields.
  std::uint64_t mpc_solves = 0;
  std::uint64_t mpc_failed_solves = 0;
  double rt_period_error_us_max = 0;
  std::uint64_t rt_ticks = 0;
  std::uint64_t applied_inputs = 0;     // AppliedInput samples seen
  std::uint64_t saturated_inputs = 0;   // of them, how many the RT loop clipped to the actuators' limits
  std::uint64_t nonfinite_torques = 0;  // of them, how many carried a NaN or infinite torque
  // The last estimate the estimator published; none without an estimator or before its first.
  std::optional<ModelEstimateSummary> model_estimate;
  // Only when schedules crossed a link (an RT loop on another host reported it).
  std::optional<ScheduleLinkSummary> schedule_link;

  // One object, the fields above by name in this order (model_estimate only
  // when there is one: version, names, values, std_devs); each double rounded
  // to the digits worth reading (seconds to 3 decimals, rad to 5, ...).
  nlohmann::ordered_json json_value() const;
  std::string json() const;  // json_value() indented (dump_indented) with a newline
  // "summary: 60.0 s, 0 falls, max tilt 0.271 rad, ...": the line the demo ends with.
  std::string line() const;
};

class RunSummary {
 public:
  static constexpr double kUprightWithin_rad = 0.1, kUprightFor_s = 1.0;  // swing_up_s

  struct Settings {
    std::shared_ptr<const robots::RobotDescription> robot;  // required
    robots::TaskPoint goal;            // empty: the task space's origin
    double fall_tilt_rad = -1;         // beyond it the robot counts as fallen, once it has been up (below
                                       // half of it), and again after it is back below half; < 0: the robot's
  };
  // Throws std::invalid_argument without a robot, or for a goal of the wrong dimension.
  explicit RunSummary(const Settings& settings);

  // The run's clock starts at the first call of any of these (monotonic ns).
  // A state of another dimension than the robot's is ignored.
  void on_true_state(std::uint64_t now_ns, std::span<const double> x);
  // solve_seq is the MPC's own count of solves: the rate and the number of
  // solves come from it, so statuses the monitor did not see (the topic keeps
  // only the newest) still count; a smaller seq than before is a restarted MPC.
  void on_mpc_status(std::uint64_t now_ns, std::uint64_t solve_seq, bool success, double solve_ms, double horizon_s,
                     std::uint64_t prediction_for_seq, double prediction_error, double prediction_error_without);
  // u: the inputs applied at that tick; a non-finite one is counted. No mode: one this build does not know.
  // saturated: the RT loop clipped the law's input to the actuators' limits.
  void on_applied_input(std::uint64_t stamp_ns, std::optional<ControlMode> mode, std::span<const double> u = {},
                        bool saturated = false);
  void on_rt_status(std::uint64_t now_ns, std::uint64_t ticks, std::uint64_t overruns, double p99_us, double max_us);
  void on_component_status(const std::string& name, std::uint32_t pid);
  // The estimator's newest estimate; does not start the run's clock (a
  // transient-local estimate can arrive before anything else).
  void on_model_estimate(const msg::ModelEstimate& m);
  void on_schedule_link(const msg::ScheduleLinkStatus& m);
  // The goal moved (a task's profile, a live goal): distances from now on are to it.
  void set_goal(const robots::TaskPoint& goal) { settings_.goal = goal; }

  // One line for the terminal: time, mode, MPC rate over the last second,
  // horizon, distance to goal, tilt.
  std::string status_line(std::uint64_t now_ns) const;
  Summary summary(std::uint64_t now_ns) const;

 private:
  void start(std::uint64_t now_ns);

  Settings settings_;
  std::optional<std::uint64_t> start_ns_;
  // true state
  bool have_state_ = false;
  double tilt_ = 0, max_tilt_ = 0, goal_distance_ = -1;
  int falls_ = 0;
  bool fallen_ = false, been_up_ = false;
  std::optional<std::uint64_t> upright_since_ns_;  // the tilt has been within kUprightWithin_rad since
  double swing_up_s_ = -1;
  // MPC
  // (receive time, solves so far) per status seen; solves_ counts across MPC restarts.
  std::vector<std::pair<std::uint64_t, std::uint64_t>> solve_counts_;
  std::uint64_t solves_ = 0, last_seq_ = 0;
  std::uint64_t solves_by(std::uint64_t t_ns) const;  // solves counted by the newest status at or before t_ns
  std::vector<double> solve_ms_, prediction_error_, prediction_error_without_;
  std::uint64_t failed_ = 0;
  double horizon_s_ = 0;
  // RT loop
  std::optional<ControlMode> mode_;
  bool seen_mpc_ = false;
  std::uint64_t last_input_ns_ = 0;
  double fallback_s_ = 0;
  std::uint64_t inputs_ = 0, nonfinite_inputs_ = 0, saturated_inputs_ = 0;
  std::uint64_t ticks_ = 0, overruns_ = 0;
  double p99_us_ = 0, max_us_ = 0;
  // heartbeats
  std::map<std::string, std::set<std::uint32_t>> pids_;
  // estimator
  std::optional<ModelEstimateSummary> model_estimate_;
  std::optional<msg::ScheduleLinkStatus> link_last_;
  std::vector<double> link_rate_, link_slack_p50_, link_latency_p50_, link_transit_p50_;
  double link_slack_p01_min_ = 0, link_slack_p99_max_ = 0, link_latency_p99_max_ = 0;
};

}  // namespace amc::monitor
