// MpcNode: states in, a solve, its MpcStatus out; MpcSettings applied or refused.
#include <catch2/catch.hpp>

#include <limits>

#include <cmath>
#include <string>
#include <vector>

#include "amc/mpc/mpc_node.hpp"
#include "mpc_test_support.hpp"

using namespace amc::mpc::test;
using Node = amc::mpc::MpcNode<BallbotRobot>;

namespace {

amc::msg::State state_message(const State& x, std::uint64_t stamp_ns) {
  amc::msg::State m;
  m.x().assign(x.data(), x.data() + 10);
  m.stamp_ns(stamp_ns);
  return m;
}

amc::msg::MpcSettings settings_message(std::uint64_t version, double horizon_s, const std::vector<double>& goal) {
  amc::msg::MpcSettings m;
  m.version(version);
  m.horizon_s(horizon_s);
  m.goal_state(goal);
  m.iterations(4);
  return m;
}

}  // namespace

TEST_CASE("MpcNode: a state, a solve and its MpcStatus, settings of the wrong dimension refused", "[mpc][node]") {
  const BallbotRobot robot;
  Node node(robot, shipped_config(), ball_at(0.5, -0.25));  // shipped: 3 s of 20 ms steps, 2 ms fixed delay
  CHECK(node.solver().goal() == robot.goal_state(ball_at(0.5, -0.25)));
  CHECK_FALSE(node.ready());

  // A state of another robot is ignored.
  amc::msg::State wrong;
  wrong.x().assign(4, 0.0);
  wrong.stamp_ns(kT0);
  CHECK_FALSE(node.on_state(wrong));
  CHECK(node.bad_states() == 1);
  CHECK_FALSE(node.ready());

  const State x = tilted_state();
  REQUIRE(node.on_state(state_message(x, kT0)));
  REQUIRE(node.ready());
  const Node::SolveOutcome& o = node.solve();
  CHECK_FALSE(node.ready());
  REQUIRE(o.success);
  amc::msg::MpcStatus status;
  node.finish(kT0 + 6 * kMs, 0.004, status);
  CHECK(status.solve_seq() == 1);
  CHECK(status.settings_version() == 0);  // as configured
  CHECK(status.success());
  CHECK(status.steps() == 150);
  CHECK(status.horizon_s() == Approx(3.0));
  CHECK(status.step_s() == 0.02);
  CHECK(status.iterations() == 4);
  CHECK(status.measured_stamp_ns() == kT0);
  CHECK(status.predicted_delay_s() == Approx(0.002));  // no solve before: the fixed delay only
  CHECK(status.solve_time_ms() == Approx(4.0));
  REQUIRE(status.start_state().size() == 10);
  REQUIRE(status.predicted_trajectory().size() == (150 + 1) * 10);
  for (int i = 0; i < 10; ++i) {
    CHECK(status.start_state()[static_cast<std::size_t>(i)] == o.x_predicted[i]);
    CHECK(status.predicted_trajectory()[static_cast<std::size_t>(i)] == o.x_predicted[i]);  // the rollout's start
    CHECK(status.predicted_trajectory()[static_cast<std::size_t>(150 * 10 + i)] == node.solver().nominal_state(150)[i]);
  }
  CHECK(node.solves() == 1);
  CHECK(node.failures() == 0);
  // The same stamp again is nothing new to solve from.
  REQUIRE(node.on_state(state_message(x, kT0)));
  CHECK_FALSE(node.ready());

  // New settings: 2 s, the same goal; the next status says so.
  const State g = robot.goal_state(ball_at(0.5, -0.25));
  const amc::mpc::SettingsResult r = node.on_settings(settings_message(5, 2.0, std::vector<double>(g.data(), g.data() + 10)));
  INFO(r.error);
  REQUIRE(r.applied);
  CHECK(r.horizon_changed);
  REQUIRE(node.on_state(state_message(node.solver().nominal_state(1), kT0 + 20 * kMs)));
  REQUIRE(node.ready());
  REQUIRE(node.solve().success);
  node.finish(kT0 + 26 * kMs, 0.003, status);
  CHECK(status.solve_seq() == 2);
  CHECK(status.settings_version() == 5);
  CHECK(status.steps() == 100);
  CHECK(status.horizon_s() == Approx(2.0));
  CHECK(status.predicted_delay_s() == Approx(0.002 + 0.004));  // the fixed delay plus the last solve's time
  CHECK(status.predicted_trajectory().size() == (100 + 1) * 10);

  // A goal of the task's dimension (2) or any other but nx: refused, nothing changes.
  for (const std::size_t n : {std::size_t{2}, std::size_t{9}, std::size_t{11}}) {
    CAPTURE(n);
    const amc::mpc::SettingsResult bad = node.on_settings(settings_message(6, 3.0, std::vector<double>(n, 0.0)));
    CHECK_FALSE(bad.applied);
    CHECK(std::string(bad.error) == "goal_state has the wrong dimension");
    CHECK(node.solver().settings_version() == 5);
    CHECK(node.solver().steps() == 100);
    CHECK(node.solver().goal() == g);
  }
  REQUIRE(node.on_state(state_message(node.solver().nominal_state(1), kT0 + 40 * kMs)));
  REQUIRE(node.solve().success);
  node.finish(kT0 + 46 * kMs, 0.003, status);
  CHECK(status.solve_seq() == 3);
  CHECK(status.settings_version() == 5);
  CHECK(status.steps() == 100);
}

