// The gain schedule across processes: a writer publishing as fast as it can
// against a reader reading as fast as it can, and writers killed mid-write.
// Every schedule carries the pattern of shm_pattern.hpp, so any read that
// mixed two publishes shows as a content mismatch.
#include <catch2/catch.hpp>

#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <string>
#include <thread>

#include "amc/shm/gain_schedule.hpp"
#include "child_process.hpp"
#include "shm_pattern.hpp"

using namespace amc::shm;
using namespace std::chrono_literals;

namespace {

std::uint64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::uint64_t(ts.tv_sec) * 1000000000ull + std::uint64_t(ts.tv_nsec);
}

bool matches_pattern(const ScheduleSample<10, 3>& s) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 11; ++c)
      if (s.K(r, c) != amc::test::pattern_gain(s.schedule_id, s.step_index, r * 11 + c)) return false;
  for (int i = 0; i < 10; ++i)
    if (s.x_nominal(i) != amc::test::pattern_state(s.schedule_id, s.step_index, i)) return false;
  return true;
}

std::string segment_name(const char* what) { return "/amc_test_" + std::to_string(getpid()) + "_" + what; }

}  // namespace

TEST_CASE("10 million reads against a full-speed writer use no torn data", "[shm][stress]") {
  const std::string name = segment_name("stress");
  amc::test::ChildProcess writer(AMC_SHM_PEER, {"writer", name, "20"});
  REQUIRE(writer.read_line() == "ready 0");
  GainScheduleReader<10, 3> reader(name, Interpolation::zero_order_hold);
  ScheduleSample<10, 3> s;
  std::uint64_t ok = 0, mismatched = 0, last_good = 0, other = 0, reads = 0;
  std::uint64_t schedules_seen = 0, last_id = 0;
  const auto end = std::chrono::steady_clock::now() + 15s;
  while (reads < 10'000'000 && std::chrono::steady_clock::now() < end) {
    for (int i = 0; i < 1000; ++i, ++reads) {
      switch (reader.read(now_ns(), s)) {
        case ReadStatus::ok:
          ++ok;
          mismatched += !matches_pattern(s);
          if (s.schedule_id != last_id) {
            ++schedules_seen;
            last_id = s.schedule_id;
          }
          break;
        case ReadStatus::last_good:
          ++last_good;
          mismatched += !matches_pattern(s);
          break;
        default:
          ++other;
      }
    }
  }
  writer.signal(SIGTERM);
  writer.wait();
  Segment::remove(name);
  INFO("reads " << reads << ", ok " << ok << ", last good " << last_good << ", other " << other << ", torn seen "
                << reader.torn_reads() << ", distinct schedules " << schedules_seen);
  CHECK(reads >= 10'000'000);
  CHECK(mismatched == 0);
  CHECK(ok > reads / 2);
  CHECK(schedules_seen > 100);  // the writer really was publishing underneath
  WARN("stress: " << reads << " reads, " << schedules_seen << " schedules, " << reader.torn_reads()
                  << " torn reads detected and skipped, 0 used");
}

TEST_CASE("writers killed mid-write: the half-written slot is never used, the next writer takes over",
          "[shm][crash]") {
  const std::string name = segment_name("crash");
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> pause_us(500, 20000);
  int kills = 0, mid_write = 0;
  std::unique_ptr<GainScheduleReader<10, 3>> reader;
  for (int round = 0; round < 25; ++round) {
    amc::test::ChildProcess writer(AMC_SHM_PEER, {"slow-writer", name});
    REQUIRE(writer.read_line() == (round == 0 ? "ready 0" : "ready 1"));  // later writers take over
    if (!reader) reader = std::make_unique<GainScheduleReader<10, 3>>(name, Interpolation::zero_order_hold);
    REQUIRE(reader->writer_alive());
    std::this_thread::sleep_for(std::chrono::microseconds(pause_us(rng)));
    writer.signal(SIGKILL);
    writer.wait();
    ++kills;
    CHECK_FALSE(reader->writer_alive());
    // Was it killed inside a write? Then one slot's sequence number is odd.
    const auto& view = reader->view();
    for (std::uint32_t i = 0; i < 2; ++i) {
      mid_write += (reinterpret_cast<const SlotHeader*>(view.slot(i))->seq.load() & 1u) ? 1 : 0;
    }
    ScheduleSample<10, 3> s;
    const ReadStatus st = reader->read(now_ns(), s);
    if (st == ReadStatus::ok || st == ReadStatus::last_good) {
      CHECK(matches_pattern(s));
      // What is served is the published slot's schedule, never the abandoned one.
      const std::uint32_t p = view.header().published.load();
      CHECK(s.schedule_id == reinterpret_cast<const SlotHeader*>(view.slot(p))->schedule_id);
    } else {
      CHECK(st == ReadStatus::no_schedule);  // killed before its first publish completed
    }
  }
  Segment::remove(name);
  WARN("crash: " << kills << " writers killed, " << mid_write << " of them mid-write");
  CHECK(mid_write >= kills / 2);  // the 2 ms pause inside each write makes most kills land mid-write
}
