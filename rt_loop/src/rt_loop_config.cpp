#include "amc/rt_loop/rt_loop_config.hpp"

namespace amc::rt_loop {

RtLoopConfig read_rt_loop_config(config::TableReader& root) {
  using config::at_least;
  using config::greater_than;
  using config::in_range;
  RtLoopConfig c;
  {
    config::TableReader t = root.table("rt_loop");
    c.rate_hz = t.required<double>("rate_hz", in_range(1.0, 1000.0));
    c.controller.max_schedule_age_s =
        t.optional<double>("max_schedule_age_s", c.controller.max_schedule_age_s, greater_than(0.0));
    c.controller.writer_timeout_s =
        t.optional<double>("writer_timeout_s", c.controller.writer_timeout_s, greater_than(0.0));
    const std::string interp =
        t.optional<std::string>("interpolation", "linear", config::one_of({"linear", "zero_order_hold"}));
    c.interpolation = interp == "linear" ? shm::Interpolation::linear : shm::Interpolation::zero_order_hold;
    c.sensor_timeout_s = t.optional<double>("sensor_timeout_s", c.sensor_timeout_s, greater_than(0.0));
    if (c.sensor_timeout_s < c.period_s()) t.fail("sensor_timeout_s", "must be at least one tick period (1 / rate_hz)");
    c.status_rate_hz = t.optional<double>("status_rate_hz", c.status_rate_hz, in_range(0.1, 100.0));
  }
  if (root.contains("realtime")) {
    config::TableReader t = root.table("realtime");
    c.realtime.lock_memory = t.optional<bool>("lock_memory", true);
    c.realtime.fifo_priority = t.optional<int>("fifo_priority", 80, in_range(0, 99));
    c.realtime.cpu = t.optional<int>("cpu", -1, at_least(-1));
  } else {
    c.realtime.fifo_priority = 80;
  }
  if (root.contains("fallback")) {
    config::TableReader t = root.table("fallback");
    // > 0 refuses NaN too; inf is allowed and means no clipping.
    c.fallback_max_position_error_m =
        t.optional<double>("max_position_error_m", c.fallback_max_position_error_m, greater_than(0.0));
  }
  return c;
}

RtLoopConfig load_rt_loop_config(const std::filesystem::path& file) {
  return config::load_file(file, read_rt_loop_config);
}

}  // namespace amc::rt_loop
