// amc-monitor status: a live dashboard of the running system (Dashboard),
// redrawn in place on a terminal, one block per refresh otherwise.
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "amc/common/shutdown.hpp"
#include "amc/dds/convert.hpp"
#include "amc/monitor/command_support.hpp"
#include "amc/monitor/commands.hpp"
#include "amc/monitor/dashboard.hpp"
#include "amc/monitor/json.hpp"
#include "amc/process/node.hpp"
#include "amc/process/realtime.hpp"

namespace amc::monitor {

int status_command(int argc, const char* const* argv) {
  process::CommandLine cl("amc-monitor status",
                          "A live view of the running system, refreshed twice a second: every component seen on\n"
                          "status/component (pid, health, heartbeat age, detail), the RT loop's mode and the fallbacks\n"
                          "(changes from MPC to LQR), the MPC's rate, median solve time and horizon, the RT loop's\n"
                          "period error and overruns, and with the MPC on another host the schedule link (arrivals,\n"
                          "slack, latency, losses). On a terminal it redraws in place; otherwise one block per refresh.");
  add_system_option(cl);
  cl.option("--duration", "S", "stop after S seconds; 0: at SIGINT/SIGTERM", "0").numeric(0);
  cl.parse(argc, argv);
  const auto system = load_system(cl);
  if (!system) return process::exit_usage;
  const double duration_s = cl.number("--duration");
  dds::Participant participant(process::dds_settings(*system, cl), "amc-monitor");
  std::mutex mutex;
  Dashboard board;
  std::vector<std::unique_ptr<Tap>> taps;
  taps.push_back(find_topic("status/component", "")->make_tap(participant, {}, [&](const TapSample& s) {
    const auto& m = *static_cast<const msg::ComponentStatus*>(s.message);
    std::lock_guard lock(mutex);
    board.on_component(s.recv_ns, m.name().c_str(), m.pid(), enum_name(m.health()), m.detail().c_str(),
                       m.heartbeat());
  }));
  taps.push_back(find_topic("applied_input", "")->make_tap(participant, {}, [&](const TapSample& s) {
    const auto& m = *static_cast<const msg::AppliedInput*>(s.message);
    std::lock_guard lock(mutex);
    board.on_applied_input(s.recv_ns, dds::from_message(m.mode()));
  }));
  taps.push_back(find_topic("mpc/status", "")->make_tap(participant, {}, [&](const TapSample& s) {
    const auto& m = *static_cast<const msg::MpcStatus*>(s.message);
    std::lock_guard lock(mutex);
    board.on_mpc_status(s.recv_ns, m.solve_seq(), m.solve_time_ms(), m.horizon_s(), m.success());
  }));
  taps.push_back(find_topic("rt_loop/status", "")->make_tap(participant, {}, [&](const TapSample& s) {
    const auto& m = *static_cast<const msg::RtLoopStatus*>(s.message);
    std::lock_guard lock(mutex);
    board.on_rt_status(s.recv_ns, m.rate_hz(), m.ticks(), m.overruns(), m.period_error_us_p50(),
                       m.period_error_us_p99(), m.period_error_us_max(), m.fallbacks());
  }));
  taps.push_back(find_topic("rt_loop/schedule_link", "")->make_tap(participant, {}, [&](const TapSample& s) {
    std::lock_guard lock(mutex);
    board.on_schedule_link(s.recv_ns, *static_cast<const msg::ScheduleLinkStatus*>(s.message));
  }));
  const bool tty = ::isatty(STDOUT_FILENO) == 1;
  const std::uint64_t begin = process::now_ns();
  const std::uint64_t end = end_after(duration_s);
  std::uint64_t next = begin + 500'000'000ull;
  while (!ShutdownSignal::wait_for(std::chrono::milliseconds(10)) && !past(end)) {
    const std::uint64_t now = process::now_ns();
    if (now < next) continue;
    next += 500'000'000ull;
    std::string text;
    {
      std::lock_guard lock(mutex);
      text = board.render(now);
    }
    char head[160];
    std::snprintf(head, sizeof head, "amc-monitor status  robot %s  domain %d  t=%.1f s\n", system->robot.c_str(),
                  system->dds.domain_id, static_cast<double>(now - begin) * 1e-9);
    if (tty) std::printf("\033[H\033[2J%s%s", head, text.c_str());
    else std::printf("%s%s\n", head, text.c_str());
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace amc::monitor