TEST_CASE("MpcNode: a schedule link's measured transit becomes the communication part of delta", "[mpc][node]") {
  const BallbotRobot robot;
  Node node(robot, shipped_config(), ball_at(0.0, 0.0));
  CHECK(node.solver().prediction_delay(0.001) == Approx(0.003));  // fixed_delay_s 2 ms + the last solve
  amc::msg::ScheduleLinkStatus link;
  link.arrival_rate_hz(200);
  link.transit_s_p50(0.0215);
  CHECK(node.on_link_status(link));
  CHECK(node.solver().prediction_delay(0.001) == Approx(0.0225));
  SECTION("a window without schedules or a figure that is no delay changes nothing") {
    amc::msg::ScheduleLinkStatus empty;
    empty.transit_s_p50(0.5);
    CHECK_FALSE(node.on_link_status(empty));
    link.transit_s_p50(std::numeric_limits<double>::quiet_NaN());
    CHECK_FALSE(node.on_link_status(link));
    link.transit_s_p50(-0.001);
    CHECK_FALSE(node.on_link_status(link));
    CHECK(node.solver().prediction_delay(0.001) == Approx(0.0225));
  }
}

TEST_CASE("MpcNode: the heartbeat and the log lines of a report and of settings", "[mpc][node]") {
  const BallbotRobot robot;
  Node node(robot, shipped_config(), ball_at(0.0, 0.0));
  auto check_counters = [](const amc::dds::ComponentHealth& h, double solves, double failures, double rate_hz,
                           double solve_ms) {
    REQUIRE(h.counters.size() == 6);
    CHECK(h.counters[4].name == "communication_delay_ms");
    CHECK(h.counters[4].value == Approx(2.0));  // fixed_delay_s of the shipped mpc.toml
    CHECK(h.counters[5].name == "model_version");
    CHECK(h.counters[5].value == 0);
    CHECK(h.counters[0].name == "solves");
    CHECK(h.counters[0].value == solves);
    CHECK(h.counters[1].name == "failures");
    CHECK(h.counters[1].value == failures);
    CHECK(h.counters[2].name == "rate_hz");
    CHECK(h.counters[2].value == Approx(rate_hz));
    CHECK(h.counters[3].name == "solve_ms_median");
    CHECK(h.counters[3].value == Approx(solve_ms));
  };
  // Before the first state: starting.
  amc::dds::ComponentHealth h = node.health(Node::Report{});
  CHECK(h.health == amc::msg::HEALTH_STARTING);
  CHECK(h.detail == "waiting for the state");
  check_counters(h, 0, 0, 0, 0);

  // Two solves of 4 ms in a 0.5 s window: solving, 4 per second.
  amc::msg::MpcStatus status;
  for (std::uint64_t k = 0; k < 2; ++k) {
    REQUIRE(node.on_state(state_message(tilted_state(), kT0 + k * 20 * kMs)));
    REQUIRE(node.solve().success);
    node.finish(kT0 + k * 20 * kMs + 5 * kMs, 0.004, status);
  }
  const Node::Report r = node.report(0.5);
  REQUIRE(r.solving);
  h = node.health(r);
  CHECK(h.health == amc::msg::HEALTH_OK);
  CHECK(h.detail == "solving");
  check_counters(h, 2, 0, 4, 4);
  CHECK_THAT(node.describe(r), Catch::Matchers::StartsWith("4 solves/s, solve 4 ms median, "));
  CHECK_THAT(node.describe(r), Catch::Matchers::EndsWith(" iterations; 2 solves, 0 failed"));
  // Then a window without a solve: the states stopped coming.
  h = node.health(node.report(1.0));
  CHECK(h.health == amc::msg::HEALTH_DEGRADED);
  CHECK(h.detail == "waiting for the state");
  check_counters(h, 2, 0, 0, 0);

  // Settings: a shorter horizon at a goal 1 m away (the initial LQR re-targeted), then refused ones.
  const State g = robot.goal_state(ball_at(1.0, 0.0));
  const std::vector<double> goal(g.data(), g.data() + 10);
  amc::mpc::SettingsResult s = node.on_settings(settings_message(3, 2.0, goal));
  REQUIRE(s.applied);
  CHECK(node.describe(s) == "settings version 3 applied: horizon 2 s, new goal; initial LQR re-targeted");
  s = node.on_settings(settings_message(4, 2.0, std::vector<double>(9, 0.0)));
  REQUIRE_FALSE(s.applied);
  CHECK(node.describe(s) == "settings version 4 refused: goal_state has the wrong dimension; keeping version 3");
}

