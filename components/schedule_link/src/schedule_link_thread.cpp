#include "amc/schedule_link/schedule_link_thread.hpp"

#include <cmath>

#include "amc/common/log.hpp"
#include "amc/process/realtime.hpp"

namespace amc::schedule_link {

ScheduleLinkThread::ScheduleLinkThread(dds::Participant& participant, const ReceiverConfig& config,
                                       const std::string& segment_name, double status_period_s)
    : reader_(participant.sample_reader(dds::topics::gain_schedule, dds::ReaderHistory::keep_all)),
      status_writer_(participant.writer(dds::topics::schedule_link_status)),
      receiver_(config),
      segment_(segment_name, shm::GainScheduleGeometry{static_cast<std::uint32_t>(config.nx),
                                                       static_cast<std::uint32_t>(config.nu), config.capacity}),
      status_period_ns_(static_cast<std::uint64_t>(std::llround(status_period_s * 1e9))),
      thread_([this] { run(); }) {}

ScheduleLinkThread::~ScheduleLinkThread() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void ScheduleLinkThread::run() noexcept {
  msg::GainSchedule m;
  msg::ScheduleLinkStatus status;
  std::uint64_t next_status_ns = process::now_ns() + status_period_ns_;
  std::uint64_t refusals_logged = 0;
  bool short_logged = false;
  while (!stop_.load(std::memory_order_relaxed)) {
    std::uint64_t now = process::now_ns();
    while (reader_.take(m)) {
      now = process::now_ns();
      if (receiver_.on_arrival(m, now) == Arrival::refused) {
        if (refusals_logged++ < 10) log::warn("schedule ", m.solve_seq(), " refused: ", receiver_.last_refusal());
        continue;
      }
      segment_.beat(now);  // the MPC is there
      const double covers_s = m.step_s() * static_cast<double>(m.steps());
      if (!short_logged && covers_s < receiver_.config().max_age_s) {
        short_logged = true;
        log::warn("schedules cover ", covers_s, " s, less than the age limit of ", receiver_.config().max_age_s,
                  " s: the loop falls back when one ends ([gains] send_s of the MPC's system file)");
      }
    }
    while (const auto* p = receiver_.next_due(now)) {
      segment_.publish(p->meta, p->gains.data(), p->states.data(), now);
      receiver_.applied(now);
    }
    if (now >= next_status_ns) {
      next_status_ns = now + status_period_ns_;
      receiver_.fill_status(now, status);
      status_writer_.write(status);
    }
    process::sleep_until(now + 200'000);
  }
}

}  // namespace amc::schedule_link
