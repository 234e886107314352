#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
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
  CHECK(c.fallback_max_position_error_m == 0.5);
}

TEST_CASE("rt_loop.toml: bad files are refused with their position") {
  CHECK_THAT(error_of("rate_too_high.toml"), Catch::Contains("rate_too_high.toml:2:11: rt_loop.rate_hz:"));
  CHECK_THAT(error_of("sensor_timeout_short.toml"),
             Catch::Contains("sensor_timeout_short.toml:3:20: rt_loop.sensor_timeout_s: must be at least one tick period"));
  CHECK_THAT(error_of("unknown_realtime_key.toml"), Catch::Contains("unknown_realtime_key.toml:5:13: realtime.fifo_prio: unknown key"));
  CHECK_THAT(error_of("fallback_limit_zero.toml"),
             Catch::Contains("fallback_limit_zero.toml:5:24: fallback.max_position_error_m: must be > 0, got 0"));
  CHECK_THAT(error_of("fallback_limit_nan.toml"),
             Catch::Contains("fallback_limit_nan.toml:5:24: fallback.max_position_error_m: must be a number, got nan"));
  CHECK_THAT(error_of("fallback_unknown_key.toml"),
             Catch::Contains("fallback_unknown_key.toml:5:22: fallback.max_position_error: unknown key"));
}

TEST_CASE("rt_loop.toml: without [fallback] the default limit, inf turns the clipping off") {
  const auto file = std::filesystem::temp_directory_path() / ("amc_rt_loop_fallback_" + std::to_string(getpid()) + ".toml");
  auto load = [&](const char* text) {
    std::ofstream(file) << text;
    const RtLoopConfig c = load_rt_loop_config(file);
    std::filesystem::remove(file);
    return c;
  };
  CHECK(load("[rt_loop]\nrate_hz = 200\n").fallback_max_position_error_m == RtLoopConfig{}.fallback_max_position_error_m);
  CHECK(std::isinf(load("[rt_loop]\nrate_hz = 200\n[fallback]\nmax_position_error_m = inf\n").fallback_max_position_error_m));
}
