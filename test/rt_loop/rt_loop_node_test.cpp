// RtLoopNode, the non-RT side: what a tick did as State and AppliedInput
// messages (mode, fallback, schedule age), mode changes reported once, mode
// commands, and the supervisor's settings re-targeting the LQR fallback.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "amc/control/lqr_fallback.hpp"
#include "amc/robots/ballbot_robot.hpp"
#include "amc/robots/registry.hpp"
#include "amc/rt_loop/rt_loop_node.hpp"
#include "amc/shm/gain_schedule.hpp"

using namespace amc;
using robots::BallbotRobot;
using Node = rt_loop::RtLoopNode<BallbotRobot>;
using State = Node::State;
using Port = Node::Port;
using Reader = Node::Reader;

namespace {

constexpr std::uint64_t kT0 = 10'000'000'000ull;  // 10 s on the monotonic clock
constexpr std::uint64_t kMs = 1'000'000ull;

std::string name(const char* what) { return "/amc_test_node_" + std::to_string(getpid()) + "_" + what; }

robots::TaskPoint at(double x, double y) { return robots::task_point<BallbotRobot>(x, y); }

// Timing limits set here, not read from the shipped file, so the ticks below
// fall on the intended side of them.
rt_loop::RtLoopConfig rt_config() {
  rt_loop::RtLoopConfig c;
  c.rate_hz = 200;
  c.controller = {0.1, 0.1};
  c.sensor_timeout_s = 0.02;
  c.fallback_max_position_error_m = 0.5;
  return c;
}

struct Setup {
  BallbotRobot robot = robots::load_robot<BallbotRobot>(std::string(AMC_SOURCE_DIR) + "/config/robots/rezero.toml");
  optcon::MpcConfig mpc = optcon::load_mpc_config(std::string(AMC_SOURCE_DIR) + "/config/mpc.toml", 10, 3);
  rt_loop::RtLoopConfig rt = rt_config();
  std::string port_name, gains_name;
  Port robot_side;
  Port controller_side;
  rt_loop::ReaderHandover<Reader> schedules;
  Node node;
  explicit Setup(const char* what)
      : port_name(name((std::string(what) + "_port").c_str())),
        gains_name(name((std::string(what) + "_gains").c_str())),
        robot_side(port_name, Port::Side::robot),
        controller_side(port_name, Port::Side::controller),
        node(robot, rt, mpc, at(0.0, 0.0), controller_side, schedules) {}
};

// A slightly tilted, moving state near the origin.
State tilted() {
  State x = State::Zero();
  x(BallbotRobot::Model::Index::theta_x) = 0.02;
  x(BallbotRobot::Model::Index::theta_y_rate) = -0.1;
  x(BallbotRobot::Model::Index::phi_y) = 0.5;
  return x;
}

// 10 steps of 20 ms from start_ns with u = (100, 0.5, -0.5): the first torque saturates.
void publish_schedule(shm::GainScheduleWriter& w, std::uint64_t id, std::uint64_t start_ns, std::uint64_t now_ns) {
  std::vector<double> gains(10 * 3 * 11, 0.0), states(10 * 10, 0.0);
  for (int k = 0; k < 10; ++k) {
    double* g = gains.data() + k * 33;  // row-major 3 x 11
    g[0] = 100.0;
    g[11] = 0.5;
    g[22] = -0.5;
  }
  w.publish({id, start_ns, 0.02, 10}, gains.data(), states.data(), now_ns);
}

msg::ModeCommand mode_command(msg::ControlMode m) {
  msg::ModeCommand c;
  c.mode(m);
  c.issuer("test");
  return c;
}

msg::MpcSettings settings_with_goal(const std::vector<double>& goal) {
  msg::MpcSettings m;
  m.version(1);
  m.horizon_s(3.0);
  m.goal_state(goal);
  m.iterations(4);
  return m;
}

msg::MpcSettings settings_at(const BallbotRobot& robot, double x, double y) {
  const State g = robot.goal_state(at(x, y));
  return settings_with_goal(std::vector<double>(g.data(), g.data() + 10));
}

}  // namespace

