#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "amc/monitor/run_summary.hpp"

using namespace amc::monitor;

namespace {
constexpr std::uint64_t s_ns = 1'000'000'000ull;
void feed_state(RunSummary& run, std::uint64_t t, double theta_x, double theta_y, double phi_x = 0, double phi_y = 0) {
  double x[10] = {theta_x, 0, theta_y, 0, 0, 0, phi_x, 0, phi_y, 0};
  run.on_true_state(t, x, 10);
}
}  // namespace

TEST_CASE("tilt of R = Rz Ry Rx is acos(cos th_x cos th_y)") {
  CHECK(ballbot_tilt(0, 0) == 0);
  CHECK(ballbot_tilt(0.3, 0) == Approx(0.3));
  CHECK(ballbot_tilt(0, -0.3) == Approx(0.3));
  // Body z = Ry Rx e_z = (cos x sin y, -sin x, cos x cos y).
  const double x = 0.2, y = 0.25;
  const double expected = std::atan2(std::hypot(std::cos(x) * std::sin(y), std::sin(x)), std::cos(x) * std::cos(y));
  CHECK(ballbot_tilt(x, y) == Approx(expected).epsilon(1e-12));
}

TEST_CASE("run summary: tilt, falls with hysteresis, distance to goal") {
  RunSummary::Settings settings;
  settings.goal_m = {1.0, 0.0};
  RunSummary run(settings);
  feed_state(run, 10 * s_ns, 0.1, 0);
  feed_state(run, 11 * s_ns, 0.9, 0);   // fell
  feed_state(run, 12 * s_ns, 0.85, 0);  // still down: not a second fall
  feed_state(run, 13 * s_ns, 0.5, 0);   // above half the limit: not up again
  feed_state(run, 14 * s_ns, 0.81, 0);
  feed_state(run, 15 * s_ns, 0.1, 0);   // up
  feed_state(run, 16 * s_ns, 1.0, 0);   // second fall
  // Ball at (r phi_y, -r phi_x) = (0.125 * 8, 0) = (1, 0): at the goal.
  feed_state(run, 17 * s_ns, 0.0, 0.0, 0.0, 8.0);
  const Summary s = run.summary(17 * s_ns);
  CHECK(s.falls == 2);
  CHECK(s.max_tilt_rad == Approx(1.0));
  CHECK(s.final_goal_distance_m == Approx(0.0).margin(1e-12));
  CHECK(s.duration_s == Approx(7.0));
}

TEST_CASE("run summary: MPC rate per whole second, fallback time after the first MPC tick") {
  RunSummary run({});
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
  CHECK(s.mpc_solve_ms_median == 3.5);  // 100 x 2, 100 x 3, 200 x 4 ms
  CHECK(s.mpc_solves == 400);
  CHECK(s.mpc_failed_solves == 1);
  CHECK(s.prediction_error_median == Approx(0.01));
  CHECK(s.prediction_error_without_median == Approx(0.05));
  CHECK(s.fallback_s == Approx(0.5).margin(1e-9));
}

TEST_CASE("run summary: the MPC rate counts the solves of statuses the monitor missed, and across a restart") {
  RunSummary run({});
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
  RunSummary run({});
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
  for (const char* key : {"duration_s", "falls", "max_tilt_rad", "final_goal_distance_m", "mpc_rate_hz_median",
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

TEST_CASE("run summary: counts the applied inputs that carried a non-finite torque") {
  RunSummary run({});
  const double ok[3] = {0.1, -0.2, 0.3};
  const double nan[3] = {0.1, std::nan(""), 0.3};
  const double inf[3] = {0.0, 0.0, -std::numeric_limits<double>::infinity()};
  run.on_applied_input(1 * s_ns, ControlMode::mpc, ok, 3);
  run.on_applied_input(2 * s_ns, ControlMode::mpc, nan, 3);
  run.on_applied_input(3 * s_ns, ControlMode::lqr, inf, 3);
  run.on_applied_input(4 * s_ns, ControlMode::lqr, ok, 3);
  run.on_applied_input(5 * s_ns, ControlMode::lqr);  // without torques: counted as an input, not as non-finite
  const Summary s = run.summary(6 * s_ns);
  CHECK(s.applied_inputs == 5);
  CHECK(s.nonfinite_torques == 2);
  CHECK_THAT(s.json(), Catch::Contains("\"nonfinite_torques\": 2\n"));
}

TEST_CASE("median") {
  CHECK(median({}) == 0);
  CHECK(median({3, 1, 2}) == 2);
  CHECK(median({4, 1, 3, 2}) == 2.5);
}
