// RunSummary for any robot (its RobotDescription: the shipped ballbot and
// cart-pole files): tilt, falls and max tilt only from when the robot was
// first up, the swing-up time, the distance to the goal in task space; the
// MPC, RT and heartbeat figures; the estimator's last estimate; the
// nearest-rank median.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "amc/common/statistics.hpp"
#include "amc/monitor/run_summary.hpp"

using namespace amc::monitor;
using amc::ControlMode;
using amc::robots::TaskPoint;

namespace {
constexpr std::uint64_t s_ns = 1'000'000'000ull;

std::shared_ptr<const amc::robots::RobotDescription> ballbot() {
  static const std::shared_ptr<const amc::robots::RobotDescription> d =
      amc::robots::load_description(std::string(AMC_SOURCE_DIR) + "/config/robots/rezero.toml");
  return d;
}
std::shared_ptr<const amc::robots::RobotDescription> cartpole() {
  static const std::shared_ptr<const amc::robots::RobotDescription> d =
      amc::robots::load_description(std::string(AMC_SOURCE_DIR) + "/config/robots/cartpole.toml");
  return d;
}
TaskPoint point(double x) {
  TaskPoint p(1);
  p << x;
  return p;
}
TaskPoint point(double x, double y) {
  TaskPoint p(2);
  p << x, y;
  return p;
}

RunSummary ballbot_run() { return RunSummary({ballbot(), {}, -1}); }

void feed_state(RunSummary& run, std::uint64_t t, double theta_x, double theta_y, double phi_x = 0, double phi_y = 0) {
  const double x[10] = {theta_x, 0, theta_y, 0, 0, 0, phi_x, 0, phi_y, 0};
  run.on_true_state(t, x);
}
// Cart at p, pole at angle th (pi: upright, 0: hanging).
void feed_cart(RunSummary& run, std::uint64_t t, double p, double th) {
  const double x[4] = {p, 0, th, 0};
  run.on_true_state(t, x);
}
}  // namespace

TEST_CASE("the ballbot's tilt of R = Rz Ry Rx is acos(cos th_x cos th_y)") {
  const auto& d = *ballbot();
  auto tilt = [&](double x, double y) {
    const double s[10] = {x, 0, y, 0, 0.7, 0, 0, 0, 0, 0};  // yaw does not tilt
    return d.tilt(s);
  };
  CHECK(tilt(0, 0) == 0);
  CHECK(tilt(0.3, 0) == Approx(0.3));
  CHECK(tilt(0, -0.3) == Approx(0.3));
  // Body z = Ry Rx e_z = (cos x sin y, -sin x, cos x cos y).
  const double x = 0.2, y = 0.25;
  const double expected = std::atan2(std::hypot(std::cos(x) * std::sin(y), std::sin(x)), std::cos(x) * std::cos(y));
  CHECK(tilt(x, y) == Approx(expected).epsilon(1e-12));
}

TEST_CASE("run summary (ballbot): tilt, falls with hysteresis, distance to goal in the plane") {
  RunSummary run({ballbot(), point(1.0, 0.0), -1});  // the robot's fall limit: 0.8 rad
  feed_state(run, 10 * s_ns, 0.1, 0);
  feed_state(run, 11 * s_ns, 0.9, 0);   // fell
  feed_state(run, 12 * s_ns, 0.85, 0);  // still down: not a second fall
  feed_state(run, 13 * s_ns, 0.5, 0);   // above half the limit: not up again
  feed_state(run, 14 * s_ns, 0.81, 0);
  feed_state(run, 15 * s_ns, 0.1, 0);   // up
  feed_state(run, 16 * s_ns, 1.0, 0);   // second fall
  // Ball at (r phi_y, -r phi_x) = (0.125 * 8, 0) = (1, 0): at the goal.
  feed_state(run, 17 * s_ns, 0.0, 0.0, 0.0, 8.0);
  Summary s = run.summary(17 * s_ns);
  CHECK(s.falls == 2);
  CHECK(s.max_tilt_rad == Approx(1.0));
  CHECK(s.final_goal_distance_m == Approx(0.0).margin(1e-12));
  CHECK(s.duration_s == Approx(7.0));
  // Ball at (0, 1): sqrt(2) from the goal, Euclidean in the task plane.
  feed_state(run, 18 * s_ns, 0.0, 0.0, -8.0, 0.0);
  s = run.summary(18 * s_ns);
  CHECK(s.final_goal_distance_m == Approx(std::sqrt(2.0)).epsilon(1e-12));
  // The goal moved: distances from then on are to it.
  run.set_goal(point(0.0, 1.0));
  feed_state(run, 19 * s_ns, 0.0, 0.0, -8.0, 0.0);
  CHECK(run.summary(19 * s_ns).final_goal_distance_m == Approx(0.0).margin(1e-12));
}

