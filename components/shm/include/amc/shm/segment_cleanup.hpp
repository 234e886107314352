// What a stopped or killed process leaves in /dev/shm: the robot's segments
// that nobody writes any more, and the Fast DDS segments of a participant
// whose process died by a signal. amc-launch removes them after a component
// died and after its last one ended; under systemd each unit's ExecStopPost=
// runs amc-shm clean, which does the same.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace amc::shm {

struct SegmentCleanup {
  struct Kept {
    std::string name;  // "/amc_<robot>_gains"
    std::string why;   // "its writer (pid 4242) is alive"
  };
  std::vector<std::string> removed;
  std::vector<Kept> kept;
};

// Looks at /dev/shm for /amc_<robot>_<kind>, where <kind> has no '_' (gains,
// port): robot names may contain '_', and this way the launcher of "robot"
// never touches the segments of "robot_2". Removes a gain schedule whose
// writer is gone, and a hardware port whose two sides are both gone; leaves
// alone, and says why, every segment with a live writer and every segment it
// cannot judge (not AMC's layout, empty, another user's).
SegmentCleanup remove_stale_segments(const std::string& robot);

// Fast DDS's shared-memory transport gives each participant a segment
// fastrtps_<16 hex digits> (about 0.5 MB) and a lock file of that name plus
// "_el", which the participant's process holds (flock) while it lives. A
// process killed by a signal leaves both behind, and Fast DDS 2.9 removes
// them only when asked (fastdds shm clean). Removes, in dir, each pair whose
// lock nobody holds and whose lock file is older than min_age_s (a
// participant being made has its files a moment before it takes the lock).
// Leaves the port segments (fastrtps_port<N>) alone: the next participant on
// that port reuses them. Returns the names removed.
std::vector<std::string> remove_dead_fastdds_segments(const std::filesystem::path& dir = "/dev/shm",
                                                      double min_age_s = 5.0);

}  // namespace amc::shm
