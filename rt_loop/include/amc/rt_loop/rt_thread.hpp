// The RT thread of amc-rt-loop: ticks a node on absolute CLOCK_MONOTONIC
// deadlines (SCHED_FIFO and locked memory where permitted), hands each
// tick's record to the non-RT thread through a lock-free ring, and its
// period statistics through a LatestValue. Nothing else: no DDS, no
// allocation, no lock, no I/O after the start.
#pragma once

#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <thread>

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

// run_rt_thread on a thread of its own, with the ring and the shared state:
// started at construction, stopped and joined by stop() or the destructor,
// so no way out of the shell leaves it ticking. The non-RT side pops the
// records and reads the statistics.
template <class Node>
class RtThread {
 public:
  using Record = typename Node::Record;

  RtThread(Node& node, double period_s, const process::RealtimeRequest& realtime, std::size_t ring_capacity = 1024)
      : ring_(ring_capacity),
        thread_([this, &node, period_s, realtime] { run_rt_thread(node, period_s, realtime, ring_, shared_); }) {}
  RtThread(const RtThread&) = delete;
  RtThread& operator=(const RtThread&) = delete;
  ~RtThread() { stop(); }

  // The oldest record not popped yet: false when there is none.
  bool pop(Record& r) { return ring_.pop(r); }
  // True when the thread published statistics since the last call: statistics() has them.
  bool update_statistics() { return shared_.statistics.update(); }
  const PeriodStatistics& statistics() const { return shared_.statistics.front(); }
  // Records the ring had no room for: the non-RT side did not pop them in time.
  std::uint64_t dropped() const { return shared_.dropped.load(std::memory_order_relaxed); }

  // Ends the ticks and waits for the thread; statistics() then counts every tick.
  void stop() {
    if (!thread_.joinable()) return;
    shared_.stop.store(true);
    thread_.join();
    shared_.statistics.update();
  }

 private:
  SpscRing<Record> ring_;
  RtThreadShared shared_;
  std::thread thread_;  // last: it starts once the ring and the shared state are made
};

}  // namespace amc::rt_loop
