// The gain-schedule segment in one process: what a reader gets at each time,
// how it survives torn and corrupted slots, which segments it refuses, who
// may write, and the segment's permissions.
#include <catch2/catch.hpp>

#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "amc/shm/gain_schedule.hpp"
#include "shm_pattern.hpp"

using namespace amc::shm;
using amc::test::pattern_gain;
using amc::test::pattern_state;

namespace {

constexpr std::uint64_t kSecond = 1'000'000'000ull;
constexpr std::uint64_t kT0 = 1000 * kSecond;  // an arbitrary monotonic time for the schedules

std::string unique_name(const char* what) { return "/amc_test_" + std::to_string(getpid()) + "_" + what; }

// Publishes a 10x3 schedule of `steps` steps following the test pattern.
void publish(GainScheduleWriter& w, std::uint64_t id, std::uint64_t start, std::uint32_t steps = 50) {
  w.publish_with(
      {id, start, 0.02, steps},
      [&](std::uint32_t k, double* K, double* x) {
        for (int j = 0; j < 33; ++j) K[j] = pattern_gain(id, k, j);
        for (int i = 0; i < 10; ++i) x[i] = pattern_state(id, k, i);
      },
      start);
}

bool matches_pattern(const ScheduleSample<10, 3>& s) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 11; ++c)
      if (s.K(r, c) != pattern_gain(s.schedule_id, s.step_index, r * 11 + c)) return false;
  for (int i = 0; i < 10; ++i)
    if (s.x_nominal(i) != pattern_state(s.schedule_id, s.step_index, i)) return false;
  return true;
}

// A writable mapping of a segment, to play a faulty writer or an attacker.
struct RawMapping {
  int fd = -1;
  void* p = MAP_FAILED;
  std::size_t size = 0;
  explicit RawMapping(const std::string& name) {
    fd = shm_open(name.c_str(), O_RDWR, 0);
    REQUIRE(fd >= 0);
    struct stat st {};
    fstat(fd, &st);
    size = static_cast<std::size_t>(st.st_size);
    p = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    REQUIRE(p != MAP_FAILED);
  }
  ~RawMapping() {
    munmap(p, size);
    close(fd);
  }
  GainScheduleHeader& header() { return *static_cast<GainScheduleHeader*>(p); }
  unsigned char* slot(std::uint32_t i) {
    GainScheduleGeometry g{header().nx, header().nu, header().capacity};
    return static_cast<unsigned char*>(p) + sizeof(GainScheduleHeader) + i * g.slot_bytes();
  }
};

// Creates a raw segment with given bytes, as a crashed or foreign program might leave it.
void make_raw_segment(const std::string& name, const void* bytes, std::size_t n) {
  shm_unlink(name.c_str());
  const int fd = shm_open(name.c_str(), O_CREAT | O_EXCL | O_RDWR, 0600);
  REQUIRE(fd >= 0);
  REQUIRE(ftruncate(fd, static_cast<off_t>(n)) == 0);
  REQUIRE(write(fd, bytes, n) == static_cast<ssize_t>(n));
  close(fd);
}

GainScheduleReader<10, 3> open_reader(const std::string& name) { return {name, Interpolation::linear}; }

}  // namespace

