// MpcSolver::apply: the adaptation layer's settings (horizon, goal, weight
// scales, iterations) reach the next solve, refused ones change nothing, and
// apply + solve allocate nothing.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "amc/model/rk4_discretization.hpp"
#include "amc/mpc/mpc_solver.hpp"
#include "mpc_test_support.hpp"

using namespace amc::mpc;
using namespace amc::mpc::test;
using I = BallbotModel::Index;

namespace {

// The settings that keep everything as configured (shipped mpc.toml: 3 s, 4 iterations).
BallbotMpc::Settings as_configured(std::uint64_t version, const State& goal) {
  BallbotMpc::Settings s;
  s.version = version;
  s.horizon_s = 3.0;
  s.goal_state.assign(std::span<const double>(goal.data(), 10));
  s.iterations = 4;
  return s;
}

std::vector<double> constant(std::size_t n, double v) { return std::vector<double>(n, v); }

// The ball's world position of a state.
Eigen::Vector2d ball(const BallbotModel& m, const State& x) { return m.ball_position(x); }

}  // namespace

TEST_CASE("MpcSettings: a new horizon changes the steps and the schedule's length", "[mpc][settings]") {
  const BallbotRobot robot;
  BallbotMpc mpc(robot, shipped_config());
  mpc.set_goal(ball_at(0.0, 0.0));
  REQUIRE(mpc.steps() == 150);
  CHECK(mpc.settings_version() == 0);
  REQUIRE(mpc.solve(tilted_state(), kT0, 0.005).success);
  CHECK(mpc.schedule().steps() == 150);

  BallbotMpc::Settings s = as_configured(7, mpc.goal());
  s.horizon_s = 2.0;
  const SettingsResult r = mpc.apply(s);
  INFO(r.error);
  REQUIRE(r.applied);
  CHECK(r.horizon_changed);
  CHECK_FALSE(r.goal_changed);
  CHECK_FALSE(r.weights_changed);
  CHECK_FALSE(r.iterations_changed);
  CHECK_FALSE(r.lqr_recomputed);
  CHECK(mpc.settings_version() == 7);
  CHECK(mpc.steps() == 100);
  CHECK(mpc.horizon() == Approx(2.0));
  CHECK(mpc.schedule().steps() == 150);  // the schedule in force was made before
  REQUIRE(mpc.solve(tilted_state(), kT0 + 20 * kMs, 0.005).success);
  CHECK(mpc.schedule().steps() == 100);
  CHECK(mpc.nominal_steps() == 100);

  // Rounded to whole steps of 20 ms; the whole of max_horizon (5 s) and a single step are allowed.
  s.version = 8;
  s.horizon_s = 1.005;
  REQUIRE(mpc.apply(s).applied);
  CHECK(mpc.steps() == 50);
  s.horizon_s = 5.0;
  REQUIRE(mpc.apply(s).applied);
  CHECK(mpc.steps() == 250);
  s.horizon_s = 0.02;
  REQUIRE(mpc.apply(s).applied);
  CHECK(mpc.steps() == 1);
  REQUIRE(mpc.solve(tilted_state(), kT0 + 40 * kMs, 0.005).success);
  CHECK(mpc.schedule().steps() == 1);
}

