// amc-monitor: watches a running AMC system over DDS, the `ros2 topic` of
// AMC. `summary` (the demo's): a status line per second and a summary of the
// run, with --csv the samples themselves. `list`: what discovery shows of the
// domain. `hz`, `echo`: one topic's rate, its samples (JSON with --json).
// `status`: a live dashboard. `record` / `play`: samples to a file as CDR
// (MCAP or AMC's own format) and back onto the bus; `convert`: one format into
// the other. `serve`: a live Foxglove WebSocket server. Each command is a function of components/monitor (commands.hpp)
// with its own command line; this file picks one by the first word.
#include <array>
#include <cstdio>
#include <exception>
#include <string_view>

#include "amc/common/log.hpp"
#include "amc/common/shutdown.hpp"
#include "amc/monitor/commands.hpp"
#include "amc/process/command_line.hpp"

namespace {

using namespace amc;

struct Command {
  std::string_view name;
  std::string_view summary;  // one line of the usage
  int (*run)(int argc, const char* const* argv);
};

constexpr std::array commands{
    Command{"summary", "a status line per second and, at the end, a summary of the run", monitor::summary_command},
    Command{"list", "participants and topics on the domain (DDS discovery), with types and writer/reader counts",
            monitor::list_command},
    Command{"hz", "a topic's arrival rate and period statistics, once a second", monitor::hz_command},
    Command{"echo", "a topic's samples, as indented or one-line JSON", monitor::echo_command},
    Command{"status", "a live dashboard: components, mode, MPC rate and solve time, RT timing, fallbacks",
            monitor::status_command},
    Command{"record", "every AMC topic's samples (serialized CDR, receive times) into a file (FILE.mcap: MCAP)",
            monitor::record_command},
    Command{"play", "a recording back onto the bus with its timing", monitor::play_command},
    Command{"convert", "a recording into the other format (AMC's own, MCAP)", monitor::convert_command},
    Command{"serve", "a Foxglove WebSocket server: every topic, the robot in 3D, a plot channel",
            monitor::serve_command},
};

void usage(FILE* out) {
  std::fputs("usage: amc-monitor COMMAND [options]\nWatches a running AMC system over DDS.\n\ncommands:\n", out);
  for (const Command& c : commands) {
    std::fprintf(out, "  %-9.*s %.*s\n", static_cast<int>(c.name.size()), c.name.data(),
                 static_cast<int>(c.summary.size()), c.summary.data());
  }
  std::fputs("amc-monitor COMMAND --help tells more.\n", out);
}

}  // namespace

int main(int argc, char** argv) {
  log::set_component("amc-monitor");
  ShutdownSignal::install();
  if (argc < 2) {
    usage(stderr);
    return process::exit_usage;
  }
  const std::string_view word = argv[1];
  if (word == "--help" || word == "-h") {
    usage(stdout);
    return 0;
  }
  for (const Command& c : commands) {
    if (c.name != word) continue;
    try {
      return c.run(argc - 1, argv + 1);
    } catch (const std::exception& e) {  // DDS refused a participant or entity
      log::error(e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "amc-monitor: unknown command '%s'\n", argv[1]);
  usage(stderr);
  return process::exit_usage;
}