TEST_CASE("a reader gets the step in force, zero-order hold or interpolated", "[shm]") {
  const std::string name = unique_name("steps");
  GainScheduleWriter w(name, {10, 3, 100});
  GainScheduleReader<10, 3> zoh(name, Interpolation::zero_order_hold);
  GainScheduleReader<10, 3> lin(name, Interpolation::linear);
  ScheduleSample<10, 3> s;
  REQUIRE(zoh.read(kT0, s) == ReadStatus::no_schedule);

  publish(w, 7, kT0, 50);  // 50 steps of 20 ms: in force for [kT0, kT0 + 1 s)
  const std::uint64_t t = kT0 + 3 * 20'000'000 + 5'000'000;  // a quarter into step 3
  REQUIRE(zoh.read(t, s) == ReadStatus::ok);
  CHECK(s.schedule_id == 7);
  CHECK(s.step_index == 3);
  CHECK(s.steps == 50);
  CHECK(matches_pattern(s));

  REQUIRE(lin.read(t, s) == ReadStatus::ok);
  CHECK(s.step_index == 3);
  for (int j = 0; j < 33; ++j) {
    const double want = 0.75 * pattern_gain(7, 3, j) + 0.25 * pattern_gain(7, 4, j);
    CHECK(s.K(j / 11, j % 11) == Approx(want).epsilon(1e-12));
  }
  CHECK(s.x_nominal(2) == Approx(0.75 * pattern_state(7, 3, 2) + 0.25 * pattern_state(7, 4, 2)).epsilon(1e-12));

  // Before its start a schedule applies step 0; at the end of its last step it has expired.
  REQUIRE(zoh.read(kT0 - 5'000'000, s) == ReadStatus::ok);
  CHECK(s.step_index == 0);
  REQUIRE(lin.read(kT0 + 49 * 20'000'000 + 10'000'000, s) == ReadStatus::ok);
  CHECK(s.step_index == 49);  // the last step holds: there is no step 50 to blend with
  CHECK(matches_pattern(s));
  CHECK(zoh.read(kT0 + kSecond, s) == ReadStatus::expired);

  // A newer schedule takes over at once; the heartbeat says how old the writer's last word is.
  publish(w, 8, kT0 + kSecond);
  REQUIRE(zoh.read(kT0 + kSecond + 1, s) == ReadStatus::ok);
  CHECK(s.schedule_id == 8);
  CHECK(zoh.heartbeat_age_ns(kT0 + kSecond + 250'000'000) == 250'000'000);
  CHECK(w.generation() == 2);
  CHECK(zoh.writer_alive());
}

TEST_CASE("a torn or corrupted slot is never used", "[shm]") {
  const std::string name = unique_name("torn");
  GainScheduleWriter w(name, {10, 3, 100});
  GainScheduleReader<10, 3> r(name, Interpolation::zero_order_hold);
  publish(w, 1, kT0);  // goes to slot 0
  publish(w, 2, kT0);  // slot 1, published
  RawMapping raw(name);
  REQUIRE(raw.header().published.load() == 1);
  ScheduleSample<10, 3> s;
  const std::uint64_t t = kT0 + 100'000'000;

  SECTION("published slot mid-write (odd sequence): the other slot serves") {
    auto& seq = reinterpret_cast<SlotHeader*>(raw.slot(1))->seq;
    seq.store(seq.load() | 1);
    REQUIRE(r.read(t, s) == ReadStatus::ok);
    CHECK(s.schedule_id == 1);
    CHECK(matches_pattern(s));
    CHECK(r.torn_reads() == 1);
  }
  SECTION("a corrupted step fails its checksum: the other slot serves, then the last good copy") {
    REQUIRE(r.read(t, s) == ReadStatus::ok);  // a good copy of schedule 2, step 5
    CHECK(s.schedule_id == 2);
    const std::size_t stride = GainScheduleGeometry{10, 3, 100}.step_bytes();
    for (std::uint32_t slot : {1u, 0u}) {
      double* step5 = reinterpret_cast<double*>(raw.slot(slot) + sizeof(SlotHeader) + 5 * stride);
      step5[7] += 1e-9;  // one gain, slightly off: exactly what a torn copy looks like
      ScheduleSample<10, 3> got;
      const ReadStatus status = r.read(t, got);
      if (slot == 1) {
        REQUIRE(status == ReadStatus::ok);
        CHECK(got.schedule_id == 1);
        CHECK(matches_pattern(got));
      } else {
        REQUIRE(status == ReadStatus::last_good);
        CHECK(got.schedule_id == 1);  // the copy from the read before, unchanged
        CHECK(matches_pattern(got));
      }
    }
  }
  SECTION("a corrupted schedule header fails its checksum") {
    reinterpret_cast<SlotHeader*>(raw.slot(1))->start_ns -= 20'000'000;  // would shift every step
    REQUIRE(r.read(t, s) == ReadStatus::ok);
    CHECK(s.schedule_id == 1);
  }
  SECTION("an absurd step count is refused before any copy") {
    reinterpret_cast<SlotHeader*>(raw.slot(1))->steps = 1u << 30;
    REQUIRE(r.read(t, s) == ReadStatus::ok);
    CHECK(s.schedule_id == 1);
  }
  SECTION("a published index that names neither slot is never followed") {
    REQUIRE(r.read(t, s) == ReadStatus::ok);  // a good copy of schedule 2
    for (std::uint32_t bad : {2u, 7u, 0x10000u, kNoSlot - 1}) {
      raw.header().published.store(bad);
      ScheduleSample<10, 3> got;
      REQUIRE(r.read(t, got) == ReadStatus::last_good);
      CHECK(got.schedule_id == 2);
      CHECK(matches_pattern(got));
    }
    GainScheduleReader<10, 3> fresh(name, Interpolation::zero_order_hold);
    ScheduleSample<10, 3> none;
    CHECK(fresh.read(t, none) == ReadStatus::no_schedule);
    CHECK(fresh.torn_reads() == 1);
  }
}

