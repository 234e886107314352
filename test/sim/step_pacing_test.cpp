// StepPacing: on time the loop sleeps until each state is valid; a little
// behind it publishes at once and catches up; far behind it drops the
// missed time and moves its base, so later steps fall on the new one.
#include <catch2/catch.hpp>

#include <cstdint>
#include <stdexcept>

#include "amc/sim/step_pacing.hpp"

using amc::sim::StepPacing;

namespace {
constexpr std::uint64_t kStart = 5'000'000'000ull;  // sim time 0 on the monotonic clock
constexpr std::uint64_t kMs = 1'000'000ull;
}  // namespace

TEST_CASE("StepPacing: on time, behind, far behind", "[sim][pacing]") {
  StepPacing p(kStart, 0.001, 0.1);  // 1 kHz, at most 100 ms made up
  CHECK(p.valid_ns(0) == kStart);

  // Step 1 done 0.3 ms after sim time 0: sleep until it is valid at 1 ms.
  StepPacing::Step s = p.after_step(1, kStart + 300'000);
  CHECK(s.valid_ns == kStart + kMs);
  CHECK(s.sleep);
  CHECK(s.skipped_steps == 0);
  // Done just after its own time, within a step: still on time (the sleep returns at once).
  s = p.after_step(2, kStart + 2 * kMs + 500'000);
  CHECK(s.sleep);

  // 50 ms late: published at once, made up back to back.
  s = p.after_step(3, kStart + 53 * kMs);
  CHECK(s.valid_ns == kStart + 3 * kMs);
  CHECK_FALSE(s.sleep);
  CHECK(s.skipped_steps == 0);
  CHECK(p.catch_up_steps() == 1);
  CHECK(p.skips() == 0);

  // 2.5 s late (a stopped process): the missed whole steps are dropped, the base moves.
  s = p.after_step(4, kStart + 4 * kMs + 2'500 * kMs + 300'000);
  CHECK_FALSE(s.sleep);
  CHECK(s.skipped_steps == 2500);
  CHECK(s.valid_ns == kStart + 2504 * kMs);
  CHECK(p.skips() == 1);
  CHECK(p.skipped_steps() == 2500);
  CHECK(p.catch_up_steps() == 1);
  CHECK(p.describe(s, 0.004) ==
        "fell 2.5 s behind the clock at t = 0.004 s: skipped instead of made up (1 times so far)");
  // The next step falls on the new base: on time again.
  CHECK(p.valid_ns(5) == kStart + 2505 * kMs);
  s = p.after_step(5, kStart + 2504 * kMs + 600'000);
  CHECK(s.sleep);
  CHECK(s.valid_ns == kStart + 2505 * kMs);

  // Another skip adds up.
  s = p.after_step(6, kStart + 2506 * kMs + 200 * kMs);
  CHECK(s.skipped_steps == 200);
  CHECK(p.skips() == 2);
  CHECK(p.skipped_steps() == 2700);
}

TEST_CASE("StepPacing: the boundary of a skip is max_catch_up_s, a step must be one", "[sim][pacing]") {
  StepPacing p(kStart, 0.002, 0.1);
  // Exactly 100 ms late is made up; beyond it, skipped.
  CHECK(p.after_step(1, kStart + 2 * kMs + 100 * kMs).skipped_steps == 0);
  CHECK(p.catch_up_steps() == 1);
  CHECK(p.after_step(2, kStart + 4 * kMs + 100 * kMs + 1).skipped_steps == 50);
  CHECK_THROWS_AS(StepPacing(kStart, 0.0, 0.1), std::invalid_argument);
  CHECK_THROWS_AS(StepPacing(kStart, -0.001, 0.1), std::invalid_argument);
}
