// The RT thread of amc-rt-loop: ticks a node on absolute CLOCK_MONOTONIC
// deadlines (SCHED_FIFO and locked memory where permitted), hands each
// tick's record to the non-RT thread through a lock-free ring, and its
// period statistics through a LatestValue. Nothing else: no DDS, no
// allocation, no lock, no I/O after the start.
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>

#include "amc/common/latest_value.hpp"
#include "amc/common/log.hpp"
#include "amc/common/spsc_ring.hpp"
#include "amc/process/realtime.hpp"
#include "amc/rt_loop/period_statistics.hpp"

namespace amc::rt_loop {

struct RtThreadShared {
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> dropped{0};  // records the non-RT thread did not take in time
  LatestValue<PeriodStatistics> statistics{PeriodStatistics(20.0)};
};

template <class Node>
void run_rt_thread(Node& node, double period_s, const process::RealtimeRequest& realtime,
                   SpscRing<typename Node::Record>& ring, RtThreadShared& shared) {
  const process::RealtimeReport rt = process::enter_realtime(realtime);
  log::info(rt.summary);  // before the first tick
  PeriodStatistics stats(20.0);
  const auto period = static_cast<std::uint64_t>(std::llround(period_s * 1e9));
  std::uint64_t deadline = process::now_ns() + period;
  while (!shared.stop.load(std::memory_order_relaxed)) {
    process::sleep_until(deadline);
    const std::uint64_t now = process::now_ns();
    const auto error = static_cast<std::int64_t>(now - deadline);
    const bool overrun = error >= static_cast<std::int64_t>(period);
    typename Node::Record r = node.tick(now);
    r.period_error_ns = error;
    r.overrun = overrun;
    stats.record(error, overrun);
    if (!ring.push(r)) shared.dropped.fetch_add(1, std::memory_order_relaxed);
    if (node.ticks() % 16 == 0) shared.statistics.publish(stats);
    // After an overrun the missed deadlines are skipped, not made up in a burst.
    deadline = overrun ? now + period : deadline + period;
  }
  shared.statistics.publish(stats);
}

}  // namespace amc::rt_loop