TEST_CASE("run summary (ballbot): max tilt and falls only count once the robot was up") {
  RunSummary run({ballbot(), {}, 0.3});  // a fall limit of its own: up is below 0.15 rad
  feed_state(run, 1 * s_ns, 0.5, 0);   // starts lying beyond the limit: not a fall
  feed_state(run, 2 * s_ns, 0.2, 0);   // within the limit, not yet below half of it: not up
  feed_state(run, 3 * s_ns, 0.4, 0);
  Summary s = run.summary(3 * s_ns);
  CHECK(s.falls == 0);
  CHECK(s.max_tilt_rad == 0.0);
  feed_state(run, 4 * s_ns, 0.1, 0);   // up
  feed_state(run, 5 * s_ns, 0.25, 0);
  s = run.summary(5 * s_ns);
  CHECK(s.falls == 0);
  CHECK(s.max_tilt_rad == Approx(0.25));
  feed_state(run, 6 * s_ns, 0.35, 0);  // beyond 0.3 after it was up
  s = run.summary(6 * s_ns);
  CHECK(s.falls == 1);
  CHECK(s.max_tilt_rad == Approx(0.35));
}

TEST_CASE("run summary (cart-pole): a hanging pole is not a fall, swing-up time, distance on the rail") {
  constexpr double pi = std::numbers::pi;
  RunSummary run({cartpole(), point(0.5), -1});  // the pole's limit: 0.6 rad from upright
  const std::uint64_t t0 = 100 * s_ns;
  const std::uint64_t dt = s_ns / 100;  // 100 Hz
  std::uint64_t t = t0;
  // 2 s hanging (tilt pi) and swinging up through the horizontal: neither falls nor max tilt.
  for (int i = 0; i < 200; ++i, t += dt) feed_cart(run, t, 0.0, pi * i / 200.0 * 0.9);
  Summary s = run.summary(t);
  CHECK(s.falls == 0);
  CHECK(s.max_tilt_rad == 0.0);
  CHECK(s.swing_up_s == -1);
  // Within 0.1 rad from 2.00 s, for 0.9 s only: not yet up for the swing-up figure.
  const std::uint64_t first_up = t;
  for (int i = 0; i < 90; ++i, t += dt) feed_cart(run, t, 0.0, pi + 0.08 * std::sin(i * 0.3));
  feed_cart(run, t, 0.0, pi - 0.15);  // out of the band (but up: 0.15 < 0.3)
  t += dt;
  CHECK(run.summary(t).swing_up_s == -1);
  CHECK(run.summary(t).max_tilt_rad == Approx(0.15));
  // Within 0.1 rad again from here, for 1.5 s: swung up from here on.
  const std::uint64_t up_from = t;
  for (int i = 0; i < 150; ++i, t += dt) feed_cart(run, t, 0.2, pi + 0.09 * std::cos(i * 0.2));
  s = run.summary(t);
  CHECK(first_up - t0 == 200 * dt);
  CHECK(s.swing_up_s == Approx(static_cast<double>(up_from - t0) * 1e-9).margin(1e-12));
  CHECK(s.falls == 0);
  // Cart at 0.2, goal at 0.5.
  CHECK(s.final_goal_distance_m == Approx(0.3).epsilon(1e-12));
  // Beyond 0.6 rad after it was up: a fall; the swing-up time stays the first one.
  feed_cart(run, t, 0.2, pi + 0.7);
  t += dt;
  feed_cart(run, t, 0.2, pi + 1.5);
  s = run.summary(t);
  CHECK(s.falls == 1);
  CHECK(s.max_tilt_rad == Approx(1.5));
  CHECK(s.swing_up_s == Approx(static_cast<double>(up_from - t0) * 1e-9).margin(1e-12));
  // Hanging once more (tilt pi, wrapped from th = 0 and from th = 2 pi alike): the same fall, not another.
  feed_cart(run, t += dt, 0.2, 2 * pi);
  feed_cart(run, t += dt, 0.2, 0.0);
  CHECK(run.summary(t).falls == 1);
  CHECK(run.summary(t).max_tilt_rad == Approx(pi));
  // A state of another dimension (a ballbot's) is ignored.
  const double ten[10] = {};
  run.on_true_state(t += dt, ten);
  CHECK(run.summary(t).final_goal_distance_m == Approx(0.3).epsilon(1e-12));
  CHECK_THAT(run.summary(t).line(), Catch::Contains("up (within 0.1 rad for 1 s) from 2.910 s"));
}

