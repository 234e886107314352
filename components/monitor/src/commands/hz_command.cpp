// amc-monitor hz: a topic's arrival rate and period statistics once a
// second, as `ros2 topic hz` prints them (RateStatistics).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <mutex>
#include <optional>

#include "amc/common/log.hpp"
#include "amc/common/shutdown.hpp"
#include "amc/monitor/command_support.hpp"
#include "amc/monitor/commands.hpp"
#include "amc/monitor/rate_stats.hpp"
#include "amc/process/node.hpp"
#include "amc/process/realtime.hpp"

namespace amc::monitor {

int hz_command(int argc, const char* const* argv) {
  process::CommandLine cl("amc-monitor hz",
                          "Prints once a second the rate at which TOPIC's samples of the configured robot arrive, and\n"
                          "the period's min, max, mean and standard deviation over the last --window periods.");
  cl.positional("TOPIC", "the topic below the prefix (state) or in full (amc/state)");
  add_system_option(cl);
  cl.option("--window", "N", "periods the statistics are over", "10000")
      .numeric(1)
      .option("--duration", "S", "stop after S seconds; 0: at SIGINT/SIGTERM", "0")
      .numeric(0);
  cl.parse(argc, argv);
  const auto system = load_system(cl);
  if (!system) return process::exit_usage;
  std::optional<RateStatistics> stats;
  try {
    stats.emplace(static_cast<std::size_t>(cl.number("--window")));
  } catch (const std::exception& e) {
    log::error(e.what());
    return process::exit_usage;
  }
  const double duration_s = cl.number("--duration");
  const TopicEntry* topic = topic_or_complain(cl.get("TOPIC"), *system);
  if (topic == nullptr) return process::exit_usage;

  dds::Participant participant(process::dds_settings(*system, cl), "amc-monitor");
  std::mutex mutex;
  auto tap = topic->make_tap(participant, {}, [&](const TapSample& s) {
    std::lock_guard lock(mutex);
    stats->add(s.recv_ns);
  });
  const std::string full = participant.topic_name(topic->name);
  std::printf("subscribed to [%s]\n", full.c_str());
  std::fflush(stdout);
  const std::uint64_t end = end_after(duration_s);
  std::uint64_t next = process::now_ns() + 1'000'000'000ull;
  std::uint64_t seen = 0;
  while (!ShutdownSignal::wait_for(std::chrono::milliseconds(10)) && !past(end)) {
    if (process::now_ns() < next) continue;
    next += 1'000'000'000ull;
    std::lock_guard lock(mutex);
    if (stats->arrivals() == seen) std::printf("no new messages\n");
    else if (const auto r = stats->report()) std::printf("%s\n", r->line().c_str());
    seen = stats->arrivals();
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace amc::monitor
