// MpcSolver: the goal, a solve's schedule, warm start, prediction against a
// simulated plant with a real delay, and no allocation per solve.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "allocation_counter.hpp"
#include "amc/model/rk4_discretization.hpp"
#include "amc/mpc/mpc_solver.hpp"
#include "amc/control/controller.hpp"
#include "amc/shm/gain_schedule.hpp"
#include "mpc_test_support.hpp"

using namespace amc::mpc;
using namespace amc::mpc::test;

namespace {

amc::optcon::MpcConfig test_config(double horizon = 2.0) {
  amc::optcon::MpcConfig c = shipped_config();
  c.horizon = horizon;
  return c;
}

}  // namespace

TEST_CASE("the goal is the ball at a world position, upright and at rest", "[mpc][solver]") {
  using I = BallbotModel::Index;
  const BallbotRobot robot;
  const BallbotModel& m = robot.model();
  const double r = m.parameters().ball_radius;
  const State g = robot.goal_state(ball_at(1.5, -0.5));
  CHECK(g(I::phi_y) == Approx(1.5 / r));
  CHECK(g(I::phi_x) == Approx(0.5 / r));
  CHECK(g.norm() == Approx(std::hypot(1.5, 0.5) / r));  // nothing else set

  BallbotMpc mpc(robot, test_config());
  mpc.set_goal(ball_at(1.5, -0.5));
  CHECK(mpc.goal() == g);
  CHECK(mpc.lqr().x_eq == g);  // the initial policy is about the goal
  CHECK(mpc.lqr().ok());
  // u = G [1; x] is zero at the goal, for the initial policy and the fallback.
  Eigen::Matrix<double, 11, 1> xa;
  xa << 1.0, g;
  CHECK((mpc.initial_policy() * xa).norm() < 1e-9);
  CHECK((mpc.fallback_gain() * xa).norm() < 1e-9);
  CHECK(mpc.steps() == 100);
  mpc.set_horizon(3.0);
  CHECK(mpc.steps() == 150);
  CHECK_THROWS_AS(mpc.set_horizon(5.02), std::invalid_argument);  // beyond max_horizon
  CHECK_THROWS_AS(mpc.set_horizon(0.03), std::invalid_argument);  // not whole steps
}

TEST_CASE("a solve from a tilted state makes a finite schedule from the predicted state", "[mpc][solver]") {
  const BallbotRobot robot;
  BallbotMpc mpc(robot, test_config(3.0));
  mpc.set_goal(ball_at(1.0, 0.0));
  const State x_m = tilted_state();
  const double delta = mpc.prediction_delay(0.003);
  CHECK(delta == Approx(0.005));  // fixed 2 ms + the last solve's 3 ms

  const BallbotMpc::SolveOutcome& o = mpc.solve(x_m, kT0, delta);
  REQUIRE(o.success);
  CHECK(std::string(o.message).empty());
  CHECK(o.seq == 1);
  CHECK(o.result.iterations == 4);
  CHECK(std::isfinite(o.result.cost));
  CHECK(o.result.cost < o.result.initial_cost);
  CHECK(o.start_ns == kT0 + 5 * kMs);
  CHECK(o.x_measured == x_m);
  CHECK((o.x_predicted - x_m).norm() > 1e-3);      // tilted and moving: 5 ms matter
  CHECK(o.prediction.fallback_ticks == 1);          // no schedule yet: the RT loop is on its LQR

  const BallbotSchedule& s = mpc.schedule();
  CHECK(s.id() == 1);
  CHECK(s.start_ns() == o.start_ns);
  CHECK(s.step_s() == 0.02);
  CHECK(s.steps() == 150);
  CHECK(s.state(0) == o.x_predicted);  // the nominal trajectory starts at the predicted state
  for (int k = 0; k < s.steps(); ++k) {
    REQUIRE(s.gain(k).allFinite());
    REQUIRE(s.state(k).allFinite());
    CHECK(s.gain(k) == mpc.solver().policy(k));
    CHECK(s.state(k) == mpc.nominal_state(k));
  }
  CHECK(mpc.nominal_steps() == 150);
  // The policy reproduces its nominal trajectory: u_0 = G_0 [1; x_0].
  Eigen::Matrix<double, 11, 1> xa;
  xa << 1.0, s.state(0);
  CHECK((s.gain(0) * xa - mpc.solver().input(0)).norm() < 1e-9);

  // The next solve predicts with this schedule in force.
  const BallbotMpc::SolveOutcome& o2 = mpc.solve(mpc.nominal_state(1), kT0 + 20 * kMs, delta);
  REQUIRE(o2.success);
  CHECK(o2.seq == 2);
  CHECK(o2.prediction.schedule_ticks == 1);
  CHECK(o2.prediction.fallback_ticks == 0);

  // --no-prediction: delta 0, the solve starts from the measurement.
  mpc.set_prediction_enabled(false);
  CHECK(mpc.prediction_delay(0.003) == 0.0);
  const BallbotMpc::SolveOutcome& o3 = mpc.solve(x_m, kT0 + 40 * kMs, 0.0);
  REQUIRE(o3.success);
  CHECK(o3.x_predicted == x_m);
  CHECK(o3.start_ns == kT0 + 40 * kMs);
  CHECK(mpc.schedule().state(0) == x_m);

  // A non-finite measurement makes no schedule; the one in force stays.
  State bad = x_m;
  bad(0) = std::nan("");
  const BallbotMpc::SolveOutcome& o4 = mpc.solve(bad, kT0 + 60 * kMs, 0.005);
  CHECK_FALSE(o4.success);
  CHECK(std::string(o4.message) == "measured state not finite");
  CHECK(mpc.schedule().id() == 3);
}

