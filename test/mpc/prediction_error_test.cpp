// PredictionErrorTracker: the state at a schedule's start interpolated from
// the measurements around it, both errors, each schedule reported once.
#include <catch2/catch.hpp>

#include "amc/mpc/prediction_error.hpp"

using amc::mpc::PredictionError;
using Tracker = amc::mpc::PredictionErrorTracker<2>;
using V = Eigen::Vector2d;

namespace {
constexpr std::uint64_t kTrackerMs = 1'000'000ull;
constexpr std::uint64_t kTrackerT0 = 7'000'000'000'000ull;
}  // namespace

TEST_CASE("the state at the start is interpolated between the measurements around it", "[mpc][prediction_error]") {
  Tracker tracker;
  tracker.feed(kTrackerT0, V(0.0, 1.0));  // x_m, measured at t_m = kTrackerT0
  // Schedule 5 starts at t_m + 7 ms, predicted there as (0.7, 1.0).
  tracker.expect(5, kTrackerT0 + 7 * kTrackerMs, kTrackerT0, V(0.7, 1.0), V(0.0, 1.0));
  tracker.feed(kTrackerT0 + 5 * kTrackerMs, V(0.5, 1.0));
  PredictionError e;
  CHECK_FALSE(tracker.take(e));  // no measurement at or after the start yet
  CHECK(tracker.pending() == 1);
  tracker.feed(kTrackerT0 + 10 * kTrackerMs, V(2.5, 3.0));
  // x(7 ms) = 0.6 x(5 ms) + 0.4 x(10 ms) = (1.3, 1.8).
  REQUIRE(tracker.take(e));
  CHECK(e.seq == 5);
  CHECK(e.start_ns == kTrackerT0 + 7 * kTrackerMs);
  CHECK(e.error == Approx((V(0.7, 1.0) - V(1.3, 1.8)).norm()).epsilon(1e-12));
  CHECK(e.error_without == Approx((V(0.0, 1.0) - V(1.3, 1.8)).norm()).epsilon(1e-12));
  // Once only: more states do not report it again.
  tracker.feed(kTrackerT0 + 15 * kTrackerMs, V(9.0, 9.0));
  tracker.feed(kTrackerT0 + 20 * kTrackerMs, V(9.0, 9.0));
  CHECK_FALSE(tracker.take(e));
  CHECK(tracker.pending() == 0);
}

TEST_CASE("the measurement a prediction started from brackets the start when no later one came before it",
          "[mpc][prediction_error]") {
  Tracker tracker;
  tracker.feed(kTrackerT0 - 5 * kTrackerMs, V(-100.0, -100.0));  // older than t_m: not a neighbour of the start
  tracker.expect(1, kTrackerT0 + 2 * kTrackerMs, kTrackerT0, V(0.3, 0.0), V(0.0, 0.0));
  tracker.feed(kTrackerT0 + 4 * kTrackerMs, V(1.0, 2.0));
  PredictionError e;
  REQUIRE(tracker.take(e));
  // x(2 ms) = 0.5 x_m + 0.5 x(4 ms) = (0.5, 1.0)
  CHECK(e.error == Approx((V(0.3, 0.0) - V(0.5, 1.0)).norm()).epsilon(1e-12));
  CHECK(e.error_without == Approx(V(0.5, 1.0).norm()).epsilon(1e-12));
}

TEST_CASE("a start exactly on a measurement uses it, delta = 0 resolves at once with zero errors",
          "[mpc][prediction_error]") {
  Tracker tracker;
  tracker.feed(kTrackerT0, V(1.0, 2.0));
  tracker.expect(1, kTrackerT0, kTrackerT0, V(1.0, 2.0), V(1.0, 2.0));  // no prediction
  PredictionError e;
  REQUIRE(tracker.take(e));
  CHECK(e.error == 0.0);
  CHECK(e.error_without == 0.0);
  tracker.expect(2, kTrackerT0 + 5 * kTrackerMs, kTrackerT0, V(2.0, 2.0), V(1.0, 2.0));
  tracker.feed(kTrackerT0 + 5 * kTrackerMs, V(2.0, 3.0));
  REQUIRE(tracker.take(e));
  CHECK(e.seq == 2);
  CHECK(e.error == Approx(1.0).epsilon(1e-12));
  CHECK(e.error_without == Approx(std::sqrt(2.0)).epsilon(1e-12));
}

TEST_CASE("several schedules resolve in order, stale and duplicate states are ignored", "[mpc][prediction_error]") {
  Tracker tracker;
  tracker.feed(kTrackerT0, V(0, 0));
  tracker.expect(1, kTrackerT0 + 1 * kTrackerMs, kTrackerT0, V(1, 0), V(0, 0));
  tracker.expect(2, kTrackerT0 + 3 * kTrackerMs, kTrackerT0, V(3, 0), V(0, 0));
  tracker.feed(kTrackerT0, V(50, 50));               // a duplicate stamp: ignored
  tracker.feed(kTrackerT0 - kTrackerMs, V(50, 50));         // older: ignored
  tracker.feed(kTrackerT0 + 4 * kTrackerMs, V(4, 0));       // x(t) = t in ms along the first axis
  PredictionError a, b, c;
  REQUIRE(tracker.take(a));
  REQUIRE(tracker.take(b));
  CHECK_FALSE(tracker.take(c));
  CHECK(a.seq == 1);
  CHECK(b.seq == 2);
  CHECK(a.error == Approx(0.0).margin(1e-12));
  CHECK(b.error == Approx(0.0).margin(1e-12));
  CHECK(a.error_without == Approx(1.0).epsilon(1e-12));
  CHECK(b.error_without == Approx(3.0).epsilon(1e-12));
}

TEST_CASE("the buffers are bounded: the oldest is dropped", "[mpc][prediction_error]") {
  Tracker tracker(3);
  for (std::uint64_t i = 1; i <= 5; ++i) tracker.expect(i, kTrackerT0 + i * kTrackerMs, kTrackerT0, V(0, 0), V(0, 0));
  CHECK(tracker.pending() == 3);
  CHECK(tracker.dropped() == 2);
  tracker.feed(kTrackerT0, V(0, 0));
  tracker.feed(kTrackerT0 + 10 * kTrackerMs, V(0, 0));
  PredictionError e;
  REQUIRE(tracker.take(e));
  CHECK(e.seq == 3);  // 1 and 2 were dropped unresolved
  CHECK_THROWS_AS(Tracker(0), std::invalid_argument);
}
