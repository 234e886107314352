#include <catch2/catch.hpp>

#include <stdexcept>

#include "amc/monitor/rate_stats.hpp"

using amc::monitor::RateStatistics;

TEST_CASE("hz: a steady 5 ms period is 200 Hz with no spread") {
  RateStatistics r(10000);
  CHECK_FALSE(r.report());
  std::uint64_t t = 1'000'000'000ull;
  r.add(t);
  CHECK_FALSE(r.report());  // one arrival: no period yet
  for (int i = 0; i < 1000; ++i) r.add(t += 5'000'000);
  const auto rep = r.report();
  REQUIRE(rep);
  CHECK(rep->periods == 1000);
  CHECK(rep->rate_hz == Approx(200.0).epsilon(1e-12));
  CHECK(rep->min_s == Approx(0.005));
  CHECK(rep->max_s == Approx(0.005));
  CHECK(rep->mean_s == Approx(0.005));
  CHECK(rep->std_s == Approx(0.0).margin(1e-15));
  CHECK(r.arrivals() == 1001);
}

TEST_CASE("hz: alternating 4 and 6 ms periods: 200 Hz, std 1 ms, min 4 ms, max 6 ms") {
  RateStatistics r(10000);
  std::uint64_t t = 0;
  r.add(t);
  for (int i = 0; i < 500; ++i) {
    r.add(t += 4'000'000);
    r.add(t += 6'000'000);
  }
  const auto rep = r.report();
  REQUIRE(rep);
  CHECK(rep->rate_hz == Approx(200.0));
  CHECK(rep->mean_s == Approx(0.005));
  CHECK(rep->std_s == Approx(0.001));
  CHECK(rep->min_s == Approx(0.004));
  CHECK(rep->max_s == Approx(0.006));
}

TEST_CASE("hz: the window holds only the last N periods") {
  RateStatistics r(10);
  std::uint64_t t = 0;
  r.add(t);
  for (int i = 0; i < 100; ++i) r.add(t += 10'000'000);  // 100 Hz
  REQUIRE(r.report()->rate_hz == Approx(100.0));
  for (int i = 0; i < 9; ++i) r.add(t += 2'000'000);  // 500 Hz: 9 of the 10 periods
  auto rep = r.report();
  CHECK(rep->periods == 10);
  CHECK(rep->max_s == Approx(0.010));
  CHECK(rep->mean_s == Approx((9 * 0.002 + 0.010) / 10));
  r.add(t += 2'000'000);
  rep = r.report();
  CHECK(rep->rate_hz == Approx(500.0));
  CHECK(rep->max_s == Approx(0.002));
  CHECK(rep->line().find("average rate: 500.000") == 0);
}

TEST_CASE("hz: an arrival before the last one is ignored, a window of 0 is refused, silence is seen") {
  RateStatistics r(5);
  r.add(100);
  r.add(50);
  CHECK(r.arrivals() == 1);
  CHECK_FALSE(r.report());
  CHECK_FALSE(r.silent(100, 1.0));
  CHECK(r.silent(100 + 2'000'000'000ull, 1.0));
  CHECK_THROWS_AS(RateStatistics(0), std::invalid_argument);
}
