// The schedule link's message translation and its receiver: what crosses,
// what is refused, and the order the robot's segment gets schedules in.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "amc/schedule_link/schedule_message.hpp"
#include "amc/schedule_link/schedule_receiver.hpp"

using namespace amc;
using namespace amc::schedule_link;

namespace {

constexpr int nx = 10, nu = 3, words = nu * (nx + 1);
constexpr std::uint64_t ms = 1'000'000;
constexpr std::uint64_t t0 = 1'000'000'000'000ull;  // the robot's clock at the test's start

// A 150-step schedule whose values say which solve and step they belong to.
struct Source {
  std::vector<double> gains = std::vector<double>(150 * words), states = std::vector<double>(150 * nx);
  shm::ScheduleMeta meta{0, 0, 0.02, 150};
  msg::GainSchedule message(std::uint64_t seq, std::uint64_t start_ns, std::uint64_t epoch = 7,
                            std::uint32_t max_steps = 8) {
    meta.schedule_id = seq;
    meta.start_ns = start_ns;
    for (std::size_t i = 0; i < gains.size(); ++i) gains[i] = static_cast<double>(seq) + 1e-4 * static_cast<double>(i);
    for (std::size_t i = 0; i < states.size(); ++i) states[i] = -static_cast<double>(seq) - 1e-4 * static_cast<double>(i);
    msg::GainSchedule m;
    to_message(meta, gains.data(), states.data(), nx, nu, {epoch, start_ns - 3 * ms, 0.0015, max_steps}, m);
    return m;
  }
};

ReceiverConfig receiver_config(LinkFaults faults = {}) {
  ReceiverConfig c;
  c.nx = nx;
  c.nu = nu;
  c.capacity = 250;
  c.max_age_s = 0.1;
  c.origin_ns = t0;
  c.faults = faults;
  return c;
}

// Applies whatever is due at now; returns the solve numbers written, in order.
std::vector<std::uint64_t> drain(ScheduleReceiver& rx, std::uint64_t now) {
  std::vector<std::uint64_t> out;
  while (const auto* p = rx.next_due(now)) {
    out.push_back(p->meta.schedule_id);
    rx.applied(now);
  }
  return out;
}

}  // namespace

TEST_CASE("steps_to_send covers send_s in whole steps, at least two", "[schedule_link]") {
  CHECK(steps_to_send(0.16, 0.02) == 8);  // 0.16 / 0.02 is a hair above 8 in doubles
  CHECK(steps_to_send(0.161, 0.02) == 9);
  CHECK(steps_to_send(0.01, 0.02) == 2);
  CHECK(steps_to_send(3.0, 0.02) == 150);
}

TEST_CASE("to_message sends the first steps exactly, stamped with the measured state's time", "[schedule_link]") {
  Source src;
  const msg::GainSchedule m = src.message(42, t0 + 5 * ms);
  CHECK(m.solve_seq() == 42);
  CHECK(m.epoch() == 7);
  CHECK(m.stamp_ns() == t0 + 2 * ms);
  CHECK(m.start_ns() == t0 + 5 * ms);
  CHECK(m.steps() == 8);
  CHECK(m.compute_s() == 0.0015);
  REQUIRE(m.gains().size() == 8u * words);
  REQUIRE(m.nominal_states().size() == 8u * nx);
  CHECK(m.gains()[8 * words - 1] == src.gains[8 * words - 1]);
  CHECK(m.nominal_states()[0] == src.states[0]);
  CHECK(check(m, nx, nu, 250).empty());
  SECTION("all steps when max_steps is 0") {
    msg::GainSchedule all;
    to_message(src.meta, src.gains.data(), src.states.data(), nx, nu, {1, 0, 0, 0}, all);
    CHECK(all.steps() == 150);
    CHECK(all.gains().size() == 150u * words);
  }
}

TEST_CASE("check refuses what the robot's segment cannot hold", "[schedule_link]") {
  Source src;
  msg::GainSchedule m = src.message(1, t0);
  SECTION("another robot's dimensions") {
    m.nx(4);
    CHECK_THAT(check(m, nx, nu, 250), Catch::Contains("dimensions 4 x 3"));
  }
  SECTION("more steps than the segment holds") { CHECK_THAT(check(m, nx, nu, 5), Catch::Contains("holds 1 to 5")); }
  SECTION("sequences that do not match the step count") {
    m.gains().pop_back();
    CHECK_THAT(check(m, nx, nu, 250), Catch::Contains("gains and"));
  }
  SECTION("a non-finite gain") {
    m.gains()[17] = std::numeric_limits<double>::quiet_NaN();
    CHECK(check(m, nx, nu, 250) == "a gain that is not finite");
  }
  SECTION("an infinite nominal state") {
    m.nominal_states()[3] = std::numeric_limits<double>::infinity();
    CHECK(check(m, nx, nu, 250) == "a nominal state that is not finite");
  }
  SECTION("a step length that is not positive") {
    m.step_s(0.0);
    CHECK_THAT(check(m, nx, nu, 250), Catch::Contains("step length"));
  }
}

