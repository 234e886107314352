// The clock every AMC process stamps with: CLOCK_MONOTONIC in nanoseconds,
// plus an offset that is zero unless a test sets it. Each host has its own
// monotonic clock; a planner process started with --clock-offset-s reads
// its clock shifted, to prove that nothing that crosses hosts assumes the
// two clocks agree (every time that does is in the robot's clock).
#pragma once

#include <cstdint>

namespace amc {

// CLOCK_MONOTONIC + the process's test offset, in ns. Lock-free, no allocation.
std::uint64_t monotonic_ns() noexcept;

// Sets the offset monotonic_ns() adds (a test option; once, at start-up,
// before any thread reads the clock).
void set_clock_offset_ns(std::int64_t offset_ns) noexcept;
std::int64_t clock_offset_ns() noexcept;

}  // namespace amc