TEST_CASE("MpcSettings: a new goal moves where the closed loop and the nominal trajectory end up",
          "[mpc][settings]") {
  const BallbotRobot robot;
  const BallbotModel& m = robot.model();
  BallbotMpc mpc(robot, shipped_config());
  mpc.set_goal(ball_at(0.0, 0.0));
  const auto K_before = mpc.lqr().K;

  const State goal = robot.goal_state(ball_at(0.5, -0.25));
  BallbotMpc::Settings s = as_configured(3, goal);
  const SettingsResult r = mpc.apply(s);
  INFO(r.error);
  REQUIRE(r.applied);
  CHECK(r.goal_changed);
  CHECK(r.lqr_retargeted);
  CHECK_FALSE(r.lqr_recomputed);
  CHECK(mpc.goal() == goal);
  CHECK(mpc.lqr().x_eq == goal);
  CHECK(mpc.lqr().K == K_before);
  // Translation invariance, the reason no Riccati solve is needed: the LQR
  // solved about the new goal has the same gain.
  {
    Eigen::Matrix<double, 10, 10> Q;
    Eigen::Matrix<double, 3, 3> R;
    amc::optcon::lqr_weights_from_cost(mpc.solver().cost(), mpc.step_length(), Q, R);
    const auto fresh = amc::optcon::discrete_lqr(mpc.solver().dynamics(), goal, Input::Zero(), Q, R);
    REQUIRE(fresh.ok());
    CHECK((fresh.K - K_before).cwiseAbs().maxCoeff() <= 1e-9 * K_before.cwiseAbs().maxCoeff());
  }
  // The initial policy holds the new goal: u = 0 there.
  Eigen::Matrix<double, 11, 1> xa;
  xa << 1.0, goal;
  CHECK((mpc.initial_policy() * xa).norm() < 1e-9);

  // From rest at the origin: the nominal trajectory heads for the new goal,
  // and the closed loop (the schedule applied to the model for 0.1 s, then
  // a new solve from where it got) gets there.
  const amc::model::Rk4Discretization<BallbotModel> plant(m, 0.01);
  State x = State::Zero();
  std::uint64_t t = kT0;
  REQUIRE(mpc.solve(x, t, 0.0).success);
  const Eigen::Vector2d first_end = ball(m, mpc.nominal_state(mpc.nominal_steps()));
  INFO("nominal end of the first solve " << first_end.transpose());
  CHECK((first_end - Eigen::Vector2d(0.5, -0.25)).norm() < 0.1);
  for (int solve = 0; solve < 50; ++solve) {
    REQUIRE(mpc.solve(x, t, 0.0).success);
    const BallbotSchedule& sched = mpc.schedule();
    for (int tick = 0; tick < 10; ++tick) {
      BallbotSchedule::Sample sample;
      REQUIRE(sched.sample(t, sample) == amc::shm::ReadStatus::ok);
      xa << 1.0, x;
      const Input u = sample.K * xa;
      State next;
      plant.step(x, u, next);
      x = next;
      t += 10 * kMs;
    }
  }
  INFO("after 5 s the ball is at " << ball(m, x).transpose());
  CHECK((ball(m, x) - Eigen::Vector2d(0.5, -0.25)).norm() < 0.05);
  CHECK(std::abs(x(I::theta_x)) < 0.05);
  CHECK(std::abs(x(I::theta_y)) < 0.05);

  // A goal beyond the ball position (yaw) is a new linearization point: a
  // Riccati solve. One that is no equilibrium (moving) is refused.
  State yawed = goal;
  yawed(I::theta_z) = 0.3;
  s = as_configured(4, yawed);
  const SettingsResult r2 = mpc.apply(s);
  INFO(r2.error);
  REQUIRE(r2.applied);
  CHECK(r2.lqr_recomputed);
  CHECK(mpc.lqr().x_eq == yawed);
  State moving = goal;
  moving(I::theta_x_rate) = 0.5;
  s = as_configured(5, moving);
  const SettingsResult r3 = mpc.apply(s);
  CHECK_FALSE(r3.applied);
  CHECK(r3.lqr_status == amc::optcon::LqrStatus::not_an_equilibrium);
  CHECK(std::string(r3.error).find("equilibrium") != std::string::npos);
  CHECK(mpc.settings_version() == 4);
  CHECK(mpc.goal() == yawed);
}

