// The acceptance test of the saturated LQR fallback (issue 7, item 4): the
// RT loop's LQR mode on the simulated ballbot (noise-free), the law held over
// each 5 ms tick as amc-rt-loop holds it, started at rest, upright, far from
// the goal. Plain LQR about the goal asks for a lean proportional to the
// distance and falls far enough away (Neunert et al. 2017, Sec. V-B); the
// clipped law gets there with a bounded tilt. Weights, period and limit are the shipped ones
// (config/mpc.toml's cost, config/rt_loop.toml), built as amc-rt-loop builds them.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "amc/control/controller.hpp"
#include "amc/control/lqr_fallback.hpp"
#include "amc/robots/ballbot_robot.hpp"
#include "amc/robots/registry.hpp"
#include "amc/rt_loop/rt_loop_config.hpp"
#include "amc/sim/simulator.hpp"

using namespace amc;
using robots::BallbotRobot;
using Model = BallbotRobot::Model;
using Controller = control::RtController<Model::nx, Model::nu>;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kFallTilt = 0.8;     // rad, sim.toml's fall_tilt_rad
constexpr double kArrived = 0.05;     // m from the goal
constexpr double kDuration = 30.0;    // s simulated

struct Shipped {
  BallbotRobot robot;
  optcon::MpcConfig mpc;
  rt_loop::RtLoopConfig rt;
  Shipped() {
    const std::string root = AMC_SOURCE_DIR;
    robot = robots::load_robot<BallbotRobot>(root + "/config/robots/rezero.toml");
    mpc = optcon::load_mpc_config(root + "/config/mpc.toml", Model::nx, Model::nu);
    rt = rt_loop::load_rt_loop_config(root + "/config/rt_loop.toml");
  }
};

struct Run {
  bool fell = false;          // tilt above kFallTilt or a non-finite state
  double max_tilt = 0;        // rad, until the fall or the end
  double return_time = -1;    // s after which the ball stays within kArrived of the goal; -1: never
  double final_distance = 0;  // m
  double max_speed = 0;       // m/s of the ball
  double final_tilt = 0;      // rad
  int clipped_ticks = 0;
};

// Starts balanced (upright without a CoM offset) at rest at the origin, goal at goal_m; the RT loop's
// controller in LQR mode at the shipped rate, torques limited as on the robot.
Run run(const Shipped& s, const Eigen::Vector2d& goal_m, double max_position_error_m) {
  const Model& model = s.robot.model();
  const control::FallbackOf<BallbotRobot> law = control::lqr_fallback(
      s.robot, s.mpc, robots::task_point<BallbotRobot>(goal_m.x(), goal_m.y()), s.rt.period_s(), max_position_error_m);
  Controller c(s.rt.controller, law, s.robot.input_lower(), s.robot.input_upper());
  c.request_mode(control::Mode::lqr);
  sim::SimConfig sc;  // input noise zero by default
  sc.fall_tilt_rad = kFallTilt;
  sim::Simulator<BallbotRobot> sim(s.robot, sc, s.robot.goal_state(robots::task_point<BallbotRobot>(0.0, 0.0)));
  const int per_tick = static_cast<int>(std::lround(s.rt.period_s() / sc.step_s));
  REQUIRE(per_tick == 5);
  Controller::Sample sample;
  sample.K.setZero();
  Run r;
  const long steps = std::lround(kDuration / sc.step_s);
  for (long k = 0; k < steps; ++k) {
    if (k % per_tick == 0) {
      const auto t = c.tick(static_cast<std::uint64_t>(k) * 1'000'000, sim.state(), shm::ReadStatus::no_schedule,
                            sample, 0);
      if (t.position_clipped) ++r.clipped_ticks;
      sim.set_torque(t.u);  // held until the next tick
    }
    sim.step();
    const Model::State& x = sim.state();
    if (!x.allFinite()) {
      r.fell = true;
      break;
    }
    r.max_tilt = std::max(r.max_tilt, sim.tilt_rad());
    if (sim.tilt_rad() > kFallTilt) {
      r.fell = true;
      break;
    }
    const double r_ball = s.robot.parameters().ball_radius;
    const Eigen::Vector2d v(r_ball * x(Model::Index::phi_y_rate), -r_ball * x(Model::Index::phi_x_rate));
    r.max_speed = std::max(r.max_speed, v.norm());
    const double d = (model.ball_position(x) - goal_m).norm();
    if (d > kArrived) r.return_time = -1;
    else if (r.return_time < 0) r.return_time = sim.time_s();
    r.final_distance = d;
    r.final_tilt = sim.tilt_rad();
  }
  if (r.fell) r.return_time = -1;
  return r;
}

void report(const char* what, double distance, const Run& r) {
  std::printf("fallback closed loop: %-28s %.2f m: %s, max tilt %.3f rad, return time %.2f s, final distance "
              "%.3f m, max speed %.2f m/s, %d clipped ticks\n",
              what, distance, r.fell ? "FELL" : "stood", r.max_tilt, r.return_time, r.final_distance, r.max_speed,
              r.clipped_ticks);
}

}  // namespace

