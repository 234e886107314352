// One tick of the feedback loop with its I/O, still free of clock and
// threads: read the sensor state from the hardware port, the schedule step
// in force from shared memory, run the controller, write the torques, and
// describe what happened in a TickRecord for the publishing thread.
// Wait-free, no allocation, no lock, no exception: this is the RT path.
#pragma once

#include <cstdint>

#include "amc/control/controller.hpp"
#include "amc/rt_loop/reader_handover.hpp"
#include "amc/shm/gain_schedule.hpp"
#include "amc/shm/hardware_port.hpp"

namespace amc::rt_loop {

template <int NX, int NU>
struct TickRecord {
  std::uint64_t tick = 0;
  std::uint64_t now_ns = 0;          // when the tick ran (CLOCK_MONOTONIC)
  std::int64_t period_error_ns = 0;  // start minus deadline (filled by the caller that knows the deadline)
  bool overrun = false;
  std::uint64_t state_stamp_ns = 0;  // when the sensor state was valid (0: none)
  double x[NX] = {};
  double u[NU] = {};
  control::Mode mode = control::Mode::hold;
  control::Fallback fallback = control::Fallback::none;
  bool saturated = false;
  std::uint64_t schedule_id = 0;
  double schedule_age_s = -1;
};

template <int NX, int NU>
class FeedbackLoop {
 public:
  using Controller = control::RtController<NX, NU>;
  using Port = shm::HardwarePort<NX, NU>;
  using Reader = shm::GainScheduleReader<NX, NU>;
  using Record = TickRecord<NX, NU>;

  FeedbackLoop(Controller& controller, Port& port, ReaderHandover<Reader>& schedules, double sensor_timeout_s)
      : controller_(controller), port_(port), schedules_(schedules),
        sensor_timeout_ns_(static_cast<std::uint64_t>(sensor_timeout_s * 1e9)) {}

  Record tick(std::uint64_t now_ns) noexcept {
    Record r;
    r.tick = ++ticks_;
    r.now_ns = now_ns;
    typename Port::State x;
    std::uint64_t stamp = 0;
    const shm::PortRead got = port_.read_state(x, stamp);
    typename Controller::Tick t;
    // A reading from the future (clock mismatch) is as unusable as an old one.
    const std::int64_t age_ns = static_cast<std::int64_t>(now_ns - stamp);
    const std::int64_t limit = static_cast<std::int64_t>(sensor_timeout_ns_);
    const bool fresh = got != shm::PortRead::none && age_ns <= limit && age_ns >= -limit;
    if (!fresh) {
      t = controller_.tick_without_state();
    } else {
      Reader* reader = schedules_.acquire();
      shm::ReadStatus status = shm::ReadStatus::no_schedule;
      std::uint64_t silent_ns = 0;
      if (reader) {
        status = reader->read(now_ns, sample_);
        silent_ns = reader->heartbeat_age_ns(now_ns);
      }
      t = controller_.tick(now_ns, x, status, sample_, silent_ns);
      r.state_stamp_ns = stamp;
      for (int i = 0; i < NX; ++i) r.x[i] = x[i];
    }
    port_.write_command(now_ns, t.u);
    for (int i = 0; i < NU; ++i) r.u[i] = t.u[i];
    r.mode = t.mode;
    r.fallback = t.fallback;
    r.saturated = t.saturated;
    r.schedule_id = t.schedule_id;
    r.schedule_age_s = t.schedule_age_s;
    return r;
  }

  std::uint64_t ticks() const noexcept { return ticks_; }

 private:
  Controller& controller_;
  Port& port_;
  ReaderHandover<Reader>& schedules_;
  std::uint64_t sensor_timeout_ns_;
  shm::ScheduleSample<NX, NU> sample_;
  std::uint64_t ticks_ = 0;
};

}  // namespace amc::rt_loop