TEST_CASE("run summary: settings are checked against the robot") {
  CHECK_THROWS_AS(RunSummary({nullptr, {}, -1}), std::invalid_argument);
  CHECK_THROWS_AS(RunSummary({cartpole(), point(0.5, 0.0), -1}), std::invalid_argument);  // the rail has one axis
  CHECK_THROWS_AS(RunSummary({ballbot(), point(0.5), -1}), std::invalid_argument);
  // No goal: the task space's origin.
  RunSummary run({cartpole(), {}, -1});
  feed_cart(run, 1 * s_ns, -0.25, std::numbers::pi);
  CHECK(run.summary(1 * s_ns).final_goal_distance_m == Approx(0.25));
  CHECK(run.summary(1 * s_ns).line().find("never up within 0.1 rad for 1 s") != std::string::npos);
}

TEST_CASE("run summary: MPC rate per whole second, fallback time after the first MPC tick") {
  RunSummary run = ballbot_run();
  // 100 solves/s for 3 s, then 50/s for 2 s.
  std::uint64_t t = 100 * s_ns;
  std::uint64_t seq = 0;
  for (int i = 0; i < 300; ++i) run.on_mpc_status(t + i * (s_ns / 100), ++seq, true, 2.0 + i % 3, 3.0, 0, 0, 0);
  for (int i = 0; i < 100; ++i) {
    run.on_mpc_status(t + 3 * s_ns + i * (s_ns / 50), ++seq, i != 5, 4.0, 3.0, 7, 0.01, 0.05);
  }
  // The RT loop: LQR during start-up (not counted), MPC, then 0.5 s of LQR, MPC again.
  const std::uint64_t tick = 5'000'000;  // 200 Hz
  std::uint64_t u = t;
  for (int i = 0; i < 100; ++i, u += tick) run.on_applied_input(u, ControlMode::lqr);
  for (int i = 0; i < 100; ++i, u += tick) run.on_applied_input(u, ControlMode::mpc);
  for (int i = 0; i < 100; ++i, u += tick) run.on_applied_input(u, ControlMode::lqr);
  for (int i = 0; i < 10; ++i, u += tick) run.on_applied_input(u, ControlMode::mpc);
  const Summary s = run.summary(t + 5 * s_ns);
  CHECK(s.mpc_rate_hz_median == 100);  // seconds 0..3 of [100, 100, 100, 50]
  // 100 x 2, 100 x 3, 200 x 4 ms: of the middle two (3 and 4) the upper, not their mean.
  CHECK(s.mpc_solve_ms_median == 4.0);
  CHECK(s.mpc_solves == 400);
  CHECK(s.mpc_failed_solves == 1);
  CHECK(s.prediction_error_median == Approx(0.01));
  CHECK(s.prediction_error_without_median == Approx(0.05));
  CHECK(s.fallback_s == Approx(0.5).margin(1e-9));
}

TEST_CASE("run summary: an MPC status stamped on a host whose clock is ahead does not start the run") {
  RunSummary run = ballbot_run();
  const std::uint64_t t = 50 * s_ns, ahead = 1000 * s_ns;  // the planner's clock 1000 s ahead of the robot's
  run.on_mpc_status(t + ahead, 1, true, 3.0, 3.0, 0, 0, 0);
  const std::vector<double> upright(10, 0.0);
  for (int i = 0; i <= 100; ++i) {
    run.on_true_state(t + i * (s_ns / 50), upright);
    if (i % 4 == 0) run.on_mpc_status(t + ahead + i * (s_ns / 50), 2 + i, true, 3.0, 3.0, 0, 0, 0);
  }
  const Summary s = run.summary(t + 2 * s_ns);
  CHECK(s.duration_s == Approx(2.0));
  CHECK(run.status_line(t + 2 * s_ns).rfind("t=   2.0 s", 0) == 0);
}