TEST_CASE("RtLoopNode: a tick as State and AppliedInput messages, a mode change reported once", "[rt_loop][node]") {
  Setup s("record");
  Node& node = s.node;
  msg::State state;
  msg::AppliedInput input;
  std::optional<Node::ModeChange> change;

  // No sensor state yet: HOLD, no State message.
  Node::Record r = node.tick(kT0);
  CHECK_FALSE(node.on_record(r, state, input, change));
  CHECK(state.x().empty());
  REQUIRE(input.u().size() == 3);
  CHECK(input.u() == std::vector<double>{0.0, 0.0, 0.0});
  CHECK(input.stamp_ns() == kT0);
  CHECK(input.mode() == msg::MODE_HOLD);
  CHECK(input.fallback() == static_cast<std::uint16_t>(control::Fallback::state_stale));
  CHECK(input.schedule_seq() == 0);
  CHECK(input.schedule_age_s() == -1);
  CHECK(input.state_stamp_ns() == 0);  // computed from no state
  REQUIRE(change);
  CHECK(change->mode == ControlMode::hold);
  CHECK(change->fallback == control::Fallback::state_stale);
  CHECK(change->tick_ns == kT0);
  // The same again: nothing to report.
  r = node.tick(kT0 + 5 * kMs);
  node.on_record(r, state, input, change);
  CHECK_FALSE(change);

  // A state, no schedule: the LQR fallback about the goal, reported as a change.
  const State x = tilted();
  s.robot_side.write_state(kT0 + 9 * kMs, x);
  r = node.tick(kT0 + 10 * kMs);
  REQUIRE(node.on_record(r, state, input, change));
  REQUIRE(state.x().size() == 10);
  for (int i = 0; i < 10; ++i) CHECK(state.x()[static_cast<std::size_t>(i)] == x[i]);
  CHECK(state.stamp_ns() == kT0 + 9 * kMs);
  CHECK(input.stamp_ns() == kT0 + 10 * kMs);
  CHECK(input.state_stamp_ns() == state.stamp_ns());  // the state the input was computed from
  CHECK(input.mode() == msg::MODE_LQR);
  CHECK(input.fallback() == static_cast<std::uint16_t>(control::Fallback::no_schedule));
  CHECK(input.schedule_age_s() == -1);
  // The law amc-rt-loop builds: the LQR of the MPC's cost at the tick period, about the origin.
  const auto law = control::lqr_fallback(s.robot, s.mpc, at(0.0, 0.0), s.rt.period_s(), 0.5);
  const BallbotRobot::Input u_lqr = law.eval(x);
  REQUIRE(u_lqr.cwiseAbs().maxCoeff() < s.robot.parameters().max_motor_torque);  // not saturated
  for (int i = 0; i < 3; ++i) CHECK(input.u()[static_cast<std::size_t>(i)] == Approx(u_lqr[i]).margin(1e-12));
  CHECK_FALSE(input.saturated());
  REQUIRE(change);
  CHECK(change->mode == ControlMode::lqr);
  CHECK(change->fallback == control::Fallback::no_schedule);
  CHECK(node.mode() == ControlMode::lqr);
  CHECK(node.fallbacks() == 0);  // HOLD -> LQR is not a fallback from the MPC

  // A schedule that started 20 ms ago: MPC, its id and age, saturated.
  shm::GainScheduleWriter writer(s.gains_name, {10, 3, 50});
  publish_schedule(writer, 7, kT0 + 10 * kMs, kT0 + 10 * kMs);
  s.schedules.offer(std::make_unique<Reader>(s.gains_name, shm::Interpolation::linear));
  s.robot_side.write_state(kT0 + 29 * kMs, x);
  r = node.tick(kT0 + 30 * kMs);
  REQUIRE(node.on_record(r, state, input, change));
  CHECK(input.mode() == msg::MODE_MPC);
  CHECK(input.fallback() == static_cast<std::uint16_t>(control::Fallback::none));
  CHECK(input.schedule_seq() == 7);
  CHECK(input.schedule_age_s() == Approx(0.02).margin(1e-9));
  CHECK(input.saturated());
  CHECK(input.u()[0] == s.robot.parameters().max_motor_torque);
  CHECK(input.u()[1] == Approx(0.5));
  CHECK(input.u()[2] == Approx(-0.5));
  REQUIRE(change);
  CHECK(change->mode == ControlMode::mpc);
  CHECK(change->fallback == control::Fallback::none);
  // Another MPC tick: no change; the age grows.
  s.robot_side.write_state(kT0 + 34 * kMs, x);
  r = node.tick(kT0 + 35 * kMs);
  node.on_record(r, state, input, change);
  CHECK_FALSE(change);
  CHECK(input.schedule_age_s() == Approx(0.025).margin(1e-9));

  // Past its last step (200 ms after its start): LQR, schedule_expired, one fallback counted.
  s.robot_side.write_state(kT0 + 249 * kMs, x);
  r = node.tick(kT0 + 250 * kMs);
  REQUIRE(node.on_record(r, state, input, change));
  CHECK(input.mode() == msg::MODE_LQR);
  CHECK(input.fallback() == static_cast<std::uint16_t>(control::Fallback::schedule_expired));
  CHECK(input.schedule_age_s() == -1);
  REQUIRE(change);
  CHECK(change->mode == ControlMode::lqr);
  CHECK(change->fallback == control::Fallback::schedule_expired);
  CHECK(change->tick_ns == kT0 + 250 * kMs);
  CHECK(node.fallbacks() == 1);
  CHECK(node.fallback() == control::Fallback::schedule_expired);

  // The status: the mode and fallbacks seen, the MPC's writer (this process) alive.
  msg::RtLoopStatus status;
  node.fill_status(rt_loop::PeriodStatistics(20.0), status);
  CHECK(status.mode() == msg::MODE_LQR);
  CHECK(status.fallbacks() == 1);
  CHECK(status.schedule_age_s() == -1);
  CHECK(status.writer_alive());
  CHECK(status.rate_hz() == 200);
}

