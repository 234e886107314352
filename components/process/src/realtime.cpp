#include "amc/process/realtime.hpp"

#include "amc/common/clock.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <cerrno>
#include <cstring>

namespace amc::process {

std::uint64_t now_ns() noexcept { return amc::monotonic_ns(); }

void sleep_until(std::uint64_t deadline_ns) noexcept {
  deadline_ns -= static_cast<std::uint64_t>(amc::clock_offset_ns());  // back to the kernel's clock
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000ull);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000ull);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

namespace {
// Touches a stack region once so that later calls do not page-fault into it.
__attribute__((noinline)) void prefault_stack(std::size_t bytes) {
  if (bytes == 0) return;
  volatile unsigned char* region = static_cast<volatile unsigned char*>(__builtin_alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += 4096) region[i] = 0;
}
}  // namespace

RealtimeReport enter_realtime(const RealtimeRequest& request) {
  RealtimeReport r;
  std::string granted, refused;
  auto add = [](std::string& list, const std::string& item) { list += (list.empty() ? "" : ", ") + item; };
  if (request.lock_memory) {
    if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.memory_locked = true;
      add(granted, "memory locked");
    } else {
      add(refused, std::string("mlockall: ") + std::strerror(errno));
    }
    prefault_stack(request.prefault_stack_bytes);
  }
  if (request.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(request.cpu, &set);
    const int rc = ::pthread_setaffinity_np(::pthread_self(), sizeof set, &set);
    if (rc == 0) {
      r.pinned = true;
      add(granted, "pinned to CPU " + std::to_string(request.cpu));
    } else {
      add(refused, "CPU " + std::to_string(request.cpu) + ": " + std::strerror(rc));
    }
  }
  if (request.fifo_priority > 0) {
    sched_param p{};
    p.sched_priority = request.fifo_priority;
    const int rc = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &p);
    if (rc == 0) {
      r.fifo = true;
      add(granted, "SCHED_FIFO priority " + std::to_string(request.fifo_priority));
    } else {
      add(refused, "SCHED_FIFO " + std::to_string(request.fifo_priority) + ": " + std::strerror(rc));
    }
  }
  r.summary = "real time: " + (granted.empty() ? std::string("nothing granted") : granted);
  if (!refused.empty()) r.summary += "; refused: " + refused + " (running without)";
  return r;
}

}  // namespace amc::process
