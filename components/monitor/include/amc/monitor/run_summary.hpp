// What a run of the system looked like, from what its components publish:
// the simulator's true state (tilt, falls, distance to the goal), the MPC's
// status (rate, solve time, prediction errors), the RT loop's applied inputs
// and tick statistics (fallback time, period error, overruns), and the
// components' heartbeats (restarts). A plain class fed with samples and a
// clock by the shell; the demo prints its status lines and summary.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace amc::monitor {

enum class ControlMode { mpc, lqr, hold, unknown };
const char* to_string(ControlMode m);

struct Summary {
  double duration_s = 0;
  int falls = 0;
  double max_tilt_rad = 0;
  double final_goal_distance_m = -1;  // -1: no state seen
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
  std::uint64_t nonfinite_torques = 0;  // of them, how many carried a NaN or infinite torque

  // One object, the fields above by name in this order; each double rounded
  // to the digits worth reading (seconds to 3 decimals, rad to 5, ...).
  nlohmann::ordered_json json_value() const;
  std::string json() const;  // json_value() indented (dump_indented) with a newline
};

// Tilt: the angle between the body's z axis and the world's, for the
// ballbot's R = Rz(th_z) Ry(th_y) Rx(th_x): cos(tilt) = cos(th_x) cos(th_y).
double ballbot_tilt(double theta_x, double theta_y);

class RunSummary {
 public:
  struct Settings {
    Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();
    double ball_radius_m = 0.125;
    double fall_tilt_rad = 0.8;       // beyond it the robot counts as fallen (and again after it is back below half)
  };
  explicit RunSummary(const Settings& settings);

  // The run's clock starts at the first call of any of these (monotonic ns).
  void on_true_state(std::uint64_t now_ns, const double* x, int nx);
  // solve_seq is the MPC's own count of solves: the rate and the number of
  // solves come from it, so statuses the monitor did not see (the topic keeps
  // only the newest) still count; a smaller seq than before is a restarted MPC.
  void on_mpc_status(std::uint64_t now_ns, std::uint64_t solve_seq, bool success, double solve_ms, double horizon_s,
                     std::uint64_t prediction_for_seq, double prediction_error, double prediction_error_without);
  // u: the torques applied at that tick (nu of them); a non-finite one is counted.
  void on_applied_input(std::uint64_t stamp_ns, ControlMode mode, const double* u = nullptr, int nu = 0);
  void on_rt_status(std::uint64_t now_ns, std::uint64_t ticks, std::uint64_t overruns, double p99_us, double max_us);
  void on_component_status(const std::string& name, std::uint32_t pid);
  // The goal moved (a task's profile, a live goal): distances from now on are to it.
  void set_goal(const Eigen::Vector2d& goal_m) { settings_.goal_m = goal_m; }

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
  bool fallen_ = false;
  // MPC
  // (receive time, solves so far) per status seen; solves_ counts across MPC restarts.
  std::vector<std::pair<std::uint64_t, std::uint64_t>> solve_counts_;
  std::uint64_t solves_ = 0, last_seq_ = 0;
  std::uint64_t solves_by(std::uint64_t t_ns) const;  // solves counted by the newest status at or before t_ns
  std::vector<double> solve_ms_, prediction_error_, prediction_error_without_;
  std::uint64_t failed_ = 0;
  double horizon_s_ = 0;
  // RT loop
  ControlMode mode_ = ControlMode::unknown;
  bool seen_mpc_ = false;
  std::uint64_t last_input_ns_ = 0;
  double fallback_s_ = 0;
  std::uint64_t inputs_ = 0, nonfinite_inputs_ = 0;
  std::uint64_t ticks_ = 0, overruns_ = 0;
  double p99_us_ = 0, max_us_ = 0;
  // heartbeats
  std::map<std::string, std::set<std::uint32_t>> pids_;
};

double median(std::vector<double> v);  // 0 for an empty vector

}  // namespace amc::monitor
