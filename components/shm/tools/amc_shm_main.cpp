// amc-shm: look at and clean up AMC's shared-memory segments.
//   amc-shm inspect NAME   header, writer state and the current schedule (or port) summary
//   amc-shm remove NAME    remove a stale segment (refused while its writer lives, unless --force)
//   amc-shm clean ROBOT    remove every segment of ROBOT nobody writes, and dead processes' Fast DDS segments
#include <cinttypes>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "amc/process/command_line.hpp"
#include "amc/process/realtime.hpp"
#include "amc/shm/gain_schedule.hpp"
#include "amc/shm/hardware_port.hpp"
#include "amc/shm/segment_cleanup.hpp"
#include "shm_report.hpp"

namespace {

using namespace amc::shm;
using amc::process::now_ns;
using namespace amc::shm::tools;

int usage(FILE* out, int status) {
  std::fprintf(out,
               "usage: amc-shm inspect NAME\n"
               "       amc-shm remove NAME [--force]\n"
               "       amc-shm clean ROBOT\n"
               "NAME is a segment such as /amc_rezero_gains or /amc_rezero_port (leading slash optional).\n"
               "inspect prints the layout, the writer and whether it is alive, and what is published;\n"
               "remove deletes a segment left by a dead process (--force: even if its writer lives);\n"
               "clean deletes every segment of ROBOT that nobody writes, and the Fast DDS segments of dead processes.\n"
               "amc-shm COMMAND --help tells more.\n");
  return status;
}

const char* const kNameHelp = "the segment, such as /amc_rezero_gains or /amc_rezero_port (leading slash optional)";

int run_inspect(int argc, const char* const* argv) {
  amc::process::CommandLine cl("amc-shm inspect",
                               "Prints a segment's layout, its writer and whether that is alive, and what is published.");
  cl.positional("NAME", kNameHelp);
  cl.parse(argc, argv);
  const std::string& name = cl.get("NAME");
  const std::uint64_t magic = magic_of(name);
  if (magic == kGainScheduleMagic) {
    inspect_schedule(name, now_ns());
  } else if (magic == kPortMagic) {
    inspect_port(name, now_ns());
  } else {
    std::fprintf(stderr, "amc-shm: %s: not an AMC segment (unknown magic 0x%016" PRIx64 ")\n",
                 normalize_name(name).c_str(), magic);
    return 1;
  }
  return 0;
}

int run_remove(int argc, const char* const* argv) {
  amc::process::CommandLine cl("amc-shm remove",
                               "Removes a segment left by a dead process; a gain schedule whose writer lives is refused.");
  cl.positional("NAME", kNameHelp).flag("--force", "remove it even if its writer lives");
  cl.parse(argc, argv);
  const std::string& name = cl.get("NAME");
  if (!cl.given("--force") && magic_of(name) == kGainScheduleMagic) {
    GainScheduleSegmentView view(name);
    if (view.writer_alive()) {
      std::fprintf(stderr, "amc-shm: %s: its writer (pid %d) is alive; stop it first or use --force\n",
                   view.name().c_str(), view.writer().pid);
      return 1;
    }
  }
  Segment::remove(name);
  std::printf("removed %s\n", normalize_name(name).c_str());
  return 0;
}

// What a unit's ExecStopPost= runs: quiet when there is nothing to remove, so
// every stop can run it; what stays is said (a live writer is not an error).
int run_clean(int argc, const char* const* argv) {
  amc::process::CommandLine cl("amc-shm clean",
                               "Removes the segments of ROBOT that nobody writes any more (/amc_ROBOT_gains, "
                               "/amc_ROBOT_port) and the Fast DDS segments of processes that died, as amc-launch "
                               "does after its components; segments with a live writer stay.");
  cl.positional("ROBOT", "the robot name of system.toml, such as rezero");
  cl.parse(argc, argv);
  const SegmentCleanup cleanup = remove_stale_segments(cl.get("ROBOT"));
  for (const std::string& name : cleanup.removed) std::printf("removed %s\n", name.c_str());
  for (const SegmentCleanup::Kept& k : cleanup.kept) std::printf("left %s: %s\n", k.name.c_str(), k.why.c_str());
  const std::vector<std::string> fastdds = remove_dead_fastdds_segments();
  if (!fastdds.empty()) {
    std::printf("removed %zu Fast DDS segments of dead processes (%s%s)\n", fastdds.size(), fastdds.front().c_str(),
                fastdds.size() > 1 ? ", ..." : "");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage(stderr, amc::process::exit_usage);
  const std::string_view command = argv[1];
  if (command == "--help" || command == "-h") return usage(stdout, 0);
  try {
    if (command == "inspect") return run_inspect(argc - 1, argv + 1);
    if (command == "remove") return run_remove(argc - 1, argv + 1);
    if (command == "clean") return run_clean(argc - 1, argv + 1);
  } catch (const ShmError& e) {
    std::fprintf(stderr, "amc-shm: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "amc-shm: unknown command '%s'\n", argv[1]);
  return usage(stderr, amc::process::exit_usage);
}
