// The RT loop's control law and its local fallback: which controller is in
// force for every kind of schedule trouble, and that no non-finite torque
// ever leaves a tick.
#include <catch2/catch.hpp>

#include <limits>

#include "allocation_counter.hpp"
#include "amc/control/controller.hpp"

using namespace amc::control;
using Controller = RtController<10, 3>;
using amc::shm::ReadStatus;

namespace {

constexpr std::uint64_t kNow = 5'000'000'000ull;

Controller::Gain lqr_gain() {
  Controller::Gain g = Controller::Gain::Zero();
  g(0, 0) = 0.1;     // feedforward
  g(0, 1) = -2.0;    // feedback on theta_x
  g(1, 3) = -2.0;    // feedback on theta_y
  g(2, 5) = -1.0;    // feedback on theta_z
  return g;
}

Controller make() {
  return Controller({0.1, 0.1}, lqr_gain(), Controller::Input::Constant(-10), Controller::Input::Constant(10));
}

// A schedule step that started 20 ms ago with u = [1 2 3] + 0.5 x_0.
Controller::Sample mpc_step() {
  Controller::Sample s;
  s.K.setZero();
  s.K.col(0) << 1, 2, 3;
  s.K(0, 1) = 0.5;
  s.schedule_id = 42;
  s.start_ns = kNow - 20'000'000;
  s.steps = 150;
  s.step_s = 0.02;
  return s;
}

Controller::State state() {
  Controller::State x = Controller::State::Zero();
  x(0) = 0.2;
  return x;
}

}  // namespace

TEST_CASE("a fresh schedule is applied as u = K (1, x)", "[control]") {
  Controller c = make();
  const auto t = c.tick(kNow, state(), ReadStatus::ok, mpc_step(), 1'000'000);
  CHECK(t.mode == Mode::mpc);
  CHECK(t.fallback == Fallback::none);
  CHECK(t.u(0) == Approx(1.1));
  CHECK(t.u(1) == Approx(2.0));
  CHECK(t.u(2) == Approx(3.0));
  CHECK(t.schedule_id == 42);
  CHECK(t.schedule_age_s == Approx(0.02));
  CHECK_FALSE(t.saturated);
  // The last good copy of a torn read counts as usable while it is fresh.
  CHECK(c.tick(kNow, state(), ReadStatus::last_good, mpc_step(), 1'000'000).mode == Mode::mpc);
}

TEST_CASE("every kind of schedule trouble falls back to LQR, with its reason", "[control]") {
  Controller c = make();
  const Controller::Input lqr_u(0.1 - 2.0 * 0.2, 0, 0);
  auto check_lqr = [&](const Controller::Tick& t, Fallback why) {
    CHECK(t.mode == Mode::lqr);
    CHECK(t.fallback == why);
    CHECK(t.u.isApprox(lqr_u));
  };
  check_lqr(c.tick(kNow, state(), ReadStatus::no_schedule, mpc_step(), 0), Fallback::no_schedule);
  check_lqr(c.tick(kNow, state(), ReadStatus::expired, mpc_step(), 0), Fallback::schedule_expired);
  auto old = mpc_step();
  old.start_ns = kNow - 150'000'000;  // 150 ms > 100 ms limit
  check_lqr(c.tick(kNow, state(), ReadStatus::ok, old, 0), Fallback::schedule_stale);
  check_lqr(c.tick(kNow, state(), ReadStatus::ok, mpc_step(), 200'000'000), Fallback::writer_silent);
  auto nan = mpc_step();
  nan.K(1, 4) = std::numeric_limits<double>::quiet_NaN();
  check_lqr(c.tick(kNow, state(), ReadStatus::ok, nan, 0), Fallback::non_finite_gains);
  auto inf = mpc_step();
  inf.K(2, 0) = std::numeric_limits<double>::infinity();
  check_lqr(c.tick(kNow, state(), ReadStatus::ok, inf, 0), Fallback::non_finite_gains);
  // Back to MPC as soon as a good schedule is there; one counted fallback per MPC -> LQR switch.
  CHECK(c.tick(kNow, state(), ReadStatus::ok, mpc_step(), 0).mode == Mode::mpc);
  CHECK(c.tick(kNow, state(), ReadStatus::expired, mpc_step(), 0).mode == Mode::lqr);
  CHECK(c.fallbacks() == 1);  // the first LQR ticks came before any MPC tick
}

TEST_CASE("requested modes, a bad state and saturation", "[control]") {
  Controller c = make();
  c.request_mode(Mode::lqr);
  auto t = c.tick(kNow, state(), ReadStatus::ok, mpc_step(), 0);
  CHECK(t.mode == Mode::lqr);
  CHECK(t.fallback == Fallback::none);  // asked for, not a fallback
  c.request_mode(Mode::hold);
  t = c.tick(kNow, state(), ReadStatus::ok, mpc_step(), 0);
  CHECK(t.mode == Mode::hold);
  CHECK(t.u.isZero());
  c.request_mode(Mode::mpc);
  Controller::State bad = state();
  bad(7) = std::numeric_limits<double>::quiet_NaN();
  t = c.tick(kNow, bad, ReadStatus::ok, mpc_step(), 0);
  CHECK(t.mode == Mode::hold);
  CHECK(t.fallback == Fallback::non_finite_state);
  CHECK(t.u.isZero());
  // Saturation to the configured limits.
  auto big = mpc_step();
  big.K.col(0) << 50, -50, 3;
  t = c.tick(kNow, state(), ReadStatus::ok, big, 0);
  CHECK(t.mode == Mode::mpc);
  CHECK(t.saturated);
  CHECK(t.u(0) == 10);
  CHECK(t.u(1) == -10);
  CHECK(t.u(2) == 3);
}

TEST_CASE("a non-finite torque is never applied", "[control]") {
  Controller c = make();
  // Gains finite but huge: their product overflows to infinity.
  auto overflow = mpc_step();
  overflow.K.col(0).setConstant(std::numeric_limits<double>::max());
  overflow.K(0, 1) = std::numeric_limits<double>::max();
  auto t = c.tick(kNow, state(), ReadStatus::ok, overflow, 0);
  CHECK(t.mode == Mode::lqr);
  CHECK(t.fallback == Fallback::non_finite_output);
  CHECK(t.u.allFinite());
  // And if the fallback itself is broken, zero torque.
  Controller::Gain broken = lqr_gain();
  broken(1, 0) = std::numeric_limits<double>::quiet_NaN();
  c.set_fallback(broken);
  t = c.tick(kNow, state(), ReadStatus::no_schedule, mpc_step(), 0);
  CHECK(t.mode == Mode::hold);
  CHECK(t.u.isZero());
}

TEST_CASE("a new fallback gain takes effect at the next tick, without allocating", "[control]") {
  Controller c = make();
  c.request_mode(Mode::lqr);
  Controller::Gain retargeted = lqr_gain();
  retargeted(0, 0) = 0.7;
  c.set_fallback(retargeted);
  const long before = amc::test::allocations();
  Controller::Tick t;
  for (int i = 0; i < 100; ++i) t = c.tick(kNow, state(), ReadStatus::ok, mpc_step(), 0);
  CHECK(amc::test::allocations() == before);
  CHECK(t.u(0) == Approx(0.7 - 2.0 * 0.2));
}
