// The figures of `amc-monitor status`, a live view of a running system: the
// components seen on status/component (name, pid, health, detail, heartbeat
// age), the RT loop's mode (applied_input), the MPC's rate, median solve time
// and horizon (mpc/status), the RT loop's period error and overruns
// (rt_loop/status), the schedule link when the MPC is on another host
// (rt_loop/schedule_link: arrivals, slack, latency, losses), and the
// fallbacks: changes of the applied mode from MPC to LQR. A plain class fed
// with samples and their receive times (ns).
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <utility>

#include "amc/monitor/run_summary.hpp"

namespace amc::monitor {

class Dashboard {
 public:
  void on_component(std::uint64_t now_ns, const std::string& name, std::uint32_t pid, const std::string& health,
                    const std::string& detail, std::uint64_t heartbeat);
  // No mode: one this build does not know.
  void on_applied_input(std::uint64_t now_ns, std::optional<ControlMode> mode);
  void on_mpc_status(std::uint64_t now_ns, std::uint64_t solve_seq, double solve_ms, double horizon_s, bool success);
  void on_rt_status(std::uint64_t now_ns, double rate_hz, std::uint64_t ticks, std::uint64_t overruns, double p50_us,
                    double p99_us, double max_us, std::uint64_t rt_fallbacks);
  void on_schedule_link(std::uint64_t now_ns, const msg::ScheduleLinkStatus& m);

  // Solves in the last second before now_ns (from the MPC's own solve count,
  // so statuses the keep-last-1 topic replaced still count); empty until
  // statuses span a second.
  std::optional<double> mpc_rate_hz(std::uint64_t now_ns) const;
  // Median solve time of the statuses of the last 5 s; 0 when none.
  double median_solve_ms(std::uint64_t now_ns) const;
  int fallbacks() const { return fallbacks_; }
  std::optional<ControlMode> mode() const { return mode_; }
  // The dashboard as lines of text (no terminal control codes).
  std::string render(std::uint64_t now_ns) const;

 private:
  struct Component {
    std::uint32_t pid = 0;
    std::string health, detail;
    std::uint64_t heartbeat = 0;
    std::uint64_t seen_ns = 0;
    int restarts = 0;  // pid changes seen
  };
  std::map<std::string, Component> components_;
  std::optional<ControlMode> mode_;
  std::uint64_t mode_since_ns_ = 0;
  int fallbacks_ = 0;
  std::uint64_t inputs_ = 0;
  std::deque<std::pair<std::uint64_t, std::uint64_t>> solves_;  // (receive ns, cumulative solves)
  std::deque<std::pair<std::uint64_t, double>> solve_ms_;       // (receive ns, solve ms)
  std::uint64_t last_solve_seq_ = 0;
  std::uint64_t total_solves_ = 0;
  std::uint64_t failed_solves_ = 0;
  double horizon_s_ = 0;
  bool have_mpc_ = false;
  bool have_rt_ = false;
  double rt_rate_hz_ = 0, p50_us_ = 0, p99_us_ = 0, max_us_ = 0;
  std::uint64_t ticks_ = 0, overruns_ = 0, rt_fallbacks_ = 0;
  std::optional<msg::ScheduleLinkStatus> link_;
  std::uint64_t link_seen_ns_ = 0;
};

}  // namespace amc::monitor