TEST_CASE("the solves plan within the robot's torque limits, or without them when told", "[mpc][solver][limits]") {
  BallbotRobot::Parameters weak;
  weak.max_motor_torque = 2.0;  // the tilted state's unconstrained plan asks for more
  const BallbotRobot robot(weak);
  amc::optcon::MpcConfig unlimited_config = test_config(3.0);
  unlimited_config.input_limits = false;
  BallbotMpc limited(robot, test_config(3.0)), unlimited(robot, unlimited_config);
  CHECK(limited.input_limited());
  CHECK_FALSE(unlimited.input_limited());
  for (BallbotMpc* mpc : {&limited, &unlimited}) mpc->set_goal(ball_at(1.0, 0.0));
  const BallbotMpc::SolveOutcome& a = limited.solve(tilted_state(), kT0, 0.005);
  const BallbotMpc::SolveOutcome& b = unlimited.solve(tilted_state(), kT0, 0.005);
  REQUIRE(a.success);
  REQUIRE(b.success);
  double max_limited = 0.0, max_unlimited = 0.0;
  for (int k = 0; k < limited.steps(); ++k) {
    max_limited = std::max(max_limited, limited.solver().input(k).cwiseAbs().maxCoeff());
    max_unlimited = std::max(max_unlimited, unlimited.solver().input(k).cwiseAbs().maxCoeff());
  }
  INFO("max |u|: " << max_limited << " N m with the limits, " << max_unlimited << " N m without");
  CHECK(max_limited == 2.0);
  CHECK(max_unlimited > 2.5);
  CHECK(a.result.inputs_at_limits > 0);
  CHECK(b.result.inputs_at_limits == 0);
}

TEST_CASE("a warm start begins from the previous policy, shifted, and starts better than the LQR",
          "[mpc][solver]") {
  const BallbotRobot robot;
  amc::optcon::MpcConfig config = test_config(2.0);
  BallbotMpc cold(robot, config);
  config.warm_start = true;
  BallbotMpc warm(robot, config);
  CHECK(warm.warm_start());
  cold.set_goal(ball_at(1.0, 0.0));
  warm.set_goal(ball_at(1.0, 0.0));
  const State x_m = tilted_state();

  REQUIRE(warm.solve(x_m, kT0, 0.0).success);
  // One step later (amc-mpc re-solves every few ms), from where the plan said the robot would be.
  const State x_next = warm.nominal_state(1);
  const BallbotMpc::SolveOutcome& w = warm.solve(x_next, kT0 + 20 * kMs, 0.0);
  const BallbotMpc::SolveOutcome& c = cold.solve(x_next, kT0 + 20 * kMs, 0.0);
  REQUIRE(w.success);
  REQUIRE(c.success);
  INFO("initial cost warm " << w.result.initial_cost << ", cold " << c.result.initial_cost);
  CHECK(w.result.initial_cost < 0.9 * c.result.initial_cost);
  // Both reach the same optimum within the 4 iterations.
  CHECK(w.result.cost == Approx(c.result.cost).epsilon(1e-4));
}

