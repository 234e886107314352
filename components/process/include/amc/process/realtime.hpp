// Clock and scheduling of the paced loops (amc-rt-loop, amc-sim): absolute
// deadlines on CLOCK_MONOTONIC, and real-time scheduling where the machine
// permits it. Without the permissions (no CAP_SYS_NICE, RLIMIT_RTPRIO 0, a
// container) the process runs on as a normal one and says so.
#pragma once

#include <cstdint>
#include <string>

namespace amc::process {

// CLOCK_MONOTONIC in nanoseconds (the stamp of every AMC message and shm
// slot), with the test offset of amc/common/clock.hpp.
std::uint64_t now_ns() noexcept;

// Sleeps until the absolute time deadline_ns on now_ns()'s clock
// (clock_nanosleep TIMER_ABSTIME, resumed after signals). Returns at once
// when the deadline has passed. Safe on the RT path: no allocation, no lock.
void sleep_until(std::uint64_t deadline_ns) noexcept;

struct RealtimeRequest {
  bool lock_memory = true;  // mlockall(MCL_CURRENT | MCL_FUTURE): no page faults later
  int fifo_priority = 0;    // SCHED_FIFO at this priority (1..99) for the calling thread; 0: stay SCHED_OTHER
  int cpu = -1;             // pin the calling thread to this CPU; -1: no pinning
  std::size_t prefault_stack_bytes = 256 * 1024;  // touched once so the RT thread's stack is resident
};

struct RealtimeReport {
  bool memory_locked = false;
  bool fifo = false;
  bool pinned = false;
  std::string summary;  // one line for the log: what was granted and what was refused, with why
};

// Applies what is permitted, never fails: each refusal is reported in summary.
RealtimeReport enter_realtime(const RealtimeRequest& request);

}  // namespace amc::process