namespace {

amc::msg::ModelEstimate estimate_message(std::uint64_t version, const std::vector<double>& values) {
  amc::msg::ModelEstimate m;
  m.version(version);
  m.names({"body_com_offset_x", "body_com_offset_y", "body_mass"});
  m.values(values);
  m.std_devs({5e-5, 5e-5, 0.04});
  return m;
}

}  // namespace

TEST_CASE("robots::goal_state_as: the robot file's goal to the last bit for the same parameters, leaning for an offset",
          "[mpc][node][estimation]") {
  const BallbotRobot robot;
  const BallbotRobot leaning = robot.with_estimated_parameters({0.008, -0.005, 20.526});
  State x = robot.goal_state(ball_at(0.7, -0.3));
  x(3) = 0.25;  // any other coordinate stays as it is
  const State same = amc::robots::goal_state_as(robot, robot, x);
  CHECK((same.array() == x.array()).all());
  const State moved = amc::robots::goal_state_as(robot, leaning, x);
  const State shift = leaning.goal_state(ball_at(0.7, -0.3)) - robot.goal_state(ball_at(0.7, -0.3));
  REQUIRE(shift.norm() > 1e-3);  // the lean of a CoM 9.4 mm off the axis at 0.2 m: ~0.05 rad
  CHECK((moved - x - shift).norm() < 1e-15);
  CHECK(amc::robots::distance(leaning.task_position(moved), ball_at(0.7, -0.3)) < 1e-12);
}