// Measured with the shipped weights (test_control "[.sweep]"): plain LQR's
// peak tilt grows by ~0.17 rad per metre of distance (0.344 rad from 2 m);
// it still stands from 4.5 m (0.79 rad) and falls from 4.75 m on. So 2 m does
// not make it fall, it only takes it to the tilt bound; 5 m does.
TEST_CASE("fallback closed loop: plain LQR leans 0.34 rad from 2 m and falls from 5 m, the clipped LQR gets there",
          "[control][fallback][closed_loop]") {
  const Shipped s;
  const double limit = s.rt.fallback_max_position_error_m;
  REQUIRE(std::isfinite(limit));
  for (const double d : {2.0, 5.0}) {
    const Eigen::Vector2d goal(d, 0.0);
    const Run plain = run(s, goal, kInf);
    report("plain LQR", d, plain);
    const Run clipped = run(s, goal, limit);
    report("clipped LQR (shipped limit)", d, clipped);
    CAPTURE(d, plain.max_tilt, clipped.max_tilt, clipped.return_time);
    if (d == 2.0) {
      CHECK_FALSE(plain.fell);
      CHECK(plain.max_tilt > 0.3);  // four times the clipped law's lean
    } else {
      CHECK(plain.fell);
    }
    CHECK_FALSE(clipped.fell);
    CHECK(clipped.max_tilt < 0.35);
    CHECK(clipped.max_tilt < 0.5 * plain.max_tilt);
    CHECK(clipped.return_time > 0);
    CHECK(clipped.final_distance < kArrived);
    CHECK(clipped.clipped_ticks > 0);
  }
}

TEST_CASE("fallback closed loop: the clipped LQR from 0.5 m, 1 m, 2 m and 5 m in other directions",
          "[control][fallback][closed_loop]") {
  const Shipped s;
  const double limit = s.rt.fallback_max_position_error_m;
  for (const auto& goal : {Eigen::Vector2d(0.5, 0.0), Eigen::Vector2d(0.0, 1.0), Eigen::Vector2d(-1.2, -1.6),
                           Eigen::Vector2d(3.0, -4.0)}) {
    const Run r = run(s, goal, limit);
    report("clipped LQR (shipped limit)", goal.norm(), r);
    CAPTURE(goal.x(), goal.y(), r.max_tilt, r.return_time);
    CHECK_FALSE(r.fell);
    CHECK(r.max_tilt < 0.35);
    CHECK(r.return_time > 0);
    CHECK(r.final_distance < kArrived);
  }
}

// The LQR about the goal state of a robot with a CoM offset: the goal is the
// equilibrium lean (upright is none, and discrete_lqr refuses it), where
// the same law holds the robot, model and plant alike.
TEST_CASE("fallback closed loop: with a CoM offset the LQR is about the leaning goal and holds it",
          "[control][fallback][closed_loop]") {
  Shipped s;
  model::BallbotParameters p = s.robot.parameters();
  p.body_com_offset_x = 0.008;
  p.body_com_offset_y = -0.005;
  s.robot = BallbotRobot(p);
  const auto origin = robots::task_point<BallbotRobot>(0.0, 0.0);
  const double lean = s.robot.tilt(s.robot.goal_state(origin));
  REQUIRE(lean > 0.04);

  optcon::QuadraticCost<Model::nx, Model::nu> cost;
  optcon::apply_cost_config(s.mpc.cost, cost);
  Eigen::Matrix<double, Model::nx, Model::nx> Q;
  Eigen::Matrix<double, Model::nu, Model::nu> Rw;
  optcon::lqr_weights_from_cost(cost, s.rt.period_s(), Q, Rw);
  const model::Rk4Discretization<Model> rk4(s.robot.model(), s.rt.period_s());
  CHECK(optcon::discrete_lqr(rk4, Model::State::Zero(), s.robot.equilibrium_input(), Q, Rw).status ==
        optcon::LqrStatus::not_an_equilibrium);
  CHECK(optcon::discrete_lqr(rk4, s.robot.goal_state(origin), s.robot.equilibrium_input(), Q, Rw).ok());

  const Run r = run(s, Eigen::Vector2d(1.0, 0.5), s.rt.fallback_max_position_error_m);
  report("clipped LQR, CoM offset", std::hypot(1.0, 0.5), r);
  CHECK_FALSE(r.fell);
  CHECK(r.final_distance < 1e-3);
  CHECK(r.final_tilt == Approx(lean).epsilon(1e-3));
}

// Hidden (run with test_control "[.sweep]"): the measurements behind the
// distance of the test above and the shipped limit.
TEST_CASE("fallback closed loop: sweep of distance and limit", "[.sweep]") {
  const Shipped s;
  for (int i = 0; i <= 16; ++i) {
    const double d = 2.0 + 0.25 * i;
    report("plain LQR", d, run(s, Eigen::Vector2d(d, 0.0), kInf));
  }
  for (double limit : {0.1, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0}) {
    char what[64];
    std::snprintf(what, sizeof what, "clipped LQR, limit %.2f m", limit);
    for (double d : {1.0, 3.0, 5.0, 10.0}) report(what, d, run(s, Eigen::Vector2d(d, 0.0), limit));
  }
}