TEST_CASE("the receiver applies schedules in order and reports them", "[schedule_link]") {
  Source src;
  ScheduleReceiver rx(receiver_config());
  std::uint64_t now = t0;
  for (std::uint64_t seq = 1; seq <= 5; ++seq) {
    now += 5 * ms;
    REQUIRE(rx.on_arrival(src.message(seq, now + 1 * ms), now) == Arrival::queued);
    const auto* p = rx.next_due(now);
    REQUIRE(p != nullptr);
    CHECK(p->meta.schedule_id == seq);
    CHECK(p->meta.steps == 8);
    CHECK(p->gains[3] == src.gains[3]);
    rx.applied(now);
  }
  msg::ScheduleLinkStatus s;
  rx.fill_status(now, s);
  CHECK(s.applied() == 5);
  CHECK(s.lost() == 0);
  CHECK(s.out_of_order() == 0);
  CHECK(s.slack_s_p50() == Approx(0.001).margin(1e-9));   // started 1 ms after it was applied
  CHECK(s.latency_s_p50() == Approx(0.002).margin(1e-9));  // measured 3 ms before the start
  CHECK(s.transit_s_p50() == Approx(0.0005).margin(1e-9));  // minus the 1.5 ms of computation
  CHECK(s.arrival_rate_hz() == Approx(5 / 0.025));
  CHECK(s.last_solve_seq() == 5);
}

TEST_CASE("an older schedule never follows a newer one, within a run and across runs", "[schedule_link]") {
  Source src;
  ScheduleReceiver rx(receiver_config());
  std::uint64_t now = t0 + 10 * ms;
  rx.on_arrival(src.message(3, now), now);
  CHECK(drain(rx, now) == std::vector<std::uint64_t>{3});
  CHECK(rx.on_arrival(src.message(2, now), now) == Arrival::out_of_order);
  CHECK(rx.on_arrival(src.message(3, now), now) == Arrival::out_of_order);
  CHECK(drain(rx, now).empty());
  // Solve 4 never comes: one lost.
  rx.on_arrival(src.message(5, now), now);
  CHECK(rx.lost() == 1);  // 4 is missing
  CHECK(drain(rx, now) == std::vector<std::uint64_t>{5});
  // A restarted MPC (another epoch) counts from 1 again and is followed; the old run stays behind.
  now += 5 * ms;
  CHECK(rx.on_arrival(src.message(1, now, 99), now) == Arrival::queued);
  CHECK(drain(rx, now) == std::vector<std::uint64_t>{1});
  CHECK(rx.on_arrival(src.message(6, now, 7), now) == Arrival::out_of_order);
  CHECK(rx.out_of_order() == 3);
}

TEST_CASE("the receiver refuses schedules its clock cannot have made and drops stale ones", "[schedule_link]") {
  Source src;
  ScheduleReceiver rx(receiver_config());
  const std::uint64_t now = t0 + 100 * ms;
  SECTION("a start far ahead of the robot's clock: the planner's own clock") {
    CHECK(rx.on_arrival(src.message(1, now + 1000'000 * ms), now) == Arrival::refused);
    CHECK_THAT(rx.last_refusal(), Catch::Contains("not on this host's clock"));
    CHECK(rx.refused() == 1);
  }
  SECTION("epoch 0") {
    CHECK(rx.on_arrival(src.message(1, now, 0), now) == Arrival::refused);
  }
  SECTION("a start past the age limit when due") {
    CHECK(rx.on_arrival(src.message(1, now - 150 * ms), now) == Arrival::queued);
    CHECK(drain(rx, now).empty());
    CHECK(rx.stale() == 1);
    CHECK(rx.applied_count() == 0);
  }
}

TEST_CASE("injected delay holds every schedule, a reorder burst is sorted out", "[schedule_link]") {
  Source src;
  SECTION("delay") {
    LinkFaults f = parse_link_faults({"delay:20"});
    CHECK(f.delay_s == Approx(0.02));
    ScheduleReceiver rx(receiver_config(f));
    const std::uint64_t now = t0 + 10 * ms;
    rx.on_arrival(src.message(1, now + 20 * ms), now);
    CHECK(drain(rx, now + 19 * ms).empty());
    CHECK(drain(rx, now + 20 * ms) == std::vector<std::uint64_t>{1});
  }
  SECTION("reorder: every other schedule overtaken, and dropped when it comes") {
    ScheduleReceiver rx(receiver_config(parse_link_faults({"reorder@0:1"})));
    std::vector<std::uint64_t> written;
    std::uint64_t now = t0;
    for (std::uint64_t seq = 1; seq <= 20; ++seq) {
      now += 5 * ms;
      rx.on_arrival(src.message(seq, now), now);
      for (auto s : drain(rx, now)) written.push_back(s);
    }
    for (auto s : drain(rx, now + 100 * ms)) written.push_back(s);
    REQUIRE(written.size() >= 9);
    for (std::size_t i = 1; i < written.size(); ++i) CHECK(written[i] > written[i - 1]);
    CHECK(rx.out_of_order() >= 9);
  }
  CHECK_THROWS_AS(parse_link_faults({"delay:-1"}), std::invalid_argument);
  CHECK_THROWS_WITH(parse_link_faults({"jitter:5"}), Catch::Contains("unknown fault"));
  CHECK(describe(parse_link_faults({"delay:50,reorder@20:2"})) ==
        "schedules held 50 ms; every other schedule held 15 ms longer from 20 s for 2 s (out of order)");
}
