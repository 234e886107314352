// amc-rt-loop's settings (config/rt_loop.toml): tick rate, when a schedule
// stops being usable, how stale a sensor reading may be, and the real-time
// scheduling it asks for, the LQR fallback's position limit.
#pragma once

#include <filesystem>

#include "amc/config/reader.hpp"
#include "amc/process/realtime.hpp"
#include "amc/control/controller.hpp"
#include "amc/shm/gain_schedule.hpp"

namespace amc::rt_loop {

struct RtLoopConfig {
  double rate_hz = 200;                 // tick rate: 200 Hz as in the paper, at most 1 kHz
  control::ControllerSettings controller;        // max_schedule_age_s, writer_timeout_s
  shm::Interpolation interpolation = shm::Interpolation::linear;
  double sensor_timeout_s = 0.02;       // a state older than this: hold (zero torque)
  double status_rate_hz = 2;            // RtLoopStatus and ComponentStatus
  process::RealtimeRequest realtime;    // lock_memory, fifo_priority, cpu
  // [fallback]: the LQR fallback acts on at most this ball-position error (m);
  // a goal farther away is approached as if it were this far. Infinity: plain LQR.
  double fallback_max_position_error_m = 0.5;

  double period_s() const { return 1.0 / rate_hz; }
};

RtLoopConfig read_rt_loop_config(config::TableReader& root);
RtLoopConfig load_rt_loop_config(const std::filesystem::path& file);

}  // namespace amc::rt_loop
