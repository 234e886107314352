#include "shm_report.hpp"

#include <atomic>
#include <cinttypes>
#include <cstdio>
#include <utility>

#include "amc/shm/gain_schedule.hpp"
#include "amc/shm/hardware_port.hpp"

namespace amc::shm::tools {

std::uint64_t magic_of(const std::string& name) {
  Segment seg = Segment::open_read_only(name);
  if (seg.size() < 8) return 0;
  return static_cast<const std::atomic<std::uint64_t>*>(seg.data())->load();
}

namespace {

const char* alive_text(const ProcessId& p) { return p.pid == 0 ? "none" : (p.alive() ? "alive" : "dead"); }

}  // namespace

void inspect_schedule(const std::string& name, std::uint64_t now_ns) {
  GainScheduleSegmentView view(name);
  const auto& h = view.header();
  const auto& g = view.geometry();
  const ProcessId w = view.writer();
  const std::uint64_t now = now_ns, hb = h.heartbeat_ns.load();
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

void inspect_port(const std::string& name, std::uint64_t now_ns) {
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
  const std::uint64_t now = now_ns;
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

}  // namespace amc::shm::tools
