// amc-bench-shm: the cost of the shared-memory gain schedule.
// Prints the median and p99 of one reader copy of one step (nx=10, nu=3,
// zero-order hold and interpolated) and of one full publish of a 250-step
// schedule, each timed individually with CLOCK_MONOTONIC over many repetitions.
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "amc/shm/gain_schedule.hpp"

namespace {

std::uint64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::uint64_t(ts.tv_sec) * 1000000000ull + std::uint64_t(ts.tv_nsec);
}

struct Stats {
  double median, p99;
};

Stats stats(std::vector<double>& v) {
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v[std::min(v.size() - 1, v.size() * 99 / 100)]};
}

// The clock's own cost, subtracted from single-call timings.
double clock_overhead_ns() {
  std::vector<double> v(100000);
  for (auto& d : v) {
    const std::uint64_t a = now_ns();
    const std::uint64_t b = now_ns();
    d = double(b - a);
  }
  return stats(v).median;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1) {
    std::printf("usage: %s\n  times one gain-schedule step read (nx=10, nu=3) and one 250-step publish\n", argv[0]);
    return std::strcmp(argv[1], "--help") == 0 ? 0 : 2;
  }
  const std::string name = "/amc_bench_" + std::to_string(getpid());
  constexpr std::uint32_t kSteps = 250;
  amc::shm::GainScheduleWriter writer(name, {10, 3, kSteps});
  std::vector<double> gains(kSteps * 33), states(kSteps * 10);
  for (std::size_t i = 0; i < gains.size(); ++i) gains[i] = 0.001 * double(i);
  for (std::size_t i = 0; i < states.size(); ++i) states[i] = -0.001 * double(i);
  const std::uint64_t t0 = now_ns();
  writer.publish({1, t0, 0.02, kSteps}, gains.data(), states.data(), t0);

  const double overhead = clock_overhead_ns();
  constexpr int kReps = 200000;
  std::printf("amc-bench-shm: gain schedule nx=10 nu=3, %u steps; clock overhead %.0f ns subtracted\n", kSteps,
              overhead);
  std::printf("%-36s %12s %12s\n", "operation", "median ns", "p99 ns");
  volatile double sink = 0;  // keeps the reads observable
  for (auto mode : {amc::shm::Interpolation::zero_order_hold, amc::shm::Interpolation::linear}) {
    amc::shm::GainScheduleReader<10, 3> reader(name, mode);
    amc::shm::ScheduleSample<10, 3> s;
    std::vector<double> v(kReps);
    for (int i = 0; i < kReps; ++i) {
      const std::uint64_t t = t0 + std::uint64_t(i % 4000) * 1'000'000;  // walk through the schedule
      const std::uint64_t a = now_ns();
      reader.read(t, s);
      const std::uint64_t b = now_ns();
      sink = sink + s.K(0, 0);
      v[i] = double(b - a) - overhead;
    }
    const Stats st = stats(v);
    std::printf("%-36s %12.1f %12.1f\n",
                mode == amc::shm::Interpolation::linear ? "read one step (linear interpolation)"
                                                        : "read one step (zero-order hold)",
                st.median, st.p99);
  }
  std::vector<double> v(2000);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::uint64_t a = now_ns();
    writer.publish({i + 2, a, 0.02, kSteps}, gains.data(), states.data(), a);
    const std::uint64_t b = now_ns();
    v[i] = double(b - a) - overhead;
  }
  const Stats st = stats(v);
  std::printf("%-36s %12.1f %12.1f\n", "publish 250-step schedule", st.median, st.p99);
  return 0;
}