TEST_CASE("MpcSettings: weight scales multiply the configured diagonals and change the cost", "[mpc][settings]") {
  const BallbotRobot robot;
  BallbotMpc mpc(robot, shipped_config());
  mpc.set_goal(ball_at(1.0, 0.0));
  const auto configured_Q = mpc.solver().cost().running_state_weight();
  const auto configured_R = mpc.solver().cost().running_input_weight();
  const auto configured_H = mpc.solver().cost().terminal_weight();
  const auto K_configured = mpc.lqr().K;
  const State x = tilted_state();
  const double cost = mpc.solve(x, kT0, 0.0).result.cost;

  // Every weight twice as large: the same problem, twice the cost, the same LQR gain.
  BallbotMpc::Settings s = as_configured(1, mpc.goal());
  const std::vector<double> two10 = constant(10, 2.0), two3 = constant(3, 2.0);
  s.state_weight_scales.assign(two10);
  s.input_weight_scales.assign(two3);
  s.terminal_weight_scales.assign(two10);
  SettingsResult r = mpc.apply(s);
  INFO(r.error);
  REQUIRE(r.applied);
  CHECK(r.weights_changed);
  CHECK(r.lqr_recomputed);
  CHECK(mpc.solver().cost().running_state_weight() == 2.0 * configured_Q);
  CHECK(mpc.solver().cost().running_input_weight() == 2.0 * configured_R);
  CHECK(mpc.solver().cost().terminal_weight() == 2.0 * configured_H);
  CHECK((mpc.lqr().K - K_configured).cwiseAbs().maxCoeff() < 1e-8 * K_configured.cwiseAbs().maxCoeff());
  const double doubled = mpc.solve(x, kT0, 0.0).result.cost;
  CHECK(doubled == Approx(2.0 * cost).epsilon(1e-6));

  // The body angles ten times, the torques five times as expensive: a
  // different LQR, a different cost.
  std::vector<double> tilt(10, 1.0);
  tilt[I::theta_x] = tilt[I::theta_y] = 10.0;
  s.state_weight_scales.assign(tilt);
  s.input_weight_scales.assign(constant(3, 5.0));
  s.terminal_weight_scales.clear();
  r = mpc.apply(s);
  REQUIRE(r.applied);
  CHECK(r.lqr_recomputed);
  CHECK(mpc.solver().cost().running_state_weight()(I::theta_x, I::theta_x) == 10.0 * configured_Q(0, 0));
  CHECK(mpc.solver().cost().running_input_weight() == 5.0 * configured_R);
  CHECK(mpc.solver().cost().terminal_weight() == configured_H);
  CHECK((mpc.lqr().K - K_configured).cwiseAbs().maxCoeff() > 1e-3);
  const double tilted_cost = mpc.solve(x, kT0, 0.0).result.cost;
  CHECK(tilted_cost > cost * 1.1);

  // Empty scales: back to the configured weights, gain and cost.
  s.state_weight_scales.clear();
  s.input_weight_scales.clear();
  r = mpc.apply(s);
  REQUIRE(r.applied);
  CHECK(r.weights_changed);
  CHECK(mpc.solver().cost().running_state_weight() == configured_Q);
  CHECK(mpc.solver().cost().terminal_weight() == configured_H);
  CHECK((mpc.lqr().K - K_configured).cwiseAbs().maxCoeff() < 1e-12 * K_configured.cwiseAbs().maxCoeff());
  CHECK(mpc.solve(x, kT0, 0.0).result.cost == Approx(cost).epsilon(1e-12));
  // The same settings again: nothing to recompute.
  r = mpc.apply(s);
  REQUIRE(r.applied);
  CHECK_FALSE(r.weights_changed);
  CHECK_FALSE(r.lqr_recomputed);
}

