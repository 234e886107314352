// The receiving end of the schedule link on a thread of its own, for the
// process on the robot's host (amc-rt-loop): polls mpc/gain_schedule every
// 0.2 ms, gives each message to a ScheduleReceiver, writes each schedule due
// into the local segment (created here) and beats it at every arrival, as
// the MPC does on one host; publishes the link's ScheduleLinkStatus once
// per status period. Never on the RT thread: it takes DDS samples and logs.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "amc/dds/participant.hpp"
#include "amc/schedule_link/schedule_receiver.hpp"
#include "amc/shm/gain_schedule.hpp"

namespace amc::schedule_link {

class ScheduleLinkThread {
 public:
  // Creates the segment `segment_name` (nx, nu, capacity of `config`), the
  // reader and the status writer, then starts the thread. Throws what they throw.
  ScheduleLinkThread(dds::Participant& participant, const ReceiverConfig& config, const std::string& segment_name,
                     double status_period_s);
  ~ScheduleLinkThread();  // stops and joins
  ScheduleLinkThread(const ScheduleLinkThread&) = delete;
  ScheduleLinkThread& operator=(const ScheduleLinkThread&) = delete;

 private:
  void run() noexcept;

  dds::SampleReader<msg::GainSchedule> reader_;
  dds::Writer<msg::ScheduleLinkStatus> status_writer_;
  ScheduleReceiver receiver_;
  shm::GainScheduleWriter segment_;
  std::uint64_t status_period_ns_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace amc::schedule_link
