// amc-monitor echo: a topic's samples as they arrive, as indented JSON or
// one JSON object per line (the JSON writers of json.hpp, through the tap).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <mutex>

#include "amc/common/shutdown.hpp"
#include "amc/monitor/command_support.hpp"
#include "amc/monitor/commands.hpp"
#include "amc/process/node.hpp"

namespace amc::monitor {

int echo_command(int argc, const char* const* argv) {
  process::CommandLine cl("amc-monitor echo",
                          "Prints every sample of TOPIC (the configured robot's) as it arrives: indented JSON with a\n"
                          "separator line, or with --json one JSON object per line (every field, the header nested,\n"
                          "enums by their IDL names, non-finite numbers as null).");
  cl.positional("TOPIC", "the topic below the prefix (state) or in full (amc/state)");
  add_system_option(cl);
  cl.flag("--json", "one JSON object per line")
      .option("--count", "N", "stop after N samples; 0: at SIGINT/SIGTERM", "0")
      .numeric(0);
  cl.parse(argc, argv);
  const auto system = load_system(cl);
  if (!system) return process::exit_usage;
  const auto count = static_cast<std::uint64_t>(cl.number("--count"));
  const TopicEntry* topic = topic_or_complain(cl.get("TOPIC"), *system);
  if (topic == nullptr) return process::exit_usage;
  const bool one_line = cl.given("--json");

  dds::Participant participant(process::dds_settings(*system, cl), "amc-monitor");
  std::mutex mutex;
  std::uint64_t printed = 0;
  TapOptions options;
  options.json = true;
  options.json_indented = !one_line;
  auto tap = topic->make_tap(participant, options, [&](const TapSample& s) {
    std::lock_guard lock(mutex);
    if (count != 0 && printed >= count) return;
    std::printf(one_line ? "%s\n" : "%s\n---\n", s.json->c_str());
    std::fflush(stdout);
    if (++printed == count) ShutdownSignal::request();
  });
  while (!ShutdownSignal::wait_for(std::chrono::milliseconds(50))) {
  }
  return 0;
}

}  // namespace amc::monitor