TEST_CASE("MpcSettings: the terminal cost blends s H with the LQR's cost-to-go, the LQR stays", "[mpc][settings]") {
  const BallbotRobot robot;
  BallbotMpc mpc(robot, shipped_config());
  mpc.set_goal(ball_at(1.0, 0.0));
  const auto H = mpc.solver().cost().terminal_weight();
  const double s = mpc.solver().cost().terminal_scale();
  REQUIRE(s > 0.0);
  const auto K = mpc.lqr().K;
  const auto P = mpc.lqr().dare.P;
  CHECK(mpc.terminal_cost_to_go() == 0.0);
  // P values the ball position (what the LQR would still pay to get there): a
  // cost-to-go, not the configured diagonal.
  REQUIRE(P(I::phi_x, I::phi_x) > 0.0);
  REQUIRE(std::abs(P(I::theta_x, I::phi_x)) > 0.0);

  BallbotMpc::Settings set = as_configured(1, mpc.goal());
  set.horizon_s = 0.5;
  set.terminal_cost_to_go = 1.0;
  SettingsResult r = mpc.apply(set);
  INFO(r.error);
  REQUIRE(r.applied);
  CHECK(r.weights_changed);
  CHECK_FALSE(r.lqr_recomputed);  // the LQR is designed with s H, never with the blend
  CHECK(mpc.lqr().K == K);
  CHECK(mpc.terminal_cost_to_go() == 1.0);
  const auto H1 = mpc.solver().cost().terminal_weight();
  CHECK((s * H1 - P).cwiseAbs().maxCoeff() <= 1e-12 * P.cwiseAbs().maxCoeff());

  // A state 1 m from the goal, upright and at rest: its terminal cost is the
  // LQR's cost-to-go from there.
  const State x = robot.goal_state(ball_at(0.0, 0.0));
  const State dx = x - mpc.goal();
  CHECK(mpc.solver().cost().terminal(x) == Approx(dx.dot(P * dx)).epsilon(1e-12));

  set.terminal_cost_to_go = 0.25;
  REQUIRE(mpc.apply(set).applied);
  const auto blend = (0.75 * s * H + 0.25 * P).eval();
  CHECK((s * mpc.solver().cost().terminal_weight() - blend).cwiseAbs().maxCoeff() <=
        1e-12 * blend.cwiseAbs().maxCoeff());

  // A goal elsewhere in position only keeps P (the dynamics do not depend on
  // the position); new weights make a new LQR and a new P, blended again.
  const State elsewhere = robot.goal_state(ball_at(-2.0, 1.0));
  set.goal_state.assign(std::span<const double>(elsewhere.data(), 10));
  r = mpc.apply(set);
  REQUIRE(r.applied);
  CHECK(r.lqr_retargeted);
  CHECK(mpc.lqr().dare.P == P);
  set.input_weight_scales.assign(constant(3, 4.0));
  r = mpc.apply(set);
  REQUIRE(r.lqr_recomputed);
  const auto P4 = mpc.lqr().dare.P;
  CHECK((P4 - P).cwiseAbs().maxCoeff() > 1e-3 * P.cwiseAbs().maxCoeff());
  const auto blend4 = (0.75 * s * H + 0.25 * P4).eval();
  CHECK((s * mpc.solver().cost().terminal_weight() - blend4).cwiseAbs().maxCoeff() <=
        1e-12 * blend4.cwiseAbs().maxCoeff());

  // Back to 0: exactly the configured terminal weight.
  set.input_weight_scales.clear();
  set.terminal_cost_to_go = 0.0;
  REQUIRE(mpc.apply(set).applied);
  CHECK(mpc.solver().cost().terminal_weight() == H);
  CHECK((mpc.lqr().K - K).cwiseAbs().maxCoeff() < 1e-12 * K.cwiseAbs().maxCoeff());
}

TEST_CASE("MpcSettings: with the cost-to-go, a 0.5 s horizon still brings the robot to the goal", "[mpc][settings]") {
  // The closed loop on the MPC's own model, re-solved every 20 ms from 0.3 m
  // away: with s H alone, a 0.5 s horizon stops short of the goal (what is left
  // is cheap at the horizon's end, getting there is not); with the cost-to-go
  // the ball arrives.
  const BallbotRobot robot;
  auto run = [&](double w) {
    BallbotMpc mpc(robot, shipped_config());
    mpc.set_goal(ball_at(0.0, 0.0));
    BallbotMpc::Settings set = as_configured(1, mpc.goal());
    set.horizon_s = 0.5;
    set.terminal_cost_to_go = w;
    REQUIRE(mpc.apply(set).applied);
    State x = robot.goal_state(ball_at(0.3, 0.0));
    std::uint64_t t = kT0;
    BallbotMpc::ScheduleType::Sample sample;
    for (int k = 0; k < 8 * 200; ++k) {  // 8 s of 5 ms ticks
      if (k % 4 == 0) REQUIRE(mpc.solve(x, t, 0.0).success);
      REQUIRE(mpc.schedule().sample(t, sample) == amc::shm::ReadStatus::ok);
      const Input u = sample.K.rightCols<10>() * x + sample.K.col(0);
      x = rk4(robot.model(), x, u, 0.005);
      t += 5'000'000;
    }
    return ball(robot.model(), x).norm();
  };
  const double without = run(0.0), with = run(1.0);
  INFO("distance after 8 s: " << without << " m with s H, " << with << " m with the cost-to-go");
  CHECK(with < 0.005);
  CHECK(without > 4.0 * with);
}