TEST_CASE("run summary: the MPC rate counts the solves of statuses the monitor missed, and across a restart") {
  RunSummary run = ballbot_run();
  const std::uint64_t t = 50 * s_ns;
  // 200 solves/s for 4 s, of which the monitor sees every 7th status only.
  std::uint64_t seq = 1000;  // the MPC had solved before the monitor started
  for (int i = 0; i < 800; ++i) {
    ++seq;
    if (i % 7 == 0) run.on_mpc_status(t + i * (s_ns / 200), seq, true, 3.0, 3.0, 0, 0, 0);
  }
  // The MPC restarts: its count begins at 1 again; 200 solves/s for 3 more seconds.
  for (std::uint64_t i = 0, n = 1; i < 600; ++i, ++n) {
    if (i % 7 == 0) run.on_mpc_status(t + 4 * s_ns + i * (s_ns / 200), n, true, 3.0, 3.0, 0, 0, 0);
  }
  const Summary s = run.summary(t + 7 * s_ns);
  // Whole seconds hold 200 solves each, but for the windows split by the sparse
  // statuses, which are off by at most the 7 solves between two seen ones.
  CHECK(s.mpc_rate_hz_median == Approx(200).margin(7));
  // Seen last: seq 1799 before the restart, 596 after it (solve 1800 went unseen).
  CHECK(s.mpc_solves == 1799 + 596);
  const std::string line = run.status_line(t + 3 * s_ns);
  const std::size_t at = line.find("MPC ");
  REQUIRE(at != std::string::npos);
  CHECK(std::stod(line.substr(at + 4)) == Approx(200).margin(7));
}

TEST_CASE("run summary: restarts from heartbeats, RT statistics, JSON with every field") {
  RunSummary run = ballbot_run();
  run.on_component_status("mpc", 100);
  run.on_component_status("mpc", 100);
  run.on_component_status("mpc", 200);  // restarted once
  run.on_component_status("sim", 300);
  run.on_rt_status(5 * s_ns, 1000, 0, 42.0, 120.0);
  const Summary s = run.summary(6 * s_ns);
  CHECK(s.restarts == 1);
  CHECK(s.rt_period_error_us_p99 == 42.0);
  CHECK(s.rt_ticks == 1000);
  const std::string j = s.json();
  for (const char* key : {"duration_s", "falls", "max_tilt_rad", "swing_up_s", "final_goal_distance_m", "mpc_rate_hz_median",
                          "mpc_solve_ms_median", "rt_period_error_us_p99", "rt_overruns", "fallback_s",
                          "prediction_error_median", "prediction_error_without_median", "restarts"}) {
    std::string quoted = "\"";  // appended, not concatenated: GCC 12 -Wrestrict false positive
    quoted += key;
    quoted += "\": ";
    CHECK_THAT(j, Catch::Contains(quoted));
  }
  CHECK_THAT(j, Catch::Contains("\"restarts\": 1,"));
  CHECK(j.front() == '{');
  CHECK(j.find("}\n") == j.size() - 2);
}

TEST_CASE("run summary: the last model estimate, in the JSON only when there is one") {
  RunSummary run = ballbot_run();
  run.on_true_state(1 * s_ns, std::vector<double>(10, 0.0));
  const Summary none = run.summary(2 * s_ns);
  CHECK_FALSE(none.model_estimate.has_value());
  CHECK(none.json_value().count("model_estimate") == 0);

  amc::msg::ModelEstimate m;
  m.version(1);
  for (const char* n : {"body_com_offset_x", "body_com_offset_y", "body_mass"}) m.names().push_back(n);
  m.values({0.008024, -0.004977, 20.3311});
  m.std_devs({6.888e-05, 6.748e-05, 0.124888});
  run.on_model_estimate(m);
  m.version(2);
  m.values({0.0080479, -0.0050263, 20.37918031});
  m.std_devs({5.062e-05, 4.876e-05, 0.0433006});
  run.on_model_estimate(m);
  const Summary s = run.summary(3 * s_ns);
  CHECK(s.duration_s == Approx(2.0));  // the estimates did not move the start
  REQUIRE(s.model_estimate.has_value());
  CHECK(s.model_estimate->version == 2);
  CHECK(s.model_estimate->names == std::vector<std::string>{"body_com_offset_x", "body_com_offset_y", "body_mass"});
  CHECK(s.model_estimate->values == std::vector<double>{0.0080479, -0.0050263, 20.37918031});
  const auto j = s.json_value();
  REQUIRE(j.count("model_estimate") == 1);
  CHECK(j["model_estimate"]["version"] == 2);
  CHECK(j["model_estimate"]["names"][2] == "body_mass");
  CHECK(j["model_estimate"]["values"][2].get<double>() == Approx(20.3792).epsilon(1e-9));
  CHECK(j["model_estimate"]["std_devs"][0].get<double>() == Approx(5.06e-05).epsilon(1e-9));
  CHECK_THAT(s.json(), Catch::Contains("\"model_estimate\": {"));
}