TEST_CASE("RtLoopNode: a mode command is requested, one of an unknown mode ignored", "[rt_loop][node]") {
  Setup s("mode");
  Node& node = s.node;
  CHECK(node.controller().requested_mode() == ControlMode::mpc);
  CHECK(node.on_mode_command(mode_command(msg::MODE_LQR)) == ControlMode::lqr);
  CHECK(node.controller().requested_mode() == ControlMode::lqr);
  // A value this build's IDL does not define (a newer peer's): nothing, and LQR stays requested.
  CHECK_FALSE(node.on_mode_command(mode_command(static_cast<msg::ControlMode>(7))).has_value());
  CHECK(node.controller().requested_mode() == ControlMode::lqr);
  s.robot_side.write_state(kT0 - kMs, tilted());
  CHECK(node.tick(kT0).mode == ControlMode::lqr);
  CHECK(node.on_mode_command(mode_command(msg::MODE_HOLD)) == ControlMode::hold);
  CHECK(node.controller().requested_mode() == ControlMode::hold);
  CHECK(node.tick(kT0).mode == ControlMode::hold);
  CHECK(node.on_mode_command(mode_command(msg::MODE_MPC)) == ControlMode::mpc);
  CHECK(node.controller().requested_mode() == ControlMode::mpc);
}