TEST_CASE("MpcSolver::set_robot: another robot's parameters reach the model, the predictor and both LQRs",
          "[mpc][settings]") {
  const BallbotRobot nominal;
  amc::model::BallbotParameters heavy_parameters;
  heavy_parameters.body_mass *= 1.3;
  const BallbotRobot heavy(heavy_parameters);

  BallbotMpc mpc(nominal, shipped_config());
  mpc.set_goal(ball_at(1.0, -0.5));
  BallbotMpc::Settings set = as_configured(1, mpc.goal());
  set.horizon_s = 1.0;
  set.terminal_cost_to_go = 0.5;
  REQUIRE(mpc.apply(set).applied);
  const State goal = mpc.goal();
  const auto K = mpc.lqr().K;
  const auto H = mpc.solver().cost().terminal_weight();
  const auto fallback = mpc.fallback_gain();
  const State x = tilted_state();
  const double nominal_cost = mpc.solve(x, kT0, 0.0).result.cost;

  const long before = amc::test::allocations();
  mpc.set_robot(heavy);
  const long allocations = amc::test::allocations() - before;
  CHECK(allocations == 0);
  CHECK(mpc.robot().model().parameters().body_mass == heavy_parameters.body_mass);
  CHECK(mpc.solver().dynamics().model().parameters().body_mass == heavy_parameters.body_mass);
  CHECK(mpc.predictor().model().parameters().body_mass == heavy_parameters.body_mass);
  // An upright goal is the heavier robot's equilibrium too: the goal stays.
  CHECK(mpc.goal() == goal);
  CHECK(mpc.settings_version() == 1);
  CHECK(mpc.terminal_cost_to_go() == 0.5);
  // As if made for the heavier robot from the start, with the same settings.
  BallbotMpc fresh(heavy, shipped_config());
  fresh.set_goal(ball_at(1.0, -0.5));
  REQUIRE(fresh.apply(set).applied);
  CHECK((mpc.lqr().K - fresh.lqr().K).cwiseAbs().maxCoeff() < 1e-12 * K.cwiseAbs().maxCoeff());
  CHECK((mpc.fallback_gain() - fresh.fallback_gain()).cwiseAbs().maxCoeff() < 1e-12 * fallback.cwiseAbs().maxCoeff());
  CHECK((mpc.solver().cost().terminal_weight() - fresh.solver().cost().terminal_weight()).cwiseAbs().maxCoeff() <
        1e-12 * H.cwiseAbs().maxCoeff());
  CHECK((mpc.lqr().K - K).cwiseAbs().maxCoeff() > 1e-3 * K.cwiseAbs().maxCoeff());
  CHECK((mpc.fallback_gain() - fallback).cwiseAbs().maxCoeff() > 1e-3 * fallback.cwiseAbs().maxCoeff());
  const double heavy_cost = mpc.solve(x, kT0, 0.0).result.cost;
  CHECK(heavy_cost == Approx(fresh.solve(x, kT0, 0.0).result.cost).epsilon(1e-12));
  CHECK(heavy_cost != Approx(nominal_cost).epsilon(1e-6));

  // Back to the nominal robot: as before, to rounding.
  mpc.set_robot(nominal);
  CHECK(mpc.goal() == goal);
  CHECK((mpc.lqr().K - K).cwiseAbs().maxCoeff() < 1e-12 * K.cwiseAbs().maxCoeff());
  CHECK((mpc.fallback_gain() - fallback).cwiseAbs().maxCoeff() < 1e-12 * fallback.cwiseAbs().maxCoeff());
  CHECK((mpc.solver().cost().terminal_weight() - H).cwiseAbs().maxCoeff() < 1e-12 * H.cwiseAbs().maxCoeff());
  CHECK(mpc.solve(x, kT0, 0.0).result.cost == Approx(nominal_cost).epsilon(1e-10));
}

TEST_CASE("MpcSettings: iterations, 0 for to convergence", "[mpc][settings]") {
  const BallbotRobot robot;
  BallbotMpc mpc(robot, shipped_config());
  mpc.set_goal(ball_at(1.0, 0.0));
  BallbotMpc::Settings s = as_configured(1, mpc.goal());
  s.iterations = 2;
  REQUIRE(mpc.apply(s).iterations_changed);
  CHECK(mpc.solve(tilted_state(), kT0, 0.0).result.iterations == 2);
  s.iterations = 0;
  REQUIRE(mpc.apply(s).applied);
  CHECK(mpc.solver().settings().mode == amc::optcon::IterationMode::to_convergence);
  const BallbotMpc::SolveOutcome& o = mpc.solve(tilted_state(), kT0, 0.0);
  CHECK(o.result.status == amc::optcon::IlqgStatus::converged);
  CHECK(o.result.iterations > 2);
  CHECK(o.result.iterations < 100);
}