TEST_CASE("reading allocates nothing", "[shm]") {
  const std::string name = unique_name("noalloc");
  GainScheduleWriter w(name, {10, 3, 100});
  GainScheduleReader<10, 3> r(name, Interpolation::linear);
  publish(w, 3, kT0);
  ScheduleSample<10, 3> s;
  // The counter must see an allocation, or the zero below proves nothing.
  const long probe_before = amc::test::allocations();
  int* volatile probe = new int(1);
  delete probe;
  REQUIRE(amc::test::allocations() == probe_before + 1);
  const long before = amc::test::allocations();
  int ok = 0;
  for (int i = 0; i < 1000; ++i) ok += r.read(kT0 + std::uint64_t(i) * 1'000'000, s) == ReadStatus::ok;
  CHECK(amc::test::allocations() == before);
  CHECK(ok == 1000);
}

TEST_CASE("bad segments are refused with clear errors", "[shm][errors]") {
  const std::string name = unique_name("bad");
  GainScheduleHeader h{};
  h.magic.store(kGainScheduleMagic);
  h.version = kGainScheduleVersion;
  h.header_bytes = sizeof(GainScheduleHeader);
  h.nx = 10;
  h.nu = 3;
  h.capacity = 100;
  h.slot_bytes = static_cast<std::uint32_t>(GainScheduleGeometry{10, 3, 100}.slot_bytes());
  h.published.store(kNoSlot);
  auto refused = [&](const GainScheduleHeader& header, std::size_t bytes) {
    std::vector<unsigned char> image(bytes, 0);
    std::memcpy(image.data(), &header, std::min(bytes, sizeof header));
    make_raw_segment(name, image.data(), image.size());
    try {
      GainScheduleReader<10, 3> r(name, Interpolation::linear);
    } catch (const ShmError& e) {
      shm_unlink(name.c_str());
      return std::string(e.what());
    }
    shm_unlink(name.c_str());
    return std::string("accepted");
  };
  const std::size_t full = GainScheduleGeometry{10, 3, 100}.segment_bytes();
  CHECK(refused(h, full) == "accepted");  // the image itself is sound
  CHECK(refused(h, 100) == name + ": truncated: 100 bytes, smaller than the 256-byte header");
  CHECK(refused(h, full - 64) ==
        name + ": truncated: " + std::to_string(full - 64) + " bytes, its dimensions need " + std::to_string(full));
  GainScheduleHeader bad_magic{};
  std::memcpy(static_cast<void*>(&bad_magic), &h, sizeof h);
  bad_magic.magic.store(0x1234);
  CHECK(refused(bad_magic, full) == name + ": not an AMC gain schedule (wrong magic)");
  GainScheduleHeader bad_version{};
  std::memcpy(static_cast<void*>(&bad_version), &h, sizeof h);
  bad_version.version = 2;
  CHECK(refused(bad_version, full) == name + ": layout version 2, this build reads version 1");
  {
    GainScheduleWriter w(name, {4, 1, 100});
    try {
      GainScheduleReader<10, 3> r(name, Interpolation::linear);
      FAIL("a 4x1 schedule was accepted by a 10x3 reader");
    } catch (const ShmError& e) {
      CHECK(std::string(e.what()) == name + ": schedule has nx=4, nu=1; this reader needs nx=10, nu=3");
    }
  }
  CHECK_THROWS_WITH(open_reader(name),
                    name + ": no such shared-memory segment");
  if (geteuid() == 0) {  // only root can hand a file to another user
    GainScheduleWriter w(name, {10, 3, 100});
    const int fd = shm_open(name.c_str(), O_RDWR, 0);
    REQUIRE(fchown(fd, 65534, 65534) == 0);
    close(fd);
    CHECK_THROWS_WITH(open_reader(name),
                      name + ": owned by uid 65534, not by this process's uid 0; refusing a segment another user "
                             "could have written");
  }
}

