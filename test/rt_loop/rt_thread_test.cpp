// RtThread: the RT thread's ticks reach the non-RT side as records, or are
// counted as dropped when the ring is full; its statistics count every tick
// once it has stopped, and it stops at destruction too.
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>

#include "amc/rt_loop/rt_thread.hpp"

namespace {

// What run_rt_thread needs of a node: a tick that makes a record, and its count.
struct CountingNode {
  struct Record {
    std::uint64_t tick = 0;
    std::uint64_t now_ns = 0;
    std::int64_t period_error_ns = 0;
    bool overrun = false;
  };
  std::atomic<std::uint64_t> ticked{0};
  Record tick(std::uint64_t now_ns) noexcept { return {ticked.fetch_add(1) + 1, now_ns, 0, false}; }
  std::uint64_t ticks() const noexcept { return ticked.load(); }
};

amc::process::RealtimeRequest no_realtime() {
  amc::process::RealtimeRequest r;
  r.lock_memory = false;  // a test must not lock the test runner's memory
  r.prefault_stack_bytes = 0;
  return r;
}

}  // namespace

TEST_CASE("RtThread: every tick is popped in order or counted as dropped, stop() waits for the last",
          "[rt_loop][thread]") {
  CountingNode node;
  amc::rt_loop::RtThread<CountingNode> rt(node, 0.001, no_realtime(), 8);  // 1 kHz, room for 8 records
  CountingNode::Record r;
  std::uint64_t popped = 0, last = 0;
  // Popped as they come for 50 ms, then left alone for 50 ms: the ring fills and drops.
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(50);
  while (std::chrono::steady_clock::now() < until) {
    while (rt.pop(r)) {
      CHECK(r.tick > last);  // in order
      last = r.tick;
      ++popped;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  rt.stop();
  const std::uint64_t ticks = node.ticks();
  while (rt.pop(r)) ++popped;
  CHECK(ticks >= 20);  // a loaded machine may miss deadlines, not whole tens of milliseconds
  CHECK(rt.dropped() > 0);
  CHECK(popped + rt.dropped() == ticks);
  CHECK(rt.statistics().ticks() == ticks);
  rt.stop();  // again: nothing
  CHECK(node.ticks() == ticks);
}

TEST_CASE("RtThread: the destructor stops the ticks", "[rt_loop][thread]") {
  CountingNode node;
  {
    amc::rt_loop::RtThread<CountingNode> rt(node, 0.001, no_realtime());
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const std::uint64_t ticks = node.ticks();
  std::this_thread::sleep_for(std::chrono::milliseconds(10));
  CHECK(node.ticks() == ticks);
}
