// After the last component ended: remove the robot's shared-memory segments
// that nobody writes any more, so a stopped system leaves nothing in /dev/shm.
#pragma once

#include <string>
#include <vector>

namespace amc::launch {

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

}  // namespace amc::launch
