// remove_stale_segments: dead writers' segments go, live ones and foreign ones stay;
// remove_dead_fastdds_segments: the same for what Fast DDS leaves of a killed process.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "amc/shm/segment_cleanup.hpp"
#include "amc/shm/gain_schedule.hpp"
#include "amc/shm/hardware_port.hpp"

using namespace amc::shm;
namespace shm = amc::shm;

namespace {

bool exists(const std::string& name) { return std::filesystem::exists("/dev/shm" + name); }

// Removes what a test created even when it fails halfway.
struct Names {
  std::vector<std::string> names;
  std::string add(std::string name) {
    names.push_back(name);
    return name;
  }
  ~Names() {
    for (const std::string& n : names) shm::Segment::remove(n);
  }
};

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

}  // namespace

TEST_CASE("segments of dead writers are removed, live and foreign ones are left with a reason",
          "[launch][shm]") {
  // A robot name no other test or deployment uses.
  const std::string robot = "launchtest" + std::to_string(::getpid());
  const std::string prefix = "/amc_" + robot + "_";
  Names names;
  const shm::GainScheduleGeometry geometry{2, 1, 4};

  // A writer that died without cleaning up: its pid is in the header, the process is gone.
  const std::string crashed = names.add(prefix + "gains");
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    shm::GainScheduleWriter w(crashed, geometry, {}, false);
    ::_exit(0);  // no destructor: as if killed
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  REQUIRE(shm::GainScheduleSegmentView(crashed).writer().pid == child);

  // A writer that closed without removing its segment: no writer at all.
  const std::string closed = names.add(prefix + "old");
  { shm::GainScheduleWriter w(closed, geometry, {}, false); }
  // A hardware port both of whose sides are gone.
  const std::string port = names.add(prefix + "port");
  { shm::HardwarePort<2, 1> robot_side(port, shm::HardwarePortBase::Side::robot, {}, false); }
  // Still written by this process.
  const std::string live = names.add(prefix + "live");
  shm::GainScheduleWriter live_writer(live, geometry, {}, false);
  // Not an AMC layout: nobody can say whose it is.
  const std::string foreign = names.add(prefix + "junk");
  {
    bool created = false;
    shm::Segment::create_or_open(foreign, 64, {}, created);
  }
  // Another robot's ("<robot>_2"), dead writer and all: not this launcher's business.
  const std::string other = names.add("/amc_" + robot + "_2_gains");
  { shm::GainScheduleWriter w(other, geometry, {}, false); }

  const SegmentCleanup cleanup = remove_stale_segments(robot);
  CHECK(cleanup.removed == std::vector<std::string>{crashed, closed, port});  // sorted: gains, old, port
  for (const std::string& n : {crashed, closed, port}) CHECK_FALSE(exists(n));
  REQUIRE(cleanup.kept.size() == 2);
  CHECK(cleanup.kept[0].name == foreign);
  CHECK(cleanup.kept[0].why == "not an AMC gain schedule or hardware port (unknown magic); left for amc-shm remove");
  CHECK(cleanup.kept[1].name == live);
  CHECK(cleanup.kept[1].why == "its writer (pid " + std::to_string(::getpid()) + ") is alive");
  for (const std::string& n : {live, foreign, other}) CHECK(exists(n));
  CHECK_FALSE(contains(cleanup.removed, other));

  // Nothing of this robot left to do a second time.
  const SegmentCleanup again = remove_stale_segments(robot);
  CHECK(again.removed.empty());
  CHECK(again.kept.size() == 2);
}

TEST_CASE("remove_dead_fastdds_segments: a dead participant's pair goes, but not a live, a young or a port's",
          "[launch][shm]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("amc_fastdds_cleanup_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  struct Remove {
    fs::path d;
    ~Remove() { fs::remove_all(d); }
  } remove_dir{dir};
  auto touch = [&](const std::string& name, bool old) {
    { std::ofstream(dir / name) << "x"; }
    if (old) fs::last_write_time(dir / name, fs::file_time_type::clock::now() - std::chrono::seconds(60));
  };
  const std::string dead = "fastrtps_00ace5562ccbb939", live = "fastrtps_0123456789abcdef",
                    young = "fastrtps_fedcba9876543210", no_lock = "fastrtps_1111111111111111";
  for (const std::string& n : {dead, live}) {
    touch(n, true);
    touch(n + "_el", true);
  }
  touch(young, true);
  touch(young + "_el", false);
  touch(no_lock, true);
  touch("fastrtps_port7411", true);
  touch("fastrtps_port7411_el", true);
  touch("fastrtps_0123", true);  // not 16 hex digits
  touch("fastrtps_0123_el", true);
  // The live participant's process holds its lock (another open file description: flock conflicts).
  const int held = ::open((dir / (live + "_el")).c_str(), O_RDONLY);
  REQUIRE(held >= 0);
  REQUIRE(::flock(held, LOCK_EX | LOCK_NB) == 0);

  CHECK(remove_dead_fastdds_segments(dir, 5.0) == std::vector<std::string>{dead});
  CHECK_FALSE(fs::exists(dir / dead));
  CHECK_FALSE(fs::exists(dir / (dead + "_el")));
  for (const std::string& n : {live, live + "_el", young, young + "_el", no_lock, std::string("fastrtps_port7411"),
                               std::string("fastrtps_port7411_el"), std::string("fastrtps_0123")}) {
    CHECK(fs::exists(dir / n));
  }
  // Once its process ends (the lock dropped), the live one goes too; the young one once it is old enough.
  ::close(held);
  CHECK(remove_dead_fastdds_segments(dir, 5.0) == std::vector<std::string>{live});
  CHECK(remove_dead_fastdds_segments(dir, 0.0) == std::vector<std::string>{young});
  CHECK(remove_dead_fastdds_segments(dir, 0.0).empty());
}
