// config/rt_loop.toml: the tick rate, staleness limits, real-time requests.
#include <cmath>

#include "amc/rt_loop/rt_loop_config.hpp"
#include "config_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace amc;
  return fuzz::fuzz_config_file(
      "", data, size, [](const auto& path, const auto&) { return rt_loop::load_rt_loop_config(path); },
      [](const rt_loop::RtLoopConfig& c) {
        fuzz::require(fuzz::finite_positive(c.rate_hz) && fuzz::finite_positive(c.period_s()),
                      "a tick rate that is not positive");
        fuzz::require(fuzz::finite_positive(c.controller.max_schedule_age_s) &&
                          fuzz::finite_positive(c.controller.writer_timeout_s) &&
                          fuzz::finite_positive(c.sensor_timeout_s) && fuzz::finite_positive(c.status_rate_hz),
                      "a time limit that is not positive");
        fuzz::require(c.fallback_max_position_error_m > 0, "a fallback limit that is not positive");
      });
}