TEST_CASE("RtLoopNode: the settings' goal re-targets the fallback, only moves of 5 cm or more are reported",
          "[rt_loop][node]") {
  Setup s("settings");
  Node& node = s.node;
  const BallbotRobot& robot = s.robot;
  node.request_mode(ControlMode::lqr);
  const auto K0 = node.controller().fallback().K();
  CHECK(robots::distance(node.fallback_goal(), at(0.0, 0.0)) < 1e-12);

  // Re-targeted, and the tick uses the new goal: at rest, upright at it, no torque.
  auto check_holds = [&](double x, double y) {
    CHECK(robots::distance(node.fallback_goal(), at(x, y)) < 1e-12);
    const State g = robot.goal_state(at(x, y));
    s.robot_side.write_state(kT0, g);
    const Node::Record r = node.tick(kT0 + kMs);
    REQUIRE(r.mode == ControlMode::lqr);
    CHECK(node.controller().fallback().goal() == g);
    CHECK(node.controller().fallback().K() == K0);  // the same gains: no new Riccati solve
    for (int i = 0; i < 3; ++i) CHECK(std::abs(r.u[i]) < 1e-12);
  };

  // 3 cm from the start goal: re-targeted, not reported.
  CHECK_FALSE(node.on_settings(settings_at(robot, 0.03, 0.0)).has_value());
  check_holds(0.03, 0.0);
  // 6 cm from the start goal (the last one told): reported.
  const auto p1 = node.on_settings(settings_at(robot, 0.06, 0.0));
  REQUIRE(p1.has_value());
  CHECK(robots::distance(*p1, at(0.06, 0.0)) < 1e-12);
  check_holds(0.06, 0.0);
  // 4 cm from that one, then 5.5 cm: the first only re-targets, the second is reported.
  CHECK_FALSE(node.on_settings(settings_at(robot, 0.06, 0.04)).has_value());
  check_holds(0.06, 0.04);
  const auto p2 = node.on_settings(settings_at(robot, 0.06, 0.055));
  REQUIRE(p2.has_value());
  CHECK(robots::distance(*p2, at(0.06, 0.055)) < 1e-12);
  check_holds(0.06, 0.055);
  // The same goal again: nothing.
  CHECK_FALSE(node.on_settings(settings_at(robot, 0.06, 0.055)).has_value());

  // Refused, the fallback's goal unchanged: another dimension, a non-finite value.
  CHECK_FALSE(node.on_settings(settings_with_goal(std::vector<double>(9, 0.0))).has_value());
  CHECK_FALSE(node.on_settings(settings_with_goal(std::vector<double>(11, 0.0))).has_value());
  std::vector<double> nan_goal(10, 0.0);
  nan_goal[6] = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(node.on_settings(settings_with_goal(nan_goal)).has_value());
  check_holds(0.06, 0.055);
  // Empty (the supervisor's "keep the goal"): the same.
  CHECK_FALSE(node.on_settings(settings_with_goal({})).has_value());
  check_holds(0.06, 0.055);
}

