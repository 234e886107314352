// A writer process for the shared-memory tests.
//   test_shm_peer writer NAME SECONDS   publish 10x3 schedules of 250 steps as fast as possible
//   test_shm_peer slow-writer NAME      publish forever, pausing 2 ms in the middle of every write
// Prints "ready <took_over>" once it owns the segment; content follows shm_pattern.hpp.
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "amc/shm/gain_schedule.hpp"
#include "shm_pattern.hpp"

namespace {
std::uint64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::uint64_t(ts.tv_sec) * 1000000000ull + std::uint64_t(ts.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s writer NAME SECONDS | slow-writer NAME\n", argv[0]);
    return 2;
  }
  const std::string mode = argv[1], name = argv[2];
  try {
    // remove_on_close off: the tests decide when the segment goes.
    amc::shm::GainScheduleWriter writer(name, {10, 3, 250}, {}, false);
    std::printf("ready %d\n", writer.took_over() ? 1 : 0);
    std::fflush(stdout);
    const bool slow = mode == "slow-writer";
    const double seconds = slow ? 1e9 : std::atof(argv[3]);
    const std::uint64_t end = now_ns() + static_cast<std::uint64_t>(seconds * 1e9);
    std::uint64_t id = static_cast<std::uint64_t>(getpid()) * 1000000;  // distinct per writer process
    while (now_ns() < end) {
      ++id;
      amc::shm::ScheduleMeta meta{id, now_ns(), 0.02, 250};
      writer.publish_with(
          meta,
          [&](std::uint32_t k, double* K, double* x) {
            for (int j = 0; j < 33; ++j) K[j] = amc::test::pattern_gain(id, k, j);
            for (int i = 0; i < 10; ++i) x[i] = amc::test::pattern_state(id, k, i);
            if (slow && k == 125) std::this_thread::sleep_for(std::chrono::milliseconds(2));
          },
          now_ns());
    }
    std::printf("published %llu\n", static_cast<unsigned long long>(writer.generation()));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "test_shm_peer: %s\n", e.what());
    return 1;
  }
  return 0;
}