namespace {

struct ClosedLoop {
  int solves = 0, mpc_ticks = 0, exact = 0, tracked = 0;
  double with = 0.0, without = 0.0;                  // mean |x_pred - x(start)|, |x_m - x(start)|, exact
  double tracked_with = 0.0, tracked_without = 0.0;  // the same as the tracker measured them
  State x_final;
};

ClosedLoop run_closed_loop(double noise_sigma) {
  // The test plays plant and RT loop. The plant: the ballbot integrated by
  // RK4 at 1 ms with Gaussian input noise (per tick). The RT
  // loop: ticks every 5 ms, reads the schedule from shared memory (the real
  // reader, linear interpolation), applies it with the real control-law class
  // (LQR fallback, saturation). The MPC measures at a tick, "solves" for a
  // varying 4-12 ms, and its schedule reaches the RT loop 2 ms (the
  // communication delay) after that; its next solve starts at the next tick.
  // delta = 2 ms + the last solve's duration, as amc-mpc computes it.
  const BallbotRobot robot;
  const BallbotModel& m = robot.model();
  const amc::optcon::MpcConfig config = test_config(2.0);
  BallbotMpc mpc(robot, config);
  mpc.set_goal(ball_at(1.0, 0.5));
  const std::string name = unique_name("closed_loop");
  amc::shm::GainScheduleWriter writer(name, {10, 3, static_cast<std::uint32_t>(mpc.schedule().capacity())});
  amc::shm::GainScheduleReader<10, 3> reader(name, amc::shm::Interpolation::linear);
  const Input u_max = Input::Constant(m.parameters().max_motor_torque);
  amc::control::RtController<10, 3> rt({}, mpc.fallback_gain(), -u_max, u_max);

  const amc::model::Rk4Discretization<BallbotModel> plant_step(m, 0.001);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, noise_sigma);
  std::uniform_real_distribution<double> solve_time(0.004, 0.012);
  constexpr std::uint64_t kTick = 5 * kMs;
  constexpr std::uint64_t kComm = 2 * kMs;

  State x = tilted_state();
  std::uint64_t t = kT0;
  Input u_held = Input::Zero();
  // Integrates the plant to `until` with the held input.
  auto advance = [&](std::uint64_t until) {
    while (t < until) {
      const std::uint64_t dt = std::min<std::uint64_t>(kMs, until - t);
      State next;
      if (dt == kMs) {
        plant_step.step(x, u_held, next);
      } else {
        amc::model::Rk4Discretization<BallbotModel>(m, static_cast<double>(dt) * 1e-9).step(x, u_held, next);
      }
      x = next;
      t += dt;
    }
  };

  std::uint64_t next_tick = kT0;
  std::uint64_t publish_at = 0;       // 0: nothing in flight
  bool mpc_idle = true;
  double last_solve_s = 0.0;
  std::map<std::uint64_t, std::uint64_t> truth_due;  // start_ns -> seq
  std::map<std::uint64_t, State> x_predicted, x_measured, x_true;
  ClosedLoop out;
  int& solves = out.solves;
  int& mpc_ticks = out.mpc_ticks;
  int& tracked = out.tracked;
  double& tracked_with = out.tracked_with;
  double& tracked_without = out.tracked_without;
  const std::uint64_t end = kT0 + 1500 * kMs;
  while (t < end) {
    std::uint64_t event = next_tick;
    if (publish_at) event = std::min(event, publish_at);
    if (!truth_due.empty()) event = std::min(event, truth_due.begin()->first);
    advance(event);
    while (!truth_due.empty() && truth_due.begin()->first == t) {
      x_true[truth_due.begin()->second] = x;
      truth_due.erase(truth_due.begin());
    }
    if (publish_at == t) {
      const BallbotSchedule& s = mpc.schedule();
      writer.publish(s.meta(), s.gains(), s.states(), t);
      mpc.published(t);
      publish_at = 0;
      mpc_idle = true;
    }
    if (t == next_tick) {
      mpc.feed_state(t, x);  // the RT loop's measured state, as amc-mpc takes it
      if (mpc_idle) {
        const double delta = mpc.prediction_delay(last_solve_s);
        const BallbotMpc::SolveOutcome& o = mpc.solve(x, t, delta);
        REQUIRE(o.success);
        ++solves;
        x_predicted[o.seq] = o.x_predicted;
        x_measured[o.seq] = o.x_measured;
        truth_due[o.start_ns] = o.seq;
        last_solve_s = solve_time(rng);
        publish_at = t + static_cast<std::uint64_t>(std::llround(last_solve_s * 1e9)) + kComm;
        mpc_idle = false;
      }
      amc::shm::ScheduleSample<10, 3> sample;
      const auto status = reader.read(t, sample);
      const auto tick = rt.tick(t, x, status, sample, reader.heartbeat_age_ns(t));
      if (tick.mode == amc::control::Mode::mpc) ++mpc_ticks;
      // One result per published schedule, taken as they come (amc-mpc puts one into each MpcStatus).
      PredictionError e;
      while (mpc.take_prediction_error(e)) {
        tracked_with += e.error;
        tracked_without += e.error_without;
        ++tracked;
      }
      u_held = tick.u;
      for (int i = 0; i < 3; ++i) u_held(i) += noise(rng);
      next_tick += kTick;
    }
  }

