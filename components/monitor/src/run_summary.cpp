#include "amc/monitor/run_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "amc/common/statistics.hpp"
#include "amc/monitor/json.hpp"

namespace amc::monitor {

namespace {
const char* mode_text(const std::optional<ControlMode>& m) { return m ? to_string(*m) : "-"; }
}  // namespace

RunSummary::RunSummary(const Settings& settings) : settings_(settings) {
  if (!settings_.robot) throw std::invalid_argument("RunSummary: no robot description");
  if (settings_.goal.size() == 0) settings_.goal = robots::TaskPoint::Zero(settings_.robot->task_dim());
  if (settings_.goal.size() != settings_.robot->task_dim())
    throw std::invalid_argument("RunSummary: the goal has the wrong dimension for this robot");
  if (settings_.fall_tilt_rad < 0) settings_.fall_tilt_rad = settings_.robot->fall_tilt_rad();
}

void RunSummary::start(std::uint64_t now_ns) {
  if (!start_ns_) start_ns_ = now_ns;
}

void RunSummary::on_true_state(std::uint64_t now_ns, std::span<const double> x) {
  start(now_ns);
  const robots::RobotDescription& robot = *settings_.robot;
  if (x.size() != static_cast<std::size_t>(robot.nx())) return;
  have_state_ = true;
  tilt_ = robot.tilt(x);
  if (tilt_ < 0.5 * settings_.fall_tilt_rad) been_up_ = true;
  // A robot that starts down (a hanging pole) is judged from when it is first up.
  if (been_up_) max_tilt_ = std::max(max_tilt_, tilt_);
  if (been_up_ && !fallen_ && (robot.fallen(x) || !(tilt_ <= settings_.fall_tilt_rad))) {
    fallen_ = true;
    ++falls_;
  } else if (fallen_ && tilt_ < 0.5 * settings_.fall_tilt_rad) {
    fallen_ = false;
  }
  if (tilt_ <= kUprightWithin_rad) {
    if (!upright_since_ns_) upright_since_ns_ = now_ns;
    if (swing_up_s_ < 0 && now_ns - *upright_since_ns_ >= static_cast<std::uint64_t>(kUprightFor_s * 1e9)) {
      swing_up_s_ = static_cast<double>(*upright_since_ns_ - *start_ns_) * 1e-9;
    }
  } else {
    upright_since_ns_.reset();
  }
  goal_distance_ = robots::distance(robot.task_position(x), settings_.goal);
}

void RunSummary::on_mpc_status(std::uint64_t now_ns, std::uint64_t solve_seq, bool success, double solve_ms,
                               double horizon_s, std::uint64_t prediction_for_seq, double prediction_error,
                               double prediction_error_without) {
  // Not start(now_ns): the status is stamped on the MPC's host, whose clock
  // need not be the robot's (two hosts, --clock-offset-s); the run starts
  // with the robot's own samples. The rate below only differences its stamps.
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

void RunSummary::on_applied_input(std::uint64_t stamp_ns, std::optional<ControlMode> mode, std::span<const double> u,
                                  bool saturated) {
  start(stamp_ns);
  ++inputs_;
  if (saturated) ++saturated_inputs_;
  for (const double v : u) {
    if (!std::isfinite(v)) {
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
                  mode_text(mode_), static_cast<double>(recent), horizon_s_, goal_distance_, tilt_);
  } else {
    std::snprintf(buf, sizeof buf, "t=%6.1f s  mode %-4s  MPC %5.1f Hz  horizon %.2f s  (no robot state yet)", t,
                  mode_text(mode_), static_cast<double>(recent), horizon_s_);
  }
  return buf;
}

void RunSummary::on_model_estimate(const msg::ModelEstimate& m) {
  ModelEstimateSummary e;
  e.version = m.version();
  for (const auto& name : m.names()) e.names.emplace_back(name.c_str());
  e.values.assign(m.values().begin(), m.values().end());
  e.std_devs.assign(m.std_devs().begin(), m.std_devs().end());
  model_estimate_ = std::move(e);
}

void RunSummary::on_schedule_link(const msg::ScheduleLinkStatus& m) {
  // A window without schedules has no slack to speak of (the link was cut): its counters still count.
  if (m.arrival_rate_hz() > 0) {
    const bool first = link_rate_.empty();
    link_slack_p01_min_ = first ? m.slack_s_p01() : std::min(link_slack_p01_min_, m.slack_s_p01());
    link_slack_p99_max_ = first ? m.slack_s_p99() : std::max(link_slack_p99_max_, m.slack_s_p99());
    link_latency_p99_max_ = first ? m.latency_s_p99() : std::max(link_latency_p99_max_, m.latency_s_p99());
    link_slack_p50_.push_back(m.slack_s_p50());
    link_latency_p50_.push_back(m.latency_s_p50());
    link_transit_p50_.push_back(m.transit_s_p50());
  }
  link_rate_.push_back(m.arrival_rate_hz());
  link_last_ = m;
}

Summary RunSummary::summary(std::uint64_t now_ns) const {
  Summary s;
  s.duration_s = start_ns_ && now_ns > *start_ns_ ? static_cast<double>(now_ns - *start_ns_) * 1e-9 : 0.0;
  s.falls = falls_;
  s.max_tilt_rad = max_tilt_;
  s.swing_up_s = swing_up_s_;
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
    s.mpc_rate_hz_median = median_in_place(per_second);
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
  s.saturated_inputs = saturated_inputs_;
  s.nonfinite_torques = nonfinite_inputs_;
  s.model_estimate = model_estimate_;
  if (link_last_) {
    ScheduleLinkSummary l;
    l.reports = link_rate_.size();
    l.received = link_last_->received();
    l.applied = link_last_->applied();
    l.lost = link_last_->lost();
    l.out_of_order = link_last_->out_of_order();
    l.stale = link_last_->stale();
    l.refused = link_last_->refused();
    l.arrival_rate_hz_median = median(link_rate_);
    l.slack_s_p01_min = link_slack_p01_min_;
    l.slack_s_p50_median = median(link_slack_p50_);
    l.slack_s_p99_max = link_slack_p99_max_;
    l.latency_s_p50_median = median(link_latency_p50_);
    l.latency_s_p99_max = link_latency_p99_max_;
    l.transit_s_p50_median = median(link_transit_p50_);
    s.schedule_link = l;
  }
  return s;
}

Json Summary::json_value() const {
  Json j = {{"duration_s", rounded(duration_s, "%.3f")},
            {"falls", falls},
            {"max_tilt_rad", rounded(max_tilt_rad, "%.5f")},
            {"swing_up_s", rounded(swing_up_s, "%.3f")},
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
            {"saturated_inputs", saturated_inputs},
            {"nonfinite_torques", nonfinite_torques}};
  if (model_estimate) {
    Json values = Json::array(), std_devs = Json::array();
    for (const double v : model_estimate->values) values.push_back(rounded(v, "%.6g"));
    for (const double v : model_estimate->std_devs) std_devs.push_back(rounded(v, "%.3g"));
    j["model_estimate"] = {{"version", model_estimate->version},
                           {"names", model_estimate->names},
                           {"values", std::move(values)},
                           {"std_devs", std::move(std_devs)}};
  }
  if (schedule_link) {
    const ScheduleLinkSummary& l = *schedule_link;
    j["schedule_link"] = {{"reports", l.reports},
                          {"received", l.received},
                          {"applied", l.applied},
                          {"lost", l.lost},
                          {"out_of_order", l.out_of_order},
                          {"stale", l.stale},
                          {"refused", l.refused},
                          {"arrival_rate_hz_median", rounded(l.arrival_rate_hz_median, "%.1f")},
                          {"slack_s_p01_min", rounded(l.slack_s_p01_min, "%.6f")},
                          {"slack_s_p50_median", rounded(l.slack_s_p50_median, "%.6f")},
                          {"slack_s_p99_max", rounded(l.slack_s_p99_max, "%.6f")},
                          {"latency_s_p50_median", rounded(l.latency_s_p50_median, "%.6f")},
                          {"latency_s_p99_max", rounded(l.latency_s_p99_max, "%.6f")},
                          {"transit_s_p50_median", rounded(l.transit_s_p50_median, "%.6f")}};
  }
  return j;
}

std::string Summary::line() const {
  char buf[768];
  std::snprintf(
      buf, sizeof buf,
      "summary: %.1f s, %d falls, max tilt %.3f rad, %s, final distance to goal %.3f m; MPC %.0f Hz median, solve "
      "%.2f ms median, %llu solves (%llu failed); RT period error p99 %.0f us, max %.0f us, %llu overruns in %llu "
      "ticks; %.2f s not under the MPC; prediction error median %.4g (without prediction %.4g); %d restarts",
      duration_s, falls, max_tilt_rad,
      swing_up_s >= 0 ? ("up (within 0.1 rad for 1 s) from " + std::to_string(swing_up_s).substr(0, 5) + " s").c_str()
                      : "never up within 0.1 rad for 1 s",
      final_goal_distance_m, mpc_rate_hz_median, mpc_solve_ms_median, static_cast<unsigned long long>(mpc_solves),
      static_cast<unsigned long long>(mpc_failed_solves), rt_period_error_us_p99, rt_period_error_us_max,
      static_cast<unsigned long long>(rt_overruns), static_cast<unsigned long long>(rt_ticks), fallback_s,
      prediction_error_median, prediction_error_without_median, restarts);
  if (!schedule_link) return buf;
  const ScheduleLinkSummary& l = *schedule_link;
  char link[256];
  std::snprintf(link, sizeof link,
                "; link: %.0f schedules/s median, slack p50 %.2f ms (p01 %.2f, p99 %.2f), latency p50 %.2f ms, "
                "%llu lost, %llu out of order, %llu stale",
                l.arrival_rate_hz_median, l.slack_s_p50_median * 1e3, l.slack_s_p01_min * 1e3, l.slack_s_p99_max * 1e3,
                l.latency_s_p50_median * 1e3, static_cast<unsigned long long>(l.lost),
                static_cast<unsigned long long>(l.out_of_order), static_cast<unsigned long long>(l.stale));
  return std::string(buf) + link;
}

std::string Summary::json() const { return dump_indented(json_value()) + "\n"; }

}  // namespace amc::monitor
