#include <catch2/catch.hpp>

#include <string>

#include "amc/rt_loop/rt_loop_config.hpp"
#include "config_error.hpp"

using namespace amc::rt_loop;

namespace {
const std::string dir = std::string(AMC_SOURCE_DIR) + "/test/rt_loop/bad/";
std::string error_of(const char* file) {
  return amc::test::error_of([&] { load_rt_loop_config(dir + file); });
}
}  // namespace

TEST_CASE("rt_loop.toml: the shipped file loads with the documented values") {
  const RtLoopConfig c = load_rt_loop_config(std::string(AMC_SOURCE_DIR) + "/config/rt_loop.toml");
  CHECK(c.rate_hz == 200);
  CHECK(c.period_s() == Approx(0.005));
  CHECK(c.controller.max_schedule_age_s == 0.1);
  CHECK(c.controller.writer_timeout_s == 0.1);
  CHECK(c.interpolation == amc::shm::Interpolation::linear);
  CHECK(c.sensor_timeout_s == 0.02);
  CHECK(c.realtime.lock_memory);
  CHECK(c.realtime.fifo_priority == 80);
  CHECK(c.realtime.cpu == -1);
}

TEST_CASE("rt_loop.toml: bad files are refused with their position") {
  CHECK_THAT(error_of("rate_too_high.toml"), Catch::Contains("rate_too_high.toml:2:11: rt_loop.rate_hz:"));
  CHECK_THAT(error_of("sensor_timeout_short.toml"),
             Catch::Contains("sensor_timeout_short.toml:3:20: rt_loop.sensor_timeout_s: must be at least one tick period"));
  CHECK_THAT(error_of("unknown_realtime_key.toml"), Catch::Contains("unknown_realtime_key.toml:5:13: realtime.fifo_prio: unknown key"));
}
