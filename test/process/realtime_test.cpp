#include <catch2/catch.hpp>

#include "amc/process/realtime.hpp"

using namespace amc::process;

TEST_CASE("sleep_until: never returns before its absolute deadline") {
  for (int i = 0; i < 20; ++i) {
    const std::uint64_t deadline = now_ns() + 200'000;  // 0.2 ms ahead
    sleep_until(deadline);
    CHECK(now_ns() >= deadline);
  }
  const std::uint64_t before = now_ns();
  sleep_until(before - 1'000'000'000ull);  // long past: returns at once (bounded loosely: no timing test)
  CHECK(now_ns() - before < 500'000'000ull);
}

TEST_CASE("enter_realtime: reports what was asked and nothing more") {
  RealtimeRequest none;
  none.lock_memory = false;
  const RealtimeReport r = enter_realtime(none);
  CHECK_FALSE(r.memory_locked);
  CHECK_FALSE(r.fifo);
  CHECK_FALSE(r.pinned);
  CHECK(r.summary == "real time: nothing granted");

  RealtimeRequest pin;
  pin.lock_memory = false;
  pin.cpu = 0;
  const RealtimeReport p = enter_realtime(pin);
  // Either granted or refused with a reason, never silent.
  CHECK((p.pinned ? p.summary.find("pinned to CPU 0") : p.summary.find("refused: CPU 0")) != std::string::npos);
}
