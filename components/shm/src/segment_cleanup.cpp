#include "amc/shm/segment_cleanup.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <system_error>

#include "amc/shm/gain_schedule.hpp"
#include "amc/shm/hardware_port.hpp"

namespace amc::shm {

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



namespace {

// fastrtps_ and 16 hex digits: a participant's segment (not a port's).
bool participant_segment_name(const std::string& file) {
  constexpr std::string_view prefix = "fastrtps_";
  if (file.size() != prefix.size() + 16 || file.compare(0, prefix.size(), prefix) != 0) return false;
  return std::all_of(file.begin() + static_cast<std::ptrdiff_t>(prefix.size()), file.end(),
                     [](unsigned char c) { return std::isxdigit(c) != 0; });
}

// Whether a process holds the lock file: it does while it lives (the kernel drops a dead one's flock).
bool lock_held(const std::filesystem::path& lock_file) {
  const int fd = ::open(lock_file.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return true;  // cannot judge it: leave it
  const bool held = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
  ::close(fd);  // also releases the lock taken just now
  return held;
}

}  // namespace

std::vector<std::string> remove_dead_fastdds_segments(const std::filesystem::path& dir, double min_age_s) {
  namespace fs = std::filesystem;
  std::vector<std::string> removed;
  std::error_code ec;
  const auto now = fs::file_time_type::clock::now();
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string file = it->path().filename().string();
    if (!participant_segment_name(file)) continue;
    const fs::path lock = dir / (file + "_el");
    std::error_code time_ec;
    const auto written = fs::last_write_time(lock, time_ec);
    if (time_ec) continue;  // no lock file: not Fast DDS's pair, or being made
    if (std::chrono::duration<double>(now - written).count() < min_age_s || lock_held(lock)) continue;
    std::error_code rm_ec;
    if (fs::remove(it->path(), rm_ec)) removed.push_back(file);
    fs::remove(lock, rm_ec);
  }
  std::sort(removed.begin(), removed.end());
  return removed;
}

}  // namespace amc::shm
