#include "amc/sim/simulator.hpp"

#include <cmath>
#include <numbers>

namespace amc::sim {

namespace {

using config::Bound;
using config::TableReader;

const auto finite = config::satisfies([](double v) { return std::isfinite(v); }, "must be finite");

}  // namespace

SimConfig read_sim_config(TableReader& root) {
  TableReader t = root.table("sim");
  SimConfig c;
  // Up to 10 ms: RK4 on the robots here (the ballbot's |lambda| ~ 4.3 1/s
  // upright) is accurate far beyond that, but the step is also the state
  // period of the port and the 200 Hz RT loop must see a fresh state every tick.
  c.step_s = t.required<double>("step_s", config::in_range(0.0, 0.01, Bound::exclusive));
  // One per input of the robot (checked when the simulator is made for it).
  c.input_noise_sigma = t.array<double>("input_noise_sigma", config::Length::between(1, 32), config::at_least(0.0), finite);
  c.seed = t.required<std::uint64_t>("seed");
  c.true_state_rate_hz = t.required<double>("true_state_rate_hz", config::greater_than(0.0), finite);
  if (c.true_state_rate_hz * c.step_s > 1.0 + 1e-12) {
    t.fail("true_state_rate_hz", "must be at most 1 / step_s = " + config::detail::format_value(1.0 / c.step_s) +
                                     " Hz (one sample per step at most)");
  }
  // Beyond 90 deg the body lies below the ball centre: no fall criterion means anything there.
  // Optional: the robot description has its own.
  if (const auto f = t.maybe<double>("fall_tilt_rad", config::in_range(0.0, std::numbers::pi / 2, Bound::exclusive,
                                                                       Bound::inclusive))) {
    c.fall_tilt_rad = *f;
  }
  if (auto limits = t.optional_table("push_limits")) {
    const auto positive = config::greater_than(0.0);
    PushLimits& l = c.push_limits;
    l.body_rate_rad_s = limits->optional<double>("body_rate_rad_s", l.body_rate_rad_s, positive, finite);
    l.force_n = limits->optional<double>("force_n", l.force_n, positive, finite);
    l.force_duration_s = limits->optional<double>("force_duration_s", l.force_duration_s, positive, finite);
    l.place_m = limits->optional<double>("place_m", l.place_m, positive, finite);
  }
  if (auto rt = t.optional_table("realtime")) {
    process::RealtimeRequest& r = c.realtime;
    r.lock_memory = rt->optional<bool>("lock_memory", r.lock_memory);
    r.fifo_priority = rt->optional<int>("fifo_priority", r.fifo_priority, config::in_range(0, 99));
    r.cpu = rt->optional<int>("cpu", r.cpu, config::at_least(-1));
  }
  return c;
}

SimConfig load_sim_config(const std::filesystem::path& file) { return config::load_file(file, read_sim_config); }

}  // namespace amc::sim
