#include <catch2/catch.hpp>

#include "amc/rt_loop/period_statistics.hpp"

using amc::rt_loop::PeriodStatistics;

TEST_CASE("period statistics: quantiles within a bin, overruns and the overflow bin", "[rt_loop]") {
  PeriodStatistics s(10.0);
  CHECK(s.quantile_us(0.99) == 0);
  for (int i = 0; i < 98; ++i) s.record(3'000, false);   // 3 us: bin [0, 10)
  s.record(55'000, false);                                 // 55 us: bin [50, 60)
  s.record(2'500'000, true);                               // 2.5 ms: the overflow bin, an overrun
  CHECK(s.ticks() == 100);
  CHECK(s.overruns() == 1);
  CHECK(s.quantile_us(0.5) == 10.0);
  CHECK(s.quantile_us(0.98) == 10.0);
  CHECK(s.quantile_us(0.99) == 60.0);
  CHECK(s.quantile_us(1.0) == Approx(2500.0));
  CHECK(s.max_us() == Approx(2500.0));
  CHECK(s.histogram()[0] == 98);
  CHECK(s.histogram()[5] == 1);
  CHECK(s.histogram()[PeriodStatistics::kBins - 1] == 1);
}
