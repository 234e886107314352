// amc-bench-wakeup: how late this machine wakes a periodic real-time thread.
//
// The RT loop's tick with nothing in it: sleep to an absolute deadline
// (clock_nanosleep, CLOCK_MONOTONIC), note how late the wake-up came, next
// deadline one period on (after a lateness of a whole period or more, one
// period from now: an overrun, counted as amc-rt-loop counts it). Run it
// beside the demo's figures to tell the RT loop's own delays from the
// machine's: on a VM the host may stall a vCPU for milliseconds whatever
// runs on it.
#include <cstdint>
#include <cstdio>
#include <vector>

#include "amc/process/command_line.hpp"
#include "amc/process/realtime.hpp"
#include "amc/rt_loop/period_statistics.hpp"

int main(int argc, char** argv) {
  using namespace amc;
  process::CommandLine cl("amc-bench-wakeup",
                          "Wake-up latency of a periodic thread on absolute deadlines, as amc-rt-loop ticks\n"
                          "(SCHED_FIFO and mlockall where permitted); prints a table.");
  cl.option("--rate", "HZ", "ticks per second", "200")
      .numeric(1, 10000)
      .option("--seconds", "S", "how long to measure", "30")
      .numeric(0.001, 3600)
      .option("--priority", "P", "SCHED_FIFO priority; 0 keeps normal scheduling", "80")
      .numeric(0, 99);
  cl.parse(argc, argv);
  const double rate = cl.number("--rate"), seconds = cl.number("--seconds"), priority = cl.number("--priority");

  process::RealtimeRequest request;
  request.fifo_priority = static_cast<int>(priority);
  const process::RealtimeReport rt = process::enter_realtime(request);
  std::printf("%s\n", rt.summary.c_str());

  rt_loop::PeriodStatistics stats(10.0);
  const std::uint64_t period = static_cast<std::uint64_t>(1e9 / rate);
  const std::uint64_t ticks = static_cast<std::uint64_t>(seconds * rate);
  std::vector<std::pair<double, double>> stalls;  // (time s, lateness us) of wake-ups 1 ms or more late
  stalls.reserve(1024);
  const std::uint64_t begin = process::now_ns();
  std::uint64_t deadline = begin + period;
  for (std::uint64_t i = 0; i < ticks; ++i) {
    process::sleep_until(deadline);
    const std::uint64_t now = process::now_ns();
    const std::int64_t late = static_cast<std::int64_t>(now - deadline);
    const bool overrun = late >= static_cast<std::int64_t>(period);
    stats.record(late, overrun);
    if (late >= 1'000'000 && stalls.size() < stalls.capacity()) {
      stalls.emplace_back(static_cast<double>(now - begin) * 1e-9, static_cast<double>(late) * 1e-3);
    }
    deadline = overrun ? now + period : deadline + period;
  }

  std::printf("\n%-8s %-8s %-10s %-10s %-10s %-10s %-10s %s\n", "rate Hz", "ticks", "p50 us", "p99 us", "p99.9 us",
              "max us", "overruns", ">= 1 ms late");
  std::printf("%-8.0f %-8llu %-10.0f %-10.0f %-10.0f %-10.0f %-10llu %zu\n", rate,
              static_cast<unsigned long long>(stats.ticks()), stats.quantile_us(0.5), stats.quantile_us(0.99),
              stats.quantile_us(0.999), stats.max_us(), static_cast<unsigned long long>(stats.overruns()),
              stalls.size());
  if (!stalls.empty()) {
    std::printf("\nwake-ups 1 ms or more late (s: us):");
    for (std::size_t i = 0; i < stalls.size() && i < 20; ++i) std::printf(" %.2f: %.0f", stalls[i].first, stalls[i].second);
    std::printf(stalls.size() > 20 ? " ...\n" : "\n");
  }
  return 0;
}