TEST_CASE("one writer per schedule, and a dead writer's segment is taken over", "[shm]") {
  const std::string name = unique_name("owner");
  auto w1 = std::make_unique<GainScheduleWriter>(name, GainScheduleGeometry{10, 3, 100}, Permissions{}, false);
  CHECK_FALSE(w1->took_over());
  publish(*w1, 11, kT0);
  CHECK_THROWS_WITH(GainScheduleWriter(name, {10, 3, 100}),
                    name + ": written by live process " + std::to_string(getpid()) + "; only one writer per schedule");

  // Make the owner a process that has died: a child that exited at once.
  const pid_t child = fork();
  if (child == 0) _exit(0);
  waitpid(child, nullptr, 0);
  {
    RawMapping raw(name);
    raw.header().writer_pid.store(child);
  }
  GainScheduleReader<10, 3> r(name, Interpolation::zero_order_hold);
  CHECK_FALSE(r.writer_alive());
  GainScheduleWriter w2(name, {10, 3, 100});
  CHECK(w2.took_over());
  CHECK(r.writer_alive());
  ScheduleSample<10, 3> s;
  REQUIRE(r.read(kT0, s) == ReadStatus::ok);
  CHECK(s.schedule_id == 11);  // the dead writer's last schedule is still served until replaced
  publish(w2, 12, kT0);
  REQUIRE(r.read(kT0, s) == ReadStatus::ok);
  CHECK(s.schedule_id == 12);
  w1.reset();  // releases nothing it no longer owns, removes nothing (remove_on_close off)
  CHECK(r.writer_alive());
}

TEST_CASE("a writer refuses a segment that is not a gain schedule", "[shm][errors]") {
  const std::string name = unique_name("foreign");
  const char junk[512] = "not a schedule";
  make_raw_segment(name, junk, sizeof junk);
  CHECK_THROWS_WITH(GainScheduleWriter(name, {10, 3, 100}),
                    name + ": not an AMC gain schedule (wrong magic); refusing to overwrite it (amc-shm remove " +
                        name + " if it is stale)");
  shm_unlink(name.c_str());
}

TEST_CASE("the segment is private to its user, or to a configured group", "[shm][permissions]") {
  const std::string name = unique_name("perm");
  {
    GainScheduleWriter w(name, {10, 3, 100});
    struct stat st {};
    const int fd = shm_open(name.c_str(), O_RDONLY, 0);
    REQUIRE(fd >= 0);
    fstat(fd, &st);
    close(fd);
    CHECK((st.st_mode & 0777) == 0600);
    if (geteuid() == 0) {
      // Another user cannot even open it (root would, so drop to nobody in a child).
      const pid_t child = fork();
      if (child == 0) {
        if (setgid(65534) != 0 || setuid(65534) != 0) _exit(3);
        const int other = shm_open(name.c_str(), O_RDONLY, 0);
        _exit(other < 0 && errno == EACCES ? 0 : 1);
      }
      int status = 0;
      waitpid(child, &status, 0);
      REQUIRE(WIFEXITED(status));
      CHECK(WEXITSTATUS(status) == 0);
    }
  }
  CHECK(shm_open(name.c_str(), O_RDONLY, 0) < 0);  // removed on close
  {
    GainScheduleWriter w(name, {10, 3, 100}, Permissions{getegid()});
    struct stat st {};
    const int fd = shm_open(name.c_str(), O_RDONLY, 0);
    fstat(fd, &st);
    close(fd);
    CHECK((st.st_mode & 0777) == 0660);
    CHECK(st.st_gid == getegid());
  }
}
