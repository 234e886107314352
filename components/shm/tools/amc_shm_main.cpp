// amc-shm: look at and clean up AMC's shared-memory segments.
//   amc-shm inspect NAME   header, writer state and the current schedule (or port) summary
//   amc-shm remove NAME    remove a stale segment (refused while its writer lives, unless --force)
#include <cinttypes>
#include <cstdio>
#include <string>
#include <string_view>

#include "amc/process/command_line.hpp"
#include "amc/process/realtime.hpp"
#include "amc/shm/gain_schedule.hpp"
#include "amc/shm/hardware_port.hpp"

namespace {

using namespace amc::shm;
using amc::process::now_ns;

int usage(FILE* out, int status) {
  std::fprintf(out,
               "usage: amc-shm inspect NAME\n"
               "       amc-shm remove NAME [--force]\n"
               "NAME is a segment such as /amc_rezero_gains or /amc_rezero_port (leading slash optional).\n"
               "inspect prints the layout, the writer and whether it is alive, and what is published;\n"
               "remove deletes a segment left by a dead process (--force: even if its writer lives).\n"
               "amc-shm COMMAND --help tells more.\n");
  return status;
}

const char* const kNameHelp = "the segment, such as /amc_rezero_gains or /amc_rezero_port (leading slash optional)";

std::uint64_t magic_of(const std::string& name) {
  Segment seg = Segment::open_read_only(name);
  if (seg.size() < 8) return 0;
  return static_cast<const std::atomic<std::uint64_t>*>(seg.data())->load();
}

const char* alive_text(const ProcessId& p) { return p.pid == 0 ? "none" : (p.alive() ? "alive" : "dead"); }

void inspect_schedule(const std::string& name) {
  GainScheduleSegmentView view(name);
  const auto& h = view.header();
  const auto& g = view.geometry();
  const ProcessId w = view.writer();
  const std::uint64_t now = now_ns(), hb = h.heartbeat_ns.load();
  std::printf("%s: AMC gain schedule, layout version %u\n", view.name().c_str(), h.version);
  std::printf("  nx %u  nu %u  capacity %u steps  (%zu bytes per slot)\n", g.nx, g.nu, g.capacity, g.slot_bytes());
  std::printf("  writer pid %d (%s)  publishes %" PRIu64 "  last heartbeat %.3f s ago\n", w.pid, alive_text(w),
              h.generation.load(), hb ? double(now - hb) * 1e-9 : -1.0);
  const std::uint32_t p = h.published.load();
  if (p == kNoSlot) {
    std::printf("  nothing published yet\n");
    return;
  }
  for (std::uint32_t s = 0; s < 2; ++s) {
    const auto& sh = *reinterpret_cast<const SlotHeader*>(view.slot(s));
    const std::uint64_t seq = sh.seq.load();
    const double age = double(static_cast<std::int64_t>(now - sh.start_ns)) * 1e-9;
    std::printf("  slot %u%s: seq %" PRIu64 "%s  schedule %" PRIu64 "  %" PRIu64 " steps of %.4f s  start %.3f s ago%s\n",
                s, s == p ? " (published)" : "", seq, (seq & 1) ? " (being written or abandoned mid-write)" : "",
                sh.schedule_id, sh.steps, sh.step_s, age,
                age > double(sh.steps) * sh.step_s ? "  [expired]" : "");
    if (s == p && sh.steps > 0 && sh.steps <= g.capacity) {
      const double* K0 = reinterpret_cast<const double*>(view.slot(s) + sizeof(SlotHeader));
      std::printf("    K_0 row 0:");
      for (std::uint32_t j = 0; j <= g.nx && j < 12; ++j) std::printf(" %.4g", K0[j]);
      std::printf("%s\n", g.nx + 1 > 12 ? " ..." : "");
    }
  }
}

void inspect_port(const std::string& name) {
  Segment seg = Segment::open_read_only(name);
  const auto& h = *static_cast<const PortHeader*>(seg.data());
  const ProcessId robot{h.robot_pid.load(), h.robot_start_ticks.load()};
  const ProcessId controller{h.controller_pid.load(), h.controller_start_ticks.load()};
  PortGeometry g{h.nx, h.nu};
  std::printf("%s: AMC hardware port, layout version %u, nx %u, nu %u\n", seg.name().c_str(), h.version, h.nx, h.nu);
  std::printf("  robot side pid %d (%s), controller side pid %d (%s)\n", robot.pid, alive_text(robot),
              controller.pid, alive_text(controller));
  if (seg.size() < g.segment_bytes()) {
    std::printf("  truncated: %zu bytes, needs %zu\n", seg.size(), g.segment_bytes());
    return;
  }
  const std::uint64_t now = now_ns();
  for (auto [what, off] : {std::pair{"state", g.sensor_offset()}, std::pair{"command", g.command_offset()}}) {
    const auto& sh = *reinterpret_cast<const PortSlotHeader*>(static_cast<const unsigned char*>(seg.data()) + off);
    const std::uint64_t seq = sh.seq.load();
    if (seq == 0) {
      std::printf("  %s: never written\n", what);
    } else {
      std::printf("  %s: %" PRIu64 " writes, last %.3f s ago\n", what, seq / 2,
                  double(static_cast<std::int64_t>(now - sh.stamp_ns)) * 1e-9);
    }
  }
}

int run_inspect(int argc, const char* const* argv) {
  amc::process::CommandLine cl("amc-shm inspect",
                               "Prints a segment's layout, its writer and whether that is alive, and what is published.");
  cl.positional("NAME", kNameHelp);
  cl.parse(argc, argv);
  const std::string& name = cl.get("NAME");
  const std::uint64_t magic = magic_of(name);
  if (magic == kGainScheduleMagic) {
    inspect_schedule(name);
  } else if (magic == kPortMagic) {
    inspect_port(name);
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

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage(stderr, amc::process::exit_usage);
  const std::string_view command = argv[1];
  if (command == "--help" || command == "-h") return usage(stdout, 0);
  try {
    if (command == "inspect") return run_inspect(argc - 1, argv + 1);
    if (command == "remove") return run_remove(argc - 1, argv + 1);
  } catch (const ShmError& e) {
    std::fprintf(stderr, "amc-shm: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "amc-shm: unknown command '%s'\n", argv[1]);
  return usage(stderr, amc::process::exit_usage);
}
