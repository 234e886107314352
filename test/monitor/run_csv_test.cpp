// RunCsv, the CSV schema of a run shared by the monitor and the experiments:
// columns named after the robot (its task axes, state and input names),
// stamps relative to the origin, rows of another dimension skipped, the
// applied input's fallback and schedule age, the estimator's estimates.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>

#include "amc/monitor/run_csv.hpp"

namespace fs = std::filesystem;
using amc::monitor::RunCsv;

namespace {

std::shared_ptr<const amc::robots::RobotDescription> robot(const char* file) {
  return amc::robots::load_description(std::string(AMC_SOURCE_DIR) + "/config/robots/" + file);
}

struct TempDir {
  fs::path path;
  explicit TempDir(const char* what)
      : path(fs::temp_directory_path() / ("amc_run_csv_test_" + std::to_string(::getpid()) + "_" + what)) {
    fs::remove_all(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

std::string read_all(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

amc::msg::State state(std::uint64_t stamp_ns, std::vector<double> x) {
  amc::msg::State m;
  m.stamp_ns(stamp_ns);
  m.x(std::move(x));
  return m;
}

amc::msg::AppliedInput input(std::uint64_t stamp_ns, std::vector<double> u) {
  amc::msg::AppliedInput m;
  m.stamp_ns(stamp_ns);
  m.u(std::move(u));
  m.mode(amc::msg::MODE_LQR);
  m.schedule_seq(17);
  m.saturated(true);
  m.fallback(2);
  m.schedule_age_s(0.125);
  return m;
}

amc::msg::ModelEstimate estimate(std::uint64_t stamp_ns, std::uint64_t version, std::vector<std::string> names,
                                 std::vector<double> values, std::vector<double> std_devs) {
  amc::msg::ModelEstimate m;
  m.stamp_ns(stamp_ns);
  m.version(version);
  for (const std::string& n : names) m.names().push_back(n);
  m.values(std::move(values));
  m.std_devs(std::move(std_devs));
  m.transitions(1596);
  m.residual_rms(0.35);
  m.residual_rms_nominal(0.75);
  return m;
}

}  // namespace

TEST_CASE("run CSV (ballbot): the ball's (x, y), tilt and the state names, rows of another dimension skipped") {
  TempDir dir("ballbot");
  const std::uint64_t origin = 5'000'000'000ull;
  {
    RunCsv csv(dir.path, robot("rezero.toml"), origin);
    // Tilted about x by 0.3 rad, ball at (r phi_y, -r phi_x) = (0.125 * 2, -0.125 * 4).
    CHECK(csv.state(state(origin + 1'000, {0.3, 0, 0, 0, 0, 0, 4.0, 0, 2.0, 0})));
    CHECK_FALSE(csv.state(state(origin + 2'000, {0.1, 0, 2.5, 0})));  // a cart-pole's
    CHECK(csv.applied_input(input(origin + 3'000, {1.0, -2.0, 0.5})));
    CHECK_FALSE(csv.applied_input(input(origin + 4'000, {1.0})));
    amc::msg::MpcSettings settings;
    settings.version(3);
    settings.horizon_s(2.5);
    settings.terminal_cost_to_go(0.4);
    settings.goal_state({0, 0, 0, 0, 0, 0, -8.0, 0, 4.0, 0});  // ball at (0.5, 1)
    settings.iterations(4);
    settings.stamp_ns(origin + 4'500);  // made from the state of 4.5 us
    CHECK(csv.settings(origin + 5'000, settings, 2.75));
    settings.goal_state({0, 0});
    CHECK_FALSE(csv.settings(origin + 6'000, settings, 2.75));
    csv.close();
  }
  CHECK(read_all(dir.path / "state.csv") ==
        "stamp_ns,x_m,y_m,tilt_rad,theta_x,theta_x_rate,theta_y,theta_y_rate,theta_z,theta_z_rate,phi_x,phi_x_rate,"
        "phi_y,phi_y_rate\n"
        "1000,0.25,-0.5,0.3,0.3,0,0,0,0,0,4,0,2,0\n");
  // mode 1 (LQR), schedule 17, saturated, the torques, fallback 2, schedule 0.125 s old.
  CHECK(read_all(dir.path / "applied_input.csv") ==
        "stamp_ns,mode,schedule_seq,saturated,tau_1,tau_2,tau_3,fallback,schedule_age_s\n"
        "3000,1,17,1,1,-2,0.5,2,0.125\n");
  CHECK(read_all(dir.path / "mpc_settings.csv") ==
        "received_ns,version,horizon_s,goal_x_m,goal_y_m,iterations,wanted_horizon_s,terminal_cost_to_go,state_age_s\n"
        "5000,3,2.5,0.5,1,4,2.75,0.4,5e-07\n");
  CHECK(read_all(dir.path / "mpc_status.csv").rfind("stamp_ns,solve_seq,settings_version,success,", 0) == 0);
}

TEST_CASE("run CSV (cart-pole): the cart's x, the pole's tilt, its state and input names") {
  TempDir dir("cartpole");
  {
    RunCsv csv(dir.path, robot("cartpole.toml"));
    // Cart at 0.75, pole 0.25 rad past upright.
    CHECK(csv.state(state(10, {0.75, -0.5, std::numbers::pi + 0.25, 1.5})));
    CHECK_FALSE(csv.state(state(20, std::vector<double>(10, 0.0))));  // a ballbot's
    amc::msg::AppliedInput none = input(30, {-4.0});
    none.mode(amc::msg::MODE_MPC);
    none.schedule_seq(0);
    none.saturated(false);
    none.fallback(0);
    none.schedule_age_s(-1.0);  // no schedule in force
    CHECK(csv.applied_input(none));
    CHECK_FALSE(csv.applied_input(input(40, {1.0, 2.0, 3.0})));
    csv.close();
  }
  const std::string states = read_all(dir.path / "state.csv");
  CHECK(states.substr(0, states.find('\n')) == "stamp_ns,x_m,tilt_rad,cart_x,cart_x_rate,pole_angle,pole_angle_rate");
  CHECK(states.substr(states.find('\n') + 1) == "10,0.75,0.25,0.75,-0.5,3.391592654,1.5\n");
  CHECK(read_all(dir.path / "applied_input.csv") ==
        "stamp_ns,mode,schedule_seq,saturated,force,fallback,schedule_age_s\n"
        "30,0,0,0,-4,0,-1\n");
  CHECK(read_all(dir.path / "mpc_settings.csv") ==
        "received_ns,version,horizon_s,goal_x_m,iterations,wanted_horizon_s,terminal_cost_to_go,state_age_s\n");
}

TEST_CASE("run CSV: model_estimates.csv from the first estimate on, its columns from its names, other names skipped") {
  TempDir dir("estimates");
  const std::uint64_t origin = 1'000'000'000ull;
  const std::vector<std::string> names{"body_com_offset_x", "body_com_offset_y", "body_mass"};
  {
    RunCsv csv(dir.path, robot("rezero.toml"), origin);
    csv.state(state(origin + 10, std::vector<double>(10, 0.0)));
    CHECK_FALSE(fs::exists(dir.path / "model_estimates.csv"));  // no estimator, no file
    CHECK(csv.model_estimate(estimate(origin + 6'000, 1, names, {0.008, -0.005, 20.5}, {6e-05, 5e-05, 0.125})));
    CHECK(fs::exists(dir.path / "model_estimates.csv"));
    // Other names, another count, or a value without its standard deviation: not written.
    CHECK_FALSE(csv.model_estimate(estimate(origin + 7'000, 2, {"body_com_offset_x", "body_com_offset_y", "body_masss"},
                                            {0.008, -0.005, 20.5}, {6e-05, 5e-05, 0.125})));
    CHECK_FALSE(csv.model_estimate(estimate(origin + 8'000, 2, {"body_com_offset_x"}, {0.008}, {6e-05})));
    CHECK_FALSE(csv.model_estimate(estimate(origin + 9'000, 2, names, {0.008, -0.005, 20.5}, {6e-05, 5e-05})));
    CHECK(csv.model_estimate(estimate(origin + 13'000, 2, names, {0.00805, -0.00503, 20.38}, {5e-05, 4.9e-05, 0.043})));
    csv.close();
  }
  CHECK(read_all(dir.path / "model_estimates.csv") ==
        "stamp_ns,version,body_com_offset_x,body_com_offset_x_std,body_com_offset_y,body_com_offset_y_std,body_mass,"
        "body_mass_std,transitions,residual_rms,residual_rms_nominal\n"
        "6000,1,0.008,6e-05,-0.005,5e-05,20.5,0.125,1596,0.35,0.75\n"
        "13000,2,0.00805,5e-05,-0.00503,4.9e-05,20.38,0.043,1596,0.35,0.75\n");
}

TEST_CASE("run CSV: an estimate without parameters makes no file") {
  TempDir dir("no_parameters");
  {
    RunCsv csv(dir.path, robot("rezero.toml"));
    CHECK_FALSE(csv.model_estimate(estimate(10, 1, {}, {}, {})));
    csv.close();
  }
  CHECK_FALSE(fs::exists(dir.path / "model_estimates.csv"));
}

TEST_CASE("run CSV: no robot, no files") {
  TempDir dir("none");
  CHECK_THROWS_AS(RunCsv(dir.path, nullptr), std::invalid_argument);
}