TEST_CASE("run summary: the schedule link's windows, a window without schedules counted but not in the slack") {
  RunSummary run = ballbot_run();
  run.on_true_state(1 * s_ns, std::vector<double>(10, 0.0));
  CHECK_FALSE(run.summary(2 * s_ns).schedule_link.has_value());
  CHECK(run.summary(2 * s_ns).json_value().count("schedule_link") == 0);
  auto report = [&](double rate, double p01, double p50, double p99, std::uint64_t applied, std::uint64_t lost) {
    amc::msg::ScheduleLinkStatus m;
    m.arrival_rate_hz(rate);
    m.slack_s_p01(p01);
    m.slack_s_p50(p50);
    m.slack_s_p99(p99);
    m.latency_s_p50(0.0025);
    m.latency_s_p99(0.004);
    m.transit_s_p50(0.002);
    m.applied(applied);
    m.received(applied + lost);
    m.lost(lost);
    run.on_schedule_link(m);
  };
  report(200, -0.004, 0.0001, 0.0015, 100, 0);
  report(198, -0.002, 0.0003, 0.0021, 199, 1);
  report(0, 0, 0, 0, 199, 1);  // the link cut: no schedules in the window
  report(200, -0.006, 0.0002, 0.0012, 299, 1);
  const Summary s = run.summary(3 * s_ns);
  REQUIRE(s.schedule_link.has_value());
  const ScheduleLinkSummary& l = *s.schedule_link;
  CHECK(l.reports == 4);
  CHECK(l.applied == 299);
  CHECK(l.lost == 1);
  CHECK(l.arrival_rate_hz_median == Approx(200));  // of 0, 198, 200, 200: the upper middle
  CHECK(l.slack_s_p01_min == Approx(-0.006));
  CHECK(l.slack_s_p50_median == Approx(0.0002));
  CHECK(l.slack_s_p99_max == Approx(0.0021));
  CHECK(l.latency_s_p50_median == Approx(0.0025));
  const auto j = s.json_value();
  REQUIRE(j.count("schedule_link") == 1);
  CHECK(j["schedule_link"]["slack_s_p99_max"].get<double>() == Approx(0.0021));
  CHECK_THAT(s.line(), Catch::Contains("link: 200 schedules/s median, slack p50 0.20 ms (p01 -6.00, p99 2.10)"));
}

TEST_CASE("run summary: counts the applied inputs that carried a non-finite torque, and those the RT loop clipped") {
  RunSummary run = ballbot_run();
  const double ok[3] = {0.1, -0.2, 0.3};
  const double nan[3] = {0.1, std::nan(""), 0.3};
  const double inf[3] = {0.0, 0.0, -std::numeric_limits<double>::infinity()};
  run.on_applied_input(1 * s_ns, ControlMode::mpc, ok, true);
  run.on_applied_input(2 * s_ns, ControlMode::mpc, nan);
  run.on_applied_input(3 * s_ns, ControlMode::lqr, inf);
  run.on_applied_input(4 * s_ns, std::nullopt, ok);  // a mode this build does not know: still an input
  run.on_applied_input(5 * s_ns, ControlMode::lqr);  // without torques: counted as an input, not as non-finite
  const Summary s = run.summary(6 * s_ns);
  CHECK(s.applied_inputs == 5);
  CHECK(s.saturated_inputs == 1);
  CHECK(s.nonfinite_torques == 2);
  CHECK_THAT(s.json(), Catch::Contains("\"nonfinite_torques\": 2\n"));
}

TEST_CASE("median: the nearest rank, the upper of the two middles for an even count") {
  CHECK(amc::median({}) == 0);
  CHECK(amc::median({3, 1, 2}) == 2);
  CHECK(amc::median({4, 1, 3, 2}) == 3);
  CHECK(amc::median({5, 1}) == 5);
  CHECK(amc::median({7}) == 7);
}