  for (const auto& [seq, truth] : x_true) {
    out.with += (x_predicted[seq] - truth).norm();
    out.without += (x_measured[seq] - truth).norm();
    ++out.exact;
  }
  out.with /= out.exact;
  out.without /= out.exact;
  out.tracked_with /= out.tracked;
  out.tracked_without /= out.tracked;
  out.x_final = x;
  return out;
}

void check_closed_loop(const ClosedLoop& c, double max_ratio) {
  INFO(c.solves << " solves, " << c.mpc_ticks << " ticks on the MPC's schedule; mean |x_pred - x(start)| = "
                << c.with << ", mean |x_m - x(start)| = " << c.without << "; tracker: " << c.tracked_with << " / "
                << c.tracked_without << " over " << c.tracked);
  REQUIRE(c.solves > 80);
  CHECK(c.mpc_ticks > 250);
  CHECK(c.exact >= c.solves - 2);
  CHECK(c.tracked >= c.solves - 3);
  CHECK(c.with < max_ratio * c.without);                    // prediction pays, by a clear margin
  CHECK(c.tracked_with < max_ratio * c.tracked_without);    // and the tracker sees it
  // Interpolating between the 5 ms ticks is close to the exact state at the start.
  CHECK(std::abs(c.tracked_without - c.without) < 0.05 * c.without);
  CHECK(std::abs(c.tracked_with - c.with) < 0.05 * c.without);
  // The robot balanced and went towards the goal (1, 0.5) under the MPC, from (-0.75, -0.5).
  const double r = BallbotRobot().parameters().ball_radius;
  const State& x = c.x_final;
  CHECK(std::abs(x(BallbotModel::Index::theta_x)) < 0.1);
  CHECK(std::abs(x(BallbotModel::Index::theta_y)) < 0.1);
  CHECK(std::hypot(r * x(BallbotModel::Index::phi_y) - 1.0, -r * x(BallbotModel::Index::phi_x) - 0.5) <
        0.7 * std::hypot(1.75, 1.0));
}

}  // namespace

TEST_CASE("against a plant with a real delay, prediction makes the start state far more accurate",
          "[mpc][solver][closed_loop]") {
  SECTION("no input noise: the prediction is the plant's own closed loop, up to integration") {
    const ClosedLoop c = run_closed_loop(0.0);
    check_closed_loop(c, 0.01);
  }
  SECTION("Gaussian input noise of 0.1 N m per tick, which no prediction can foresee") {
    const ClosedLoop c = run_closed_loop(0.1);
    check_closed_loop(c, 0.2);
  }
}

TEST_CASE("a solve allocates nothing after the first", "[mpc][solver][allocation]") {
  const long probe_before = amc::test::allocations();
  int* volatile probe = new int(1);
  delete probe;
  REQUIRE(amc::test::allocations() == probe_before + 1);

  const BallbotRobot robot;
  amc::optcon::MpcConfig config = test_config(2.0);
  config.warm_start = true;
  BallbotMpc mpc(robot, config);
  mpc.set_goal(ball_at(1.0, 0.0));
  State x = tilted_state();
  std::uint64_t t = kT0;
  mpc.feed_state(t, x);
  REQUIRE(mpc.solve(x, t, mpc.prediction_delay(0.003)).success);  // the first

  const long before = amc::test::allocations();
  int ok = 0;
  PredictionError e;
  int errors = 0;
  for (int i = 0; i < 6; ++i) {
    mpc.published(t + 5 * kMs);
    t += 10 * kMs;
    x = mpc.nominal_state(1);
    mpc.feed_state(t, x);
    while (mpc.take_prediction_error(e)) ++errors;
    if (i == 3) mpc.set_warm_start(false);
    if (i == 4) mpc.set_horizon(3.0);
    ok += mpc.solve(x, t, mpc.prediction_delay(0.004)).success;
  }
  const long allocations = amc::test::allocations() - before;
  CHECK(ok == 6);
  CHECK(errors >= 5);
  CHECK(allocations == 0);
}