TEST_CASE("MpcSettings: a time budget reaches the solver, 0 keeps the configured one, a bad one is refused",
          "[mpc][settings]") {
  const BallbotRobot robot;
  amc::optcon::MpcConfig config = shipped_config();
  config.ilqg.max_solve_time_s = 0.004;
  BallbotMpc mpc(robot, config);
  mpc.set_goal(ball_at(1.0, 0.0));
  BallbotMpc::Settings s = as_configured(1, mpc.goal());
  REQUIRE(mpc.apply(s).applied);
  CHECK(mpc.solver().settings().max_solve_time_s == 0.004);
  s.max_solve_time_s = 1e-9;  // spent by the initial rollout
  const auto r = mpc.apply(s);
  REQUIRE(r.applied);
  CHECK(r.iterations_changed);
  CHECK(mpc.solver().settings().max_solve_time_s == 1e-9);
  const BallbotMpc::SolveOutcome& o = mpc.solve(tilted_state(), kT0, 0.0);
  CHECK(o.success);  // the initial policy is a schedule too
  CHECK(o.result.status == amc::optcon::IlqgStatus::time_budget);
  CHECK(o.result.iterations == 0);
  CHECK(std::string(o.message) == "time budget");
  for (const double bad : {-1e-3, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    s.max_solve_time_s = bad;
    const auto refused = mpc.apply(s);
    CHECK_FALSE(refused.applied);
    CHECK(std::string(refused.error) == "max_solve_time_s must be in [0, 1]");
    CHECK(mpc.solver().settings().max_solve_time_s == 1e-9);
  }
  s.max_solve_time_s = 0.0;
  REQUIRE(mpc.apply(s).applied);
  CHECK(mpc.solver().settings().max_solve_time_s == 0.004);
}

TEST_CASE("MpcSettings: refused settings keep the ones in force", "[mpc][settings]") {
  const BallbotRobot robot;
  BallbotMpc mpc(robot, shipped_config());
  mpc.set_goal(ball_at(1.0, 0.0));
  BallbotMpc::Settings good = as_configured(5, mpc.goal());
  good.horizon_s = 2.0;
  REQUIRE(mpc.apply(good).applied);
  const auto Q = mpc.solver().cost().running_state_weight();
  const auto K = mpc.lqr().K;
  const State goal = mpc.goal();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();

  struct Bad {
    const char* what;
    BallbotMpc::Settings s;
    const char* error_part;
  };
  std::vector<Bad> bad;
  auto add = [&](const char* what, const char* error_part, auto change) {
    BallbotMpc::Settings s = good;
    s.version = 6;
    s.state_weight_scales.assign(constant(10, 3.0));  // would change the weights if applied
    change(s);
    bad.push_back({what, s, error_part});
  };
  add("horizon NaN", "not finite", [&](BallbotMpc::Settings& s) { s.horizon_s = nan; });
  add("horizon 0", "below one step", [](BallbotMpc::Settings& s) { s.horizon_s = 0.0; });
  add("horizon negative", "below one step", [](BallbotMpc::Settings& s) { s.horizon_s = -1.0; });
  add("horizon beyond max_horizon", "max_horizon", [](BallbotMpc::Settings& s) { s.horizon_s = 5.02; });
  add("goal of 9", "goal_state has the wrong dimension", [](BallbotMpc::Settings& s) {
    s.goal_state.assign(constant(9, 0.0));
  });
  add("goal of 11", "goal_state has the wrong dimension", [](BallbotMpc::Settings& s) {
    s.goal_state.assign(constant(11, 0.0));
  });
  add("goal NaN", "goal_state not finite", [&](BallbotMpc::Settings& s) { s.goal_state.values(3) = nan; });
  add("Q scales of 3", "state_weight_scales has the wrong dimension", [](BallbotMpc::Settings& s) {
    s.state_weight_scales.assign(constant(3, 1.0));
  });
  add("Q scale negative", "state_weight_scales must be", [](BallbotMpc::Settings& s) {
    s.state_weight_scales.values(2) = -1.0;
  });
  add("R scale 0", "input_weight_scales must be", [](BallbotMpc::Settings& s) {
    s.input_weight_scales.assign(constant(3, 0.0));
  });
  add("R scales of 10", "input_weight_scales has the wrong dimension", [](BallbotMpc::Settings& s) {
    s.input_weight_scales.assign(constant(10, 1.0));
  });
  add("H scale infinite", "terminal_weight_scales must be", [&](BallbotMpc::Settings& s) {
    s.terminal_weight_scales.assign(constant(10, 1.0));
    s.terminal_weight_scales.values(0) = inf;
  });
  add("iterations beyond max_iterations", "max_iterations", [](BallbotMpc::Settings& s) { s.iterations = 101; });
  add("cost-to-go above 1", "terminal_cost_to_go must be in [0, 1]", [](BallbotMpc::Settings& s) {
    s.terminal_cost_to_go = 1.5;
  });
  add("cost-to-go negative", "terminal_cost_to_go must be in [0, 1]", [](BallbotMpc::Settings& s) {
    s.terminal_cost_to_go = -0.1;
  });
  add("cost-to-go NaN", "terminal_cost_to_go must be in [0, 1]", [&](BallbotMpc::Settings& s) {
    s.terminal_cost_to_go = nan;
  });
  // Nothing weighs the ball position: no stabilizing LQR (the cost cannot say where to be).
  add("no weight on the ball position", "no stabilizing LQR", [](BallbotMpc::Settings& s) {
    s.state_weight_scales.assign(constant(10, 1.0));
    s.terminal_weight_scales.assign(constant(10, 0.0));
  });

  for (const Bad& b : bad) {
    INFO(b.what);
    const SettingsResult r = mpc.apply(b.s);
    INFO("error: " << r.error);
    CHECK_FALSE(r.applied);
    CHECK(std::string(r.error).find(b.error_part) != std::string::npos);
    CHECK(mpc.settings_version() == 5);
    CHECK(mpc.steps() == 100);
    CHECK(mpc.goal() == goal);
    CHECK(mpc.solver().cost().running_state_weight() == Q);
    CHECK(mpc.lqr().K == K);
    CHECK(mpc.solver().settings().iterations == 4);
    CHECK(mpc.solver().settings().mode == amc::optcon::IterationMode::fixed_iterations);
  }
}

TEST_CASE("MpcSettings: apply and solve allocate nothing, a Riccati apply included", "[mpc][settings][allocation]") {
  const long probe_before = amc::test::allocations();
  int* volatile probe = new int(1);
  delete probe;
  REQUIRE(amc::test::allocations() == probe_before + 1);

  const BallbotRobot robot;
  BallbotMpc mpc(robot, shipped_config());
  mpc.set_goal(ball_at(0.0, 0.0));
  State x = tilted_state();
  std::uint64_t t = kT0;
  REQUIRE(mpc.solve(x, t, 0.005).success);  // the first

  // The messages as the process would hold them, converted before counting.
  std::vector<BallbotMpc::Settings> settings;
  for (int i = 0; i < 6; ++i) {
    BallbotMpc::Settings s = as_configured(static_cast<std::uint64_t>(10 + i), robot.goal_state(ball_at(0.1 * i, 0.0)));
    s.horizon_s = 2.0 + 0.2 * i;
    s.iterations = static_cast<std::uint32_t>(1 + i % 4);
    if (i % 2 == 1) s.state_weight_scales.assign(constant(10, 1.0 + 0.5 * i));  // a Riccati solve
    settings.push_back(s);
  }
  BallbotMpc::Settings refused = settings[0];
  refused.horizon_s = 9.0;

  const long before = amc::test::allocations();
  int applied = 0, riccati = 0, ok = 0;
  for (const BallbotMpc::Settings& s : settings) {
    const SettingsResult r = mpc.apply(s);
    applied += r.applied;
    riccati += r.lqr_recomputed;
    ok += mpc.solve(x, t, 0.005).success;
    x = mpc.nominal_state(1);
    t += 20 * kMs;
  }
  const bool refused_ok = !mpc.apply(refused).applied;
  const long allocations = amc::test::allocations() - before;
  CHECK(applied == 6);
  CHECK(riccati >= 3);
  CHECK(ok == 6);
  CHECK(refused_ok);
  CHECK(allocations == 0);

  // What an apply that solves a Riccati equation costs (median of 21).
  std::vector<double> us;
  BallbotMpc::Settings a = settings[1], b = settings[3];
  for (int i = 0; i < 21; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const SettingsResult r = mpc.apply(i % 2 ? a : b);
    const auto t1 = std::chrono::steady_clock::now();
    REQUIRE(r.lqr_recomputed);
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  std::nth_element(us.begin(), us.begin() + 10, us.end());
  std::printf("MpcSolver::apply with a Riccati solve: %.0f us median\n", us[10]);
  CHECK(us[10] < 50'000.0);  // loose: a shared machine
}