TEST_CASE("RtLoopNode: the heartbeat and the log lines of mode changes, mode requests and tick statistics",
          "[rt_loop][node]") {
  Setup s("health");
  Node& node = s.node;
  msg::State state;
  msg::AppliedInput input;
  std::optional<Node::ModeChange> change;

  // A state, no schedule: LQR because there is none, told as a warning at the tick's own time.
  s.robot_side.write_state(kT0 - kMs, tilted());
  node.on_record(node.tick(kT0), state, input, change);
  REQUIRE(change);
  CHECK(change->level() == log::Level::warn);
  // Logged 1.5 s after the tick: the line names the tick's wall time.
  const auto wall_now = std::chrono::system_clock::time_point(std::chrono::seconds(1'800'000'000));
  CHECK(change->describe(kT0 + 1'500 * kMs, wall_now) ==
        "mode LQR: no schedule (tick at " + log::utc_stamp(wall_now - std::chrono::milliseconds(1500)) + ")");
  const Node::ModeChange mpc{ControlMode::mpc, control::Fallback::none, kT0};
  CHECK(mpc.level() == log::Level::info);
  CHECK(mpc.describe(kT0, wall_now) == "mode MPC (tick at " + log::utc_stamp(wall_now) + ")");

  rt_loop::PeriodStatistics stats(20.0);
  stats.record(15'000, false);
  stats.record(35'000, false);
  dds::ComponentHealth h = node.health(stats, 0);
  CHECK(h.health == msg::HEALTH_OK);
  CHECK(h.detail == "mode LQR (no schedule)");
  REQUIRE(h.counters.size() == 5);
  CHECK(h.counters[0].name == "ticks");
  CHECK(h.counters[0].value == 2);
  CHECK(h.counters[1].name == "overruns");
  CHECK(h.counters[1].value == 0);
  CHECK(h.counters[2].name == "fallbacks");
  CHECK(h.counters[2].value == 0);
  CHECK(h.counters[3].name == "dropped_records");
  CHECK(h.counters[3].value == 0);
  CHECK(h.counters[4].name == "model_version");
  CHECK(h.counters[4].value == 0);
  // A record the RT thread could not hand over, or an overrun: degraded.
  h = node.health(stats, 3);
  CHECK(h.health == msg::HEALTH_DEGRADED);
  CHECK(h.counters[3].value == 3);
  stats.record(6'000'000, true);
  CHECK(node.health(stats, 0).health == msg::HEALTH_DEGRADED);
  CHECK(rt_loop::describe(stats) == "3 ticks: 1 overruns, period error p50 40 us, p99 6000 us, max 6000 us");

  // A mode request as the RT loop logs it: with its reason, or without; an unknown mode ignored.
  msg::ModeCommand c = mode_command(msg::MODE_LQR);
  c.reason("MPC silent for 0.1 s");
  CHECK(rt_loop::describe(c, node.on_mode_command(c)) == "mode LQR requested by test: MPC silent for 0.1 s");
  c = mode_command(static_cast<msg::ControlMode>(7));
  CHECK(rt_loop::describe(c, node.on_mode_command(c)) == "mode (unknown: ignored) requested by test");

  // Held: no fallback in the detail.
  node.request_mode(ControlMode::hold);
  s.robot_side.write_state(kT0 + 4 * kMs, tilted());
  node.on_record(node.tick(kT0 + 5 * kMs), state, input, change);
  CHECK(node.health(stats, 0).detail == "mode HOLD");
}

TEST_CASE("RtLoopNode: a model estimate re-designs the fallback about the estimate's leaning equilibrium",
          "[rt_loop][node][estimation]") {
  Setup s("estimate");
  Node& node = s.node;
  const BallbotRobot& robot = s.robot;
  const BallbotRobot plant = robot.with_estimated_parameters({0.008, -0.005, 20.526});
  node.request_mode(ControlMode::lqr);
  REQUIRE(node.on_settings(settings_at(robot, 0.3, 0.0)).has_value());
  const auto K0 = node.controller().fallback().K();

  // At the plant's equilibrium the robot file's fallback pushes (it calls it tilted) ...
  const State lean = plant.goal_state(at(0.3, 0.0));
  s.robot_side.write_state(kT0, lean);
  Node::Record r = node.tick(kT0 + kMs);
  REQUIRE(r.mode == ControlMode::lqr);
  CHECK(Eigen::Map<const Eigen::Vector3d>(r.u).norm() > 0.1);

  msg::ModelEstimate m;
  m.version(2);
  m.names({"body_com_offset_x", "body_com_offset_y", "body_mass"});
  m.values({0.008, -0.005, 20.526});
  const Node::ModelResult applied = node.on_model_estimate(m);
  INFO(applied.text);
  REQUIRE(applied.applied);
  CHECK(applied.text == "model estimate version 2 applied to the LQR fallback");
  CHECK(node.model_version() == 2);
  CHECK((node.fallback_goal_state() - lean).norm() < 1e-12);
  CHECK(robots::distance(node.fallback_goal(), at(0.3, 0.0)) < 1e-12);

  // ... the estimate's holds it with no torque, its gains designed for the heavier body.
  s.robot_side.write_state(kT0 + 5 * kMs, lean);
  r = node.tick(kT0 + 6 * kMs);
  REQUIRE(r.mode == ControlMode::lqr);
  CHECK(Eigen::Map<const Eigen::Vector3d>(r.u).norm() < 1e-9);
  CHECK((node.controller().fallback().goal() - lean).norm() < 1e-12);
  CHECK((node.controller().fallback().K() - K0).norm() > 1e-3);

  // The supervisor's next (upright) goal leans with the estimate in force.
  REQUIRE(node.on_settings(settings_at(robot, 0.0, 0.4)).has_value());
  CHECK((node.fallback_goal_state() - plant.goal_state(at(0.0, 0.4))).norm() < 1e-12);

  // Refused: another robot's parameters; the fallback stays the estimate's.
  m.version(3);
  m.names()[0] = "cart_mass";
  const Node::ModelResult refused = node.on_model_estimate(m);
  CHECK_FALSE(refused.applied);
  CHECK(refused.text == "model estimate version 3: parameter 0 is cart_mass, this robot's is body_com_offset_x; the "
                        "fallback keeps its model");
  CHECK(node.model_version() == 2);
}
