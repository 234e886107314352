#include "amc/monitor/dashboard.hpp"

#include <algorithm>

#include "amc/common/statistics.hpp"
#include <cmath>
#include <cstdio>
#include <vector>

namespace amc::monitor {

namespace {
constexpr std::uint64_t second_ns = 1'000'000'000ull;
constexpr std::uint64_t solve_time_window_ns = 5 * second_ns;
}  // namespace

void Dashboard::on_component(std::uint64_t now_ns, const std::string& name, std::uint32_t pid,
                             const std::string& health, const std::string& detail, std::uint64_t heartbeat) {
  auto [it, inserted] = components_.try_emplace(name);
  Component& c = it->second;
  if (!inserted && c.pid != pid) ++c.restarts;
  c.pid = pid;
  c.health = health;
  c.detail = detail;
  c.heartbeat = heartbeat;
  c.seen_ns = now_ns;
}

void Dashboard::on_applied_input(std::uint64_t now_ns, std::optional<ControlMode> mode) {
  ++inputs_;
  if (mode_ == ControlMode::mpc && mode == ControlMode::lqr) ++fallbacks_;
  if (mode != mode_) mode_since_ns_ = now_ns;
  mode_ = mode;
}

void Dashboard::on_mpc_status(std::uint64_t now_ns, std::uint64_t solve_seq, double solve_ms, double horizon_s,
                              bool success) {
  // A smaller seq than before is a restarted MPC: it counts from 1 again.
  total_solves_ += solve_seq > last_solve_seq_ ? solve_seq - last_solve_seq_ : std::max<std::uint64_t>(solve_seq, 1);
  last_solve_seq_ = solve_seq;
  solves_.emplace_back(now_ns, total_solves_);
  solve_ms_.emplace_back(now_ns, solve_ms);
  while (!solves_.empty() && solves_.front().first + 2 * second_ns < now_ns) solves_.pop_front();
  while (!solve_ms_.empty() && solve_ms_.front().first + solve_time_window_ns < now_ns) solve_ms_.pop_front();
  if (!success) ++failed_solves_;
  horizon_s_ = horizon_s;
  have_mpc_ = true;
}

void Dashboard::on_rt_status(std::uint64_t, double rate_hz, std::uint64_t ticks, std::uint64_t overruns,
                             double p50_us, double p99_us, double max_us, std::uint64_t rt_fallbacks) {
  rt_rate_hz_ = rate_hz;
  ticks_ = ticks;
  overruns_ = overruns;
  p50_us_ = p50_us;
  p99_us_ = p99_us;
  max_us_ = max_us;
  rt_fallbacks_ = rt_fallbacks;
  have_rt_ = true;
}

std::optional<double> Dashboard::mpc_rate_hz(std::uint64_t now_ns) const {
  if (solves_.empty()) return std::nullopt;
  const std::uint64_t since = now_ns > second_ns ? now_ns - second_ns : 0;
  // Solves counted by `since`: the last entry at or before it.
  std::uint64_t before = 0;
  bool found = false;
  for (const auto& [t, n] : solves_) {
    if (t > since) break;
    before = n;
    found = true;
  }
  if (!found) return std::nullopt;  // less than a second of statuses: no rate yet
  std::uint64_t by_now = before;
  for (const auto& [t, n] : solves_) {
    if (t <= now_ns) by_now = n;
  }
  return static_cast<double>(by_now - before);
}

double Dashboard::median_solve_ms(std::uint64_t now_ns) const {
  std::vector<double> v;
  for (const auto& [t, ms] : solve_ms_) {
    if (t + solve_time_window_ns >= now_ns && t <= now_ns) v.push_back(ms);
  }
  return median(v);
}

void Dashboard::on_schedule_link(std::uint64_t now_ns, const msg::ScheduleLinkStatus& m) {
  link_ = m;
  link_seen_ns_ = now_ns;
}

std::string Dashboard::render(std::uint64_t now_ns) const {
  std::string out;
  char buf[512];
  out += "components:\n";
  if (components_.empty()) out += "  (none seen on status/component yet)\n";
  for (const auto& [name, c] : components_) {
    const double age = now_ns > c.seen_ns ? static_cast<double>(now_ns - c.seen_ns) * 1e-9 : 0.0;
    std::string health = c.health.rfind("HEALTH_", 0) == 0 ? c.health.substr(7) : c.health;
    std::snprintf(buf, sizeof buf, "  %-12s pid %-7u %-9s heartbeat %-6llu %5.1f s ago%s%s%s\n", name.c_str(), c.pid,
                  health.c_str(), static_cast<unsigned long long>(c.heartbeat), age,
                  c.restarts > 0 ? ("  restarts " + std::to_string(c.restarts)).c_str() : "",
                  c.detail.empty() ? "" : "  ", c.detail.c_str());
    out += buf;
  }
  const double mode_s = mode_since_ns_ != 0 && now_ns > mode_since_ns_
                            ? static_cast<double>(now_ns - mode_since_ns_) * 1e-9 : 0.0;
  if (inputs_ == 0) {
    out += "mode: - (no applied_input yet)\n";
  } else {
    std::snprintf(buf, sizeof buf, "mode: %s for %.1f s   fallbacks (MPC -> LQR): %d\n", mode_ ? to_string(*mode_) : "-", mode_s,
                  fallbacks_);
    out += buf;
  }
  if (have_mpc_) {
    const auto rate = mpc_rate_hz(now_ns);
    const std::string rate_text = rate ? std::to_string(static_cast<long long>(std::llround(*rate))) : std::string("-");
    std::snprintf(buf, sizeof buf, "MPC: %s Hz   solve %.2f ms median (5 s)   horizon %.2f s   %llu solves, %llu failed\n",
                  rate_text.c_str(), median_solve_ms(now_ns), horizon_s_,
                  static_cast<unsigned long long>(total_solves_), static_cast<unsigned long long>(failed_solves_));
  } else {
    std::snprintf(buf, sizeof buf, "MPC: - (no mpc/status yet)\n");
  }
  out += buf;
  if (have_rt_) {
    std::snprintf(buf, sizeof buf,
                  "RT loop: %.0f Hz   period error p50 %.0f us  p99 %.0f us  max %.0f us   overruns %llu in %llu ticks"
                  "   its fallbacks %llu\n",
                  rt_rate_hz_, p50_us_, p99_us_, max_us_, static_cast<unsigned long long>(overruns_),
                  static_cast<unsigned long long>(ticks_), static_cast<unsigned long long>(rt_fallbacks_));
  } else {
    std::snprintf(buf, sizeof buf, "RT loop: - (no rt_loop/status yet)\n");
  }
  out += buf;
  if (link_) {
    // Only when schedules cross hosts: a single-host system has no link to show.
    const msg::ScheduleLinkStatus& l = *link_;
    const double age = now_ns > link_seen_ns_ ? static_cast<double>(now_ns - link_seen_ns_) * 1e-9 : 0.0;
    std::snprintf(buf, sizeof buf,
                  "schedule link: %.0f schedules/s   slack p50 %.2f ms  p01 %.2f ms  p99 %.2f ms   latency p50 %.2f ms"
                  "  p99 %.2f ms\n"
                  "  %llu received, %llu applied, %llu lost, %llu out of order, %llu stale, %llu refused;"
                  " newest applied %.3f s before the report, reported %.1f s ago\n",
                  l.arrival_rate_hz(), l.slack_s_p50() * 1e3, l.slack_s_p01() * 1e3, l.slack_s_p99() * 1e3,
                  l.latency_s_p50() * 1e3, l.latency_s_p99() * 1e3, static_cast<unsigned long long>(l.received()),
                  static_cast<unsigned long long>(l.applied()), static_cast<unsigned long long>(l.lost()),
                  static_cast<unsigned long long>(l.out_of_order()), static_cast<unsigned long long>(l.stale()),
                  static_cast<unsigned long long>(l.refused()), l.last_applied_age_s(), age);
    out += buf;
  }
  return out;
}

}  // namespace amc::monitor
