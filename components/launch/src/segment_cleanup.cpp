#include "amc/launch/segment_cleanup.hpp"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <system_error>

#include "amc/shm/gain_schedule.hpp"
#include "amc/shm/hardware_port.hpp"

namespace amc::launch {

namespace {

// Where Linux's shm_open() keeps its names.
constexpr const char* shm_dir = "/dev/shm";

std::string alive_writer(const char* who, const shm::ProcessId& p) {
  return std::string(who) + " (pid " + std::to_string(p.pid) + ") is alive";
}

// Empty when the segment's writers are all gone; otherwise why it stays.
std::string why_keep(const std::string& name) {
  using namespace amc::shm;
  std::uint64_t magic = 0;
  {
    const Segment seg = Segment::open_read_only(name);
    if (seg.size() < sizeof(std::uint64_t)) return "too small to be an AMC segment; left for amc-shm remove";
    magic = static_cast<const std::atomic<std::uint64_t>*>(seg.data())->load(std::memory_order_acquire);
  }
  if (magic == kGainScheduleMagic) {
    const GainScheduleSegmentView view(name);
    const ProcessId writer = view.writer();
    if (writer.pid != 0 && writer.alive()) return alive_writer("its writer", writer);
    return {};
  }
  if (magic == kPortMagic) {
    const Segment seg = Segment::open_read_only(name);
    if (seg.size() < sizeof(PortHeader)) return "truncated hardware port; left for amc-shm remove";
    const auto& h = *static_cast<const PortHeader*>(seg.data());
    const ProcessId robot{h.robot_pid.load(), h.robot_start_ticks.load()};
    const ProcessId controller{h.controller_pid.load(), h.controller_start_ticks.load()};
    if (robot.pid != 0 && robot.alive()) return alive_writer("its robot side", robot);
    if (controller.pid != 0 && controller.alive()) return alive_writer("its controller side", controller);
    return {};
  }
  return "not an AMC gain schedule or hardware port (unknown magic); left for amc-shm remove";
}

}  // namespace

SegmentCleanup remove_stale_segments(const std::string& robot) {
  SegmentCleanup result;
  const std::string prefix = "amc_" + robot + "_";
  std::vector<std::string> names;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(shm_dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string file = it->path().filename().string();
    if (file.size() <= prefix.size() || file.compare(0, prefix.size(), prefix) != 0) continue;
    if (file.find('_', prefix.size()) != std::string::npos) continue;  // another robot's, e.g. robot_2
    names.push_back("/" + file);
  }
  std::sort(names.begin(), names.end());  // a stable report
  for (const std::string& name : names) {
    std::string why;
    try {
      why = why_keep(name);
    } catch (const shm::ShmError& e) {
      // Gone meanwhile, another user's, or not a valid layout: not ours to judge.
      why = e.what();
    }
    if (why.empty()) {
      if (shm::Segment::remove(name)) result.removed.push_back(name);
    } else {
      result.kept.push_back({name, why});
    }
  }
  return result;
}

}  // namespace amc::launch
