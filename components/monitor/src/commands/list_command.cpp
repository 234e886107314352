// amc-monitor list: listens to DDS discovery, then prints the participants
// and topics it saw (dds::DiscoveryListener into a DiscoveredGraph).
#include <chrono>
#include <cstdint>
#include <cstdio>

#include "amc/common/shutdown.hpp"
#include "amc/monitor/command_support.hpp"
#include "amc/monitor/commands.hpp"
#include "amc/monitor/discovery.hpp"
#include "amc/process/node.hpp"

namespace amc::monitor {

int list_command(int argc, const char* const* argv) {
  process::CommandLine cl("amc-monitor list",
                          "Listens to DDS discovery for --wait seconds, then prints every participant on the domain\n"
                          "(name, GUID prefix) and every topic (writers, readers, type), AMC's and any other vendor's.\n"
                          "The monitor's own participant is left out.");
  add_system_option(cl);
  cl.option("--wait", "S", "how long to listen before printing", "2").numeric(0).flag("--json", "print one JSON object");
  cl.parse(argc, argv);
  const auto system = load_system(cl);
  if (!system) return process::exit_usage;
  const double wait_s = cl.number("--wait");
  DiscoveredGraph discovered;
  dds::DiscoveryListener listener(discovered);
  dds::Participant participant(process::dds_settings(*system, cl), "amc-monitor", &listener);
  discovered.exclude(participant.guid_prefix());
  ShutdownSignal::wait_for(std::chrono::nanoseconds(static_cast<std::int64_t>(wait_s * 1e9)));
  const TopicGraph graph = discovered.snapshot();
  if (cl.given("--json")) std::printf("%s\n", graph.json().c_str());
  else std::fputs(graph.text().c_str(), stdout);
  return 0;
}

}  // namespace amc::monitor
