#include "amc/monitor/run_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "amc/monitor/json.hpp"

namespace amc::monitor {

const char* to_string(ControlMode m) {
  switch (m) {
    case ControlMode::mpc: return "MPC";
    case ControlMode::lqr: return "LQR";
    case ControlMode::hold: return "HOLD";
    case ControlMode::unknown: return "-";
  }
  return "?";
}

double ballbot_tilt(double theta_x, double theta_y) {
  const double c = std::clamp(std::cos(theta_x) * std::cos(theta_y), -1.0, 1.0);
  return std::acos(c);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  if (v.size() % 2 == 1) return v[mid];
  const double upper = v[mid];
  const double lower = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

RunSummary::RunSummary(const Settings& settings) : settings_(settings) {}

void RunSummary::start(std::uint64_t now_ns) {
  if (!start_ns_) start_ns_ = now_ns;
}

void RunSummary::on_true_state(std::uint64_t now_ns, const double* x, int nx) {
  start(now_ns);
  if (nx < 10) return;
  have_state_ = true;
  tilt_ = ballbot_tilt(x[0], x[2]);
  max_tilt_ = std::max(max_tilt_, tilt_);
  if (!fallen_ && tilt_ > settings_.fall_tilt_rad) {
    fallen_ = true;
    ++falls_;
  } else if (fallen_ && tilt_ < 0.5 * settings_.fall_tilt_rad) {
    fallen_ = false;
  }
  // Ball centre (r phi_y, -r phi_x).
  const Eigen::Vector2d position(settings_.ball_radius_m * x[8], -settings_.ball_radius_m * x[6]);
  goal_distance_ = (position - settings_.goal_m).norm();
}

void RunSummary::on_mpc_status(std::uint64_t now_ns, std::uint64_t solve_seq, bool success, double solve_ms,
                               double horizon_s, std::uint64_t prediction_for_seq, double prediction_error,
                               double prediction_error_without) {
  start(now_ns);
  // Solves since the last status seen; after a restart the new MPC counts from 1.
  solves_ += solve_seq > last_seq_ ? solve_seq - last_seq_ : std::max<std::uint64_t>(solve_seq, 1);
  last_seq_ = solve_seq;
  solve_counts_.emplace_back(now_ns, solves_);
  solve_ms_.push_back(solve_ms);
  if (!success) ++failed_;
  horizon_s_ = horizon_s;
  if (prediction_for_seq != 0 && std::isfinite(prediction_error) && std::isfinite(prediction_error_without)) {
    prediction_error_.push_back(prediction_error);
    prediction_error_without_.push_back(prediction_error_without);
  }
}

void RunSummary::on_applied_input(std::uint64_t stamp_ns, ControlMode mode, const double* u, int nu) {
  start(stamp_ns);
  ++inputs_;
  for (int i = 0; i < nu; ++i) {
    if (!std::isfinite(u[i])) {
      ++nonfinite_inputs_;
      break;
    }
  }
  // Time not under the MPC counts from the first MPC tick on: the start-up
  // before the first schedule is not a fallback.
  if (seen_mpc_ && mode_ != ControlMode::mpc && last_input_ns_ != 0 && stamp_ns > last_input_ns_) {
    fallback_s_ += static_cast<double>(stamp_ns - last_input_ns_) * 1e-9;
  }
  if (mode == ControlMode::mpc) seen_mpc_ = true;
  mode_ = mode;
  last_input_ns_ = stamp_ns;
}

void RunSummary::on_rt_status(std::uint64_t now_ns, std::uint64_t ticks, std::uint64_t overruns, double p99_us,
                              double max_us) {
  start(now_ns);
  ticks_ = ticks;
  overruns_ = overruns;
  p99_us_ = p99_us;
  max_us_ = max_us;
}

std::uint64_t RunSummary::solves_by(std::uint64_t t_ns) const {
  const auto after = std::upper_bound(solve_counts_.begin(), solve_counts_.end(), t_ns,
                                      [](std::uint64_t t, const auto& c) { return t < c.first; });
  return after == solve_counts_.begin() ? 0 : std::prev(after)->second;
}

void RunSummary::on_component_status(const std::string& name, std::uint32_t pid) { pids_[name].insert(pid); }

std::string RunSummary::status_line(std::uint64_t now_ns) const {
  const double t = start_ns_ && now_ns > *start_ns_ ? static_cast<double>(now_ns - *start_ns_) * 1e-9 : 0.0;
  // Solves within the last second.
  const std::uint64_t since = now_ns > 1'000'000'000ull ? now_ns - 1'000'000'000ull : 0;
  const std::uint64_t recent = solves_by(now_ns) - solves_by(since);
  char buf[200];
  if (have_state_) {
    std::snprintf(buf, sizeof buf, "t=%6.1f s  mode %-4s  MPC %5.1f Hz  horizon %.2f s  goal %.3f m  tilt %.3f rad", t,
                  to_string(mode_), static_cast<double>(recent), horizon_s_, goal_distance_, tilt_);
  } else {
    std::snprintf(buf, sizeof buf, "t=%6.1f s  mode %-4s  MPC %5.1f Hz  horizon %.2f s  (no robot state yet)", t,
                  to_string(mode_), static_cast<double>(recent), horizon_s_);
  }
  return buf;
}

Summary RunSummary::summary(std::uint64_t now_ns) const {
  Summary s;
  s.duration_s = start_ns_ && now_ns > *start_ns_ ? static_cast<double>(now_ns - *start_ns_) * 1e-9 : 0.0;
  s.falls = falls_;
  s.max_tilt_rad = max_tilt_;
  s.final_goal_distance_m = goal_distance_;
  // Solves per whole second, from the first status seen to the last whole second.
  if (!solve_counts_.empty()) {
    std::vector<double> per_second;
    const std::uint64_t first = solve_counts_.front().first;
    const std::uint64_t seconds = (solve_counts_.back().first - first) / 1'000'000'000ull;
    for (std::uint64_t i = 0; i < seconds; ++i) {
      const std::uint64_t a = first + i * 1'000'000'000ull;
      per_second.push_back(static_cast<double>(solves_by(a + 1'000'000'000ull) - solves_by(a)));
    }
    s.mpc_rate_hz_median = median(per_second);
  }
  s.mpc_solve_ms_median = median(solve_ms_);
  s.rt_period_error_us_p99 = p99_us_;
  s.rt_overruns = overruns_;
  s.fallback_s = fallback_s_;
  if (!prediction_error_.empty()) {
    s.prediction_error_median = median(prediction_error_);
    s.prediction_error_without_median = median(prediction_error_without_);
  }
  for (const auto& [name, pids] : pids_) s.restarts += static_cast<int>(pids.size()) - 1;
  s.mpc_solves = solves_;
  s.mpc_failed_solves = failed_;
  s.rt_period_error_us_max = max_us_;
  s.rt_ticks = ticks_;
  s.applied_inputs = inputs_;
  s.nonfinite_torques = nonfinite_inputs_;
  return s;
}

Json Summary::json_value() const {
  return {{"duration_s", rounded(duration_s, "%.3f")},
          {"falls", falls},
          {"max_tilt_rad", rounded(max_tilt_rad, "%.5f")},
          {"final_goal_distance_m", rounded(final_goal_distance_m, "%.5f")},
          {"mpc_rate_hz_median", rounded(mpc_rate_hz_median, "%.1f")},
          {"mpc_solve_ms_median", rounded(mpc_solve_ms_median, "%.4f")},
          {"rt_period_error_us_p99", rounded(rt_period_error_us_p99, "%.1f")},
          {"rt_overruns", rt_overruns},
          {"fallback_s", rounded(fallback_s, "%.3f")},
          {"prediction_error_median", rounded(prediction_error_median, "%.6g")},
          {"prediction_error_without_median", rounded(prediction_error_without_median, "%.6g")},
          {"restarts", restarts},
          {"mpc_solves", mpc_solves},
          {"mpc_failed_solves", mpc_failed_solves},
          {"rt_period_error_us_max", rounded(rt_period_error_us_max, "%.1f")},
          {"rt_ticks", rt_ticks},
          {"applied_inputs", applied_inputs},
          {"nonfinite_torques", nonfinite_torques}};
}

std::string Summary::json() const { return dump_indented(json_value()) + "\n"; }

}  // namespace amc::monitor