TEST_CASE("MpcNode: a model estimate becomes the solve's model and goal, and later settings' goals lean with it",
          "[mpc][node][estimation]") {
  const BallbotRobot robot;
  Node node(robot, shipped_config(), ball_at(0.0, 0.0));
  const BallbotRobot plant = robot.with_estimated_parameters({0.008, -0.005, 20.526});
  CHECK(node.model_version() == 0);

  const Node::ModelResult r = node.on_model_estimate(estimate_message(3, {0.008, -0.005, 20.526}));
  INFO(r.text);
  REQUIRE(r.applied);
  CHECK(r.text.rfind("model estimate version 3 applied: body_com_offset_x 8 mm", 0) == 0);
  CHECK(node.model_version() == 3);
  CHECK(node.solver().robot().estimated_parameters() == plant.estimated_parameters());
  CHECK((node.solver().goal() - plant.goal_state(ball_at(0.0, 0.0))).norm() < 1e-12);
  // The running reference leans as the goal does (the configured one is upright).
  const State& ref = node.solver().solver().cost().running_state_reference();
  const State lean = plant.goal_state(ball_at(0.0, 0.0)) - robot.goal_state(ball_at(0.0, 0.0));
  CHECK((ref - lean).norm() < 1e-12);

  // The model with which the MPC predicts and solves is the estimate's: at its equilibrium it stays there.
  REQUIRE(node.on_state(state_message(plant.goal_state(ball_at(0.0, 0.0)), kT0)));
  const Node::SolveOutcome& o = node.solve();
  REQUIRE(o.success);
  CHECK((o.x_predicted - plant.goal_state(ball_at(0.0, 0.0))).norm() < 1e-9);
  CHECK(node.solver().nominal_state(node.solver().nominal_steps()).isApprox(plant.goal_state(ball_at(0.0, 0.0)), 1e-6));

  // The supervisor's goal (upright, the robot file's) is moved to the estimate's equilibrium; no refusal.
  const State upright = robot.goal_state(ball_at(0.4, 0.1));
  const auto s = node.on_settings(settings_message(7, 2.0, std::vector<double>(upright.data(), upright.data() + 10)));
  INFO(s.error);
  REQUIRE(s.applied);
  CHECK((node.solver().goal() - plant.goal_state(ball_at(0.4, 0.1))).norm() < 1e-12);
  CHECK_FALSE(s.lqr_recomputed);  // a position move of the same leaning equilibrium: re-targeted

}

TEST_CASE("MpcNode: a model estimate for other parameters, or out of bounds, is refused and changes nothing",
          "[mpc][node][estimation]") {
  const BallbotRobot robot;
  Node node(robot, shipped_config(), ball_at(0.0, 0.0));
  const State goal = node.solver().goal();

  amc::msg::ModelEstimate renamed = estimate_message(1, {0.008, -0.005, 20.526});
  renamed.names()[2] = "ball_mass";
  Node::ModelResult r = node.on_model_estimate(renamed);
  CHECK_FALSE(r.applied);
  CHECK(r.text == "model estimate version 1: parameter 2 is ball_mass, this robot's is body_mass; keeping the "
                  "robot file's model");

  r = node.on_model_estimate(estimate_message(2, {0.008, -0.005}));
  CHECK_FALSE(r.applied);
  CHECK(r.text.find("has 3 names and 2 values; this robot estimates 3") != std::string::npos);

  r = node.on_model_estimate(estimate_message(3, {0.2, 0.0, 18.66}));
  CHECK_FALSE(r.applied);
  CHECK(r.text.find("body_com_offset_x = 0.2 m outside [-0.03, 0.03]") != std::string::npos);

  r = node.on_model_estimate(estimate_message(4, {std::nan(""), 0.0, 18.66}));
  CHECK_FALSE(r.applied);
  CHECK(r.text.find("outside") != std::string::npos);

  CHECK(node.model_version() == 0);
  CHECK(node.solver().robot().estimated_parameters() == robot.estimated_parameters());
  CHECK((node.solver().goal().array() == goal.array()).all());
}
