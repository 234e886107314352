// Simulator<Robot>, for the ballbot: noise-free it is exactly one RK4 step
// of the model; pushes do what they say (checked with rotation matrices and
// energy, not with the simulator's own formulas); noise has the configured
// statistics; fallen() trips once the robot was up and latches; step() does
// not allocate. For the cart-pole: energy is conserved without input, its
// pushes, the fall rule of a robot that starts down. Plus sim.toml.

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "../model/model_test_support.hpp"
#include "allocation_counter.hpp"
#include "amc/config/reader.hpp"
#include "amc/model/ballbot.hpp"
#include "amc/model/odeint_integrator.hpp"
#include "amc/model/rk4_discretization.hpp"
#include "amc/robots/ballbot_robot.hpp"
#include "amc/robots/cartpole_robot.hpp"
#include "amc/robots/quadrotor_robot.hpp"
#include "amc/sim/sensor_dropout.hpp"
#include "amc/sim/simulator.hpp"
#include "config_error.hpp"

using amc::model::BallbotModel;
using amc::robots::BallbotRobot;
using BallbotSimulator = amc::sim::Simulator<BallbotRobot>;
using amc::sim::PushEvent;
using amc::sim::SimConfig;
using I = BallbotModel::Index;
using State = BallbotModel::State;
using Input = BallbotModel::Input;
using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

SimConfig ballbot_noise_free() {
  SimConfig c;
  c.step_s = 0.001;
  c.input_noise_sigma = {0.0, 0.0, 0.0};
  c.seed = 7;
  return c;
}

Matrix3d rotation(double thx, double thy, double thz) {
  return (Eigen::AngleAxisd(thz, Vector3d::UnitZ()) * Eigen::AngleAxisd(thy, Vector3d::UnitY()) *
          Eigen::AngleAxisd(thx, Vector3d::UnitX()))
      .toRotationMatrix();
}

// World angular velocity of the body from [w]x = dR/dt R^T, dR/dt by central
// differences along the Euler rates -- independent of any Euler-rate formula.
Vector3d world_angular_velocity(const State& x) {
  const double h = 1e-6;
  const Vector3d th(x(I::theta_x), x(I::theta_y), x(I::theta_z));
  const Vector3d dth(x(I::theta_x_rate), x(I::theta_y_rate), x(I::theta_z_rate));
  const Vector3d p = th + h * dth, m = th - h * dth;
  const Matrix3d dR = (rotation(p(0), p(1), p(2)) - rotation(m(0), m(1), m(2))) / (2 * h);
  const Matrix3d W = dR * rotation(th(0), th(1), th(2)).transpose();
  return Vector3d(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1)) / 2;
}

PushEvent body_rate(double x, double y) { return PushEvent{0.0, PushEvent::Kind::body_rate, x, y, 0.0}; }
PushEvent force(double x, double y, double duration) { return PushEvent{0.0, PushEvent::Kind::force, x, y, duration}; }

// Motor plus push power at x: the rate of change of the model's energy.
double power(const BallbotModel& m, const State& x, const Input& u, const Vector2d& F) {
  return u.dot(m.wheel_speeds(x)) + Vector3d(F.x(), F.y(), 0).dot(m.com_velocity(x));
}

}  // namespace

TEST_CASE("noise-free, push-free simulator step equals one odeint RK4 and one Rk4Discretization step",
          "[sim][simulator]") {
  const BallbotRobot robot;
  const BallbotModel& model = robot.model();
  std::mt19937 rng(21);
  for (int n = 0; n < 20; ++n) {
    const State x0 = amc::model::test::random_ballbot_state(rng);
    const Input u = amc::model::test::random_ballbot_input(rng);
    BallbotSimulator sim(robot, ballbot_noise_free(), x0);
    sim.set_torque(u);
    amc::model::OdeintRk4Integrator<BallbotModel> odeint(model);
    const amc::model::Rk4Discretization<BallbotModel> rk4(model, 0.001);
    State x_odeint = x0, x_rk4 = x0, next;
    for (int k = 0; k < 5; ++k) {
      sim.step();
      odeint.step(x_odeint, u, 0.001);
      rk4.step(x_rk4, u, next);
      x_rk4 = next;
      const double scale = 1.0 + x_odeint.cwiseAbs().maxCoeff();
      REQUIRE((sim.state() - x_odeint).cwiseAbs().maxCoeff() <= 1e-12 * scale);
      REQUIRE((sim.state() - x_rk4).cwiseAbs().maxCoeff() <= 1e-12 * scale);
      REQUIRE(sim.applied_torque() == u);
    }
    CHECK(sim.steps() == 5);
    CHECK(sim.time_s() == Approx(0.005).epsilon(1e-15));
  }
}

TEST_CASE("torques are held until changed, and the noise enters as input noise", "[sim][simulator]") {
  const BallbotRobot robot;
  const BallbotModel& model = robot.model();
  SimConfig c = ballbot_noise_free();
  c.input_noise_sigma = {0.3, 0.3, 0.3};
  std::mt19937 rng(22);
  const State x0 = amc::model::test::random_ballbot_state(rng);
  BallbotSimulator sim(robot, c, x0);
  CHECK(sim.commanded_torque() == robot.equilibrium_input());  // zero for the ballbot
  sim.set_torque(Input(1, 2, 3));
  amc::model::OdeintRk4Integrator<BallbotModel> odeint(model);
  State x = x0;
  for (int k = 0; k < 10; ++k) {
    sim.step();
    REQUIRE(sim.commanded_torque() == Input(1, 2, 3));
    REQUIRE(sim.applied_torque() != sim.commanded_torque());
    // x_{k+1} = RK4 step under u + eps with this step's eps, held over the step.
    odeint.step(x, sim.applied_torque(), c.step_s);
    REQUIRE((sim.state() - x).cwiseAbs().maxCoeff() <= 1e-12 * (1 + x.cwiseAbs().maxCoeff()));
  }
}

TEST_CASE("body-rate push changes the world angular velocity by exactly (x, y, 0), nothing else", "[sim][simulator]") {
  const BallbotRobot robot;
  std::mt19937 rng(23);
  for (int n = 0; n < 50; ++n) {
    const State x0 = amc::model::test::random_ballbot_state(rng);
    BallbotSimulator sim(robot, ballbot_noise_free(), x0);
    const Vector2d dw(amc::model::test::uniform(rng, -1, 1), amc::model::test::uniform(rng, -1, 1));
    sim.push(body_rate(dw.x(), dw.y()));
    const State& x1 = sim.state();
    const Vector3d change = world_angular_velocity(x1) - world_angular_velocity(x0);
    INFO("attitude " << x0.segment<1>(I::theta_x) << " " << x0(I::theta_y) << " " << x0(I::theta_z));
    // Central differences of R at h = 1e-6: rounding ~1e-10.
    REQUIRE((change - Vector3d(dw.x(), dw.y(), 0.0)).norm() <= 1e-8);
    for (int i : {I::theta_x, I::theta_y, I::theta_z, I::phi_x, I::phi_x_rate, I::phi_y, I::phi_y_rate})
      REQUIRE(x1(i) == x0(i));
    CHECK(sim.time_s() == 0.0);  // instantaneous
  }
  // Upright it is a plain change of the tilt rates: about world x is th_x, about world y is th_y.
  BallbotSimulator upright(robot, ballbot_noise_free(), State::Zero());
  upright.push(body_rate(0.3, -0.2));
  CHECK(upright.state()(I::theta_x_rate) == Approx(0.3).epsilon(1e-15));
  CHECK(upright.state()(I::theta_y_rate) == Approx(-0.2).epsilon(1e-15));
  CHECK(upright.state()(I::theta_z_rate) == 0.0);
}

TEST_CASE("place push: the ball set down at (x, y), upright and at rest, yaw kept", "[sim][simulator]") {
  const BallbotRobot robot;
  const BallbotModel& model = robot.model();
  std::mt19937 rng(5);
  const State x0 = amc::model::test::random_ballbot_state(rng);
  BallbotSimulator sim(robot, ballbot_noise_free(), x0);
  amc::sim::PushEvent p;
  p.kind = amc::sim::PushEvent::Kind::place;
  p.x = 2.0;
  p.y = -1.5;
  sim.push(p);
  const State& x = sim.state();
  CHECK((model.ball_position(x) - Vector2d(2.0, -1.5)).norm() <= 1e-12);
  CHECK(x(I::theta_z) == x0(I::theta_z));
  for (int i : {I::theta_x, I::theta_x_rate, I::theta_y, I::theta_y_rate, I::theta_z_rate, I::phi_x_rate, I::phi_y_rate})
    CHECK(x(i) == 0.0);
  CHECK(sim.time_s() == 0.0);
  // Set down at rest with no torque, it stays there.
  for (int k = 0; k < 100; ++k) sim.step();
  CHECK((model.ball_position(sim.state()) - Vector2d(2.0, -1.5)).norm() <= 1e-9);
}

TEST_CASE("force push: a zero force is no push, the impulse is exact, energy grows by tau.omega + F.v_com",
          "[sim][simulator]") {
  const BallbotRobot robot;
  const BallbotModel& model = robot.model();
  std::mt19937 rng(24);
  State x0 = amc::model::test::random_ballbot_state(rng);
  x0(I::theta_x) = 0.05;  // near upright so that 0.3 s of free fall stays far from falling over
  x0(I::theta_y) = -0.04;
  const Input u(0.5, -0.3, 0.2);

  SECTION("zero force equals the plain dynamics, bit for bit") {
    BallbotSimulator pushed(robot, ballbot_noise_free(), x0), plain(robot, ballbot_noise_free(), x0);
    pushed.set_torque(u);
    plain.set_torque(u);
    pushed.push(force(0.0, 0.0, 0.05));
    for (int k = 0; k < 100; ++k) {
      pushed.step();
      plain.step();
    }
    REQUIRE(pushed.state() == plain.state());
  }

  SECTION("the force acts from now for duration_s, a partly covered step by its fraction") {
    BallbotSimulator sim(robot, ballbot_noise_free(), x0);
    for (int k = 0; k < 3; ++k) sim.step();
    sim.push(force(20.0, -10.0, 0.0125));  // 12.5 steps
    Vector2d impulse = Vector2d::Zero();
    int steps_with_force = 0;
    for (int k = 0; k < 20; ++k) {
      sim.step();
      impulse += sim.applied_force() * sim.step_s();
      if (sim.applied_force() != Vector2d::Zero()) ++steps_with_force;
    }
    CHECK(steps_with_force == 13);
    CHECK(sim.active_forces() == 0);
    REQUIRE((impulse - Vector2d(20.0, -10.0) * 0.0125).norm() <= 1e-12);
  }

  SECTION("energy balance over a 0.2 s push") {
    BallbotSimulator sim(robot, ballbot_noise_free(), x0);
    sim.set_torque(u);
    const Vector2d F(30.0, 40.0);
    sim.push(force(F.x(), F.y(), 0.2));
    double residual = 0.0, residual_without_push = 0.0, magnitude = 0.0;
    for (int k = 0; k < 200; ++k) {
      const State before = sim.state();
      sim.step();
      REQUIRE(sim.applied_force() == F);
      const State& after = sim.state();
      // dE/dt = P, integrated over the step by the trapezoid rule (error ~h^3 P'' / 12 per step).
      const double dE = model.energy(after) - model.energy(before);
      const double h = sim.step_s();
      residual += std::abs(dE - h / 2 * (power(model, before, u, F) + power(model, after, u, F)));
      residual_without_push +=
          std::abs(dE - h / 2 * (power(model, before, u, Vector2d::Zero()) + power(model, after, u, Vector2d::Zero())));
      magnitude += h * std::abs(power(model, before, u, F));
    }
    INFO("summed residual " << residual << " J, without the push term " << residual_without_push << " J, of "
                            << magnitude << " J");
    REQUIRE(magnitude > 1.0);  // the push does real work
    REQUIRE(residual <= 1e-6 * magnitude);
    REQUIRE(residual_without_push > 0.1 * magnitude);
  }
}

TEST_CASE("the plant's input saturates at the robot's actuator limits, noise included", "[sim][simulator]") {
  const BallbotRobot robot;
  SimConfig c = ballbot_noise_free();
  c.input_noise_sigma = {0.5, 0.5, 0.5};
  BallbotSimulator sim(robot, c, State::Zero());
  const double limit = robot.parameters().max_motor_torque;
  // Beyond the limit on motor 0 and 1, at it on motor 2 (the noise pushes it either way).
  sim.set_torque(Input(3 * limit, -2 * limit, limit));
  int at_limit_2 = 0, below_limit_2 = 0;
  for (int k = 0; k < 200; ++k) {
    sim.step();
    REQUIRE(sim.applied_torque()(0) == limit);
    REQUIRE(sim.applied_torque()(1) == -limit);
    REQUIRE(sim.applied_torque()(2) <= limit);
    (sim.applied_torque()(2) == limit ? at_limit_2 : below_limit_2) += 1;
  }
  // Half the noise draws are above the limit and clamped, half below and kept: 200 draws, 5 sigma.
  CHECK(at_limit_2 > 65);
  CHECK(below_limit_2 > 65);
  // Inside the limits nothing is clamped: the state follows RK4 under the noisy input (see above).
  sim.set_torque(Input(1, -1, 0));
  sim.step();
  CHECK(sim.applied_torque() != Input(1, -1, 0));
  CHECK(sim.applied_torque().cwiseAbs().maxCoeff() < limit);
}

TEST_CASE("input noise: zero mean, the configured sigma per motor, independent, repeatable by seed",
          "[sim][simulator]") {
  const BallbotRobot robot;
  SimConfig c = ballbot_noise_free();
  c.input_noise_sigma = {0.1, 0.2, 0.5};
  c.seed = 12345;
  BallbotSimulator sim(robot, c, State::Zero()), same(robot, c, State::Zero());
  SimConfig other = c;
  other.seed = 12346;
  BallbotSimulator different(robot, other, State::Zero());
  const Input u(1.0, -2.0, 3.0);
  sim.set_torque(u);
  same.set_torque(u);
  different.set_torque(u);
  const int n = 20000;
  std::vector<Vector3d> eps(n);
  int equal_to_same = 0, equal_to_different = 0;
  for (int k = 0; k < n; ++k) {
    // eps does not depend on the state, so the (uncontrolled, falling) motion does not matter here.
    sim.step();
    same.step();
    different.step();
    eps[k] = sim.applied_torque() - u;
    equal_to_same += sim.applied_torque() == same.applied_torque();
    equal_to_different += sim.applied_torque() == different.applied_torque();
  }
  CHECK(equal_to_same == n);
  CHECK(equal_to_different == 0);
  Vector3d mean = Vector3d::Zero();
  for (const auto& e : eps) mean += e;
  mean /= n;
  Matrix3d cov = Matrix3d::Zero();
  Vector3d lag1 = Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const Vector3d d = eps[k] - mean;
    cov += d * d.transpose();
    if (k > 0) lag1 += d.cwiseProduct(eps[k - 1] - mean);
  }
  cov /= n - 1;
  lag1 /= n - 1;
  for (int i = 0; i < 3; ++i) {
    const double sigma = c.input_noise_sigma[static_cast<std::size_t>(i)];
    INFO("motor " << i << ": mean " << mean(i) << ", std " << std::sqrt(cov(i, i)));
    // Standard error of the mean sigma/sqrt(n) = 0.7 % of sigma: 5 of them.
    REQUIRE(std::abs(mean(i)) <= 5 * sigma / std::sqrt(n));
    // Standard error of the sample std ~ sigma/sqrt(2n) = 0.5 %: 3 % is 6 of them.
    REQUIRE(std::sqrt(cov(i, i)) == Approx(sigma).epsilon(0.03));
    // Correlations (between motors, and with the previous step) have standard error 1/sqrt(n) = 0.007.
    REQUIRE(std::abs(lag1(i)) / cov(i, i) <= 0.04);
    for (int j = 0; j < i; ++j) REQUIRE(std::abs(cov(i, j)) / std::sqrt(cov(i, i) * cov(j, j)) <= 0.04);
  }
}

TEST_CASE("fallen() trips beyond fall_tilt_rad once the robot was up, and stays set", "[sim][simulator]") {
  const BallbotRobot robot;
  SimConfig c = ballbot_noise_free();
  c.fall_tilt_rad = 0.2;
  BallbotSimulator sim(robot, c, State::Zero());
  CHECK(sim.fall_tilt_rad() == 0.2);
  CHECK(sim.been_up());
  CHECK(!sim.fallen());
  sim.push(body_rate(0.5, 0.0));  // tips the top towards -y, uncontrolled
  int k = 0;
  while (!sim.fallen() && k < 5000) {
    REQUIRE(sim.tilt_rad() <= 0.2);
    sim.step();
    ++k;
  }
  REQUIRE(sim.fallen());
  CHECK(sim.tilt_rad() > 0.2);
  CHECK(sim.tilt_rad() < 0.21);  // it tripped at the first step beyond
  // Bring it back (a strong push the other way): it stays fallen.
  sim.push(body_rate(-3.0, 0.0));
  int back = 0;
  while (sim.tilt_rad() > 0.1 && back < 5000) {
    sim.step();
    ++back;
  }
  REQUIRE(sim.tilt_rad() <= 0.1);
  CHECK(sim.fallen());

  // A start beyond the limit was never up (below half of it): not fallen.
  State tilted = State::Zero();
  tilted(I::theta_y) = 0.25;
  const BallbotSimulator start_tilted(robot, c, tilted);
  CHECK(!start_tilted.been_up());
  CHECK(!start_tilted.fallen());
  // Between half the limit and the limit: not up yet either.
  tilted(I::theta_y) = 0.15;
  CHECK(!BallbotSimulator(robot, c, tilted).been_up());
  tilted(I::theta_y) = 0.05;
  CHECK(BallbotSimulator(robot, c, tilted).been_up());
  // Without a limit of its own the simulator takes the robot's.
  CHECK(BallbotSimulator(robot, ballbot_noise_free(), State::Zero()).fall_tilt_rad() == BallbotRobot::fall_tilt_rad);
}

TEST_CASE("simulator push and step do not allocate", "[sim][simulator]") {
  const BallbotRobot robot;
  SimConfig c = ballbot_noise_free();
  c.input_noise_sigma = {0.1, 0.1, 0.1};
  BallbotSimulator sim(robot, c, State::Zero());
  const long before = amc::test::allocations();
  sim.set_torque(Input(0.1, 0.2, 0.3));
  sim.push(force(10, 0, 0.01));
  sim.push(body_rate(0.1, 0.1));
  for (int k = 0; k < 100; ++k) sim.step();
  REQUIRE(amc::test::allocations() == before);
}

TEST_CASE("push refuses what it cannot apply", "[sim][simulator]") {
  const BallbotRobot robot;
  BallbotSimulator sim(robot, ballbot_noise_free(), State::Zero());
  CHECK_THROWS_AS(sim.push(body_rate(NAN, 0)), std::invalid_argument);
  CHECK_THROWS_AS(sim.push(force(1, 0, 0)), std::invalid_argument);
  CHECK_THROWS_AS(sim.push(force(1, INFINITY, 1)), std::invalid_argument);
  for (int i = 0; i < BallbotSimulator::kMaxActiveForces; ++i) sim.push(force(1, 0, 1));
  CHECK_THROWS_AS(sim.push(force(1, 0, 1)), std::length_error);
  CHECK(sim.state() == State::Zero());
}

TEST_CASE("a push beyond the limits is refused and leaves the state as it was", "[sim]") {
  SimConfig config;
  config.step_s = 0.001;
  config.push_limits = {2.0, 50.0, 1.0, 3.0};
  BallbotSimulator sim(BallbotRobot{}, config, State::Zero());
  using Kind = PushEvent::Kind;
  const auto refusal = [&](PushEvent p) -> std::string {
    try {
      sim.push(p);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "applied";
  };
  CHECK(refusal({0.0, Kind::body_rate, 2.5, 0.0, 0.0}) == "push: beyond the limit of 2 per axis ([sim.push_limits])");
  CHECK(refusal({0.0, Kind::force, 0.0, -60.0, 0.2}) == "push: beyond the limit of 50 per axis ([sim.push_limits])");
  CHECK(refusal({0.0, Kind::force, 10.0, 0.0, 1.5}) == "push: a force longer than 1 s ([sim.push_limits])");
  CHECK(refusal({0.0, Kind::place, 3.5, 0.0, 0.0}) == "push: beyond the limit of 3 per axis ([sim.push_limits])");
  CHECK(sim.state() == State::Zero());
  CHECK(sim.active_forces() == 0);
  // At the limits: applied.
  sim.push({0.0, Kind::body_rate, 2.0, -2.0, 0.0});
  sim.push({0.0, Kind::force, 50.0, 0.0, 1.0});
  CHECK(sim.state() != State::Zero());
  CHECK(sim.active_forces() == 1);
}

TEST_CASE("sim.toml: the shipped file and refused values", "[sim][config]") {
  const SimConfig c = amc::sim::load_sim_config(std::string(AMC_SOURCE_DIR) + "/config/sim.toml");
  CHECK(c.step_s == 0.001);
  CHECK(c.input_noise_sigma == std::vector<double>{0.1, 0.1, 0.1});
  CHECK(c.seed == 1);
  CHECK(c.true_state_rate_hz == 50.0);
  CHECK(c.fall_tilt_rad == 0.8);
  CHECK(c.push_limits.body_rate_rad_s == 10.0);
  CHECK(c.push_limits.force_n == 1000.0);
  CHECK(c.push_limits.force_duration_s == 10.0);
  CHECK(c.push_limits.place_m == 100.0);

  auto error_in = [](const std::string& body) {
    return amc::test::error_of(
        [&] { amc::config::load_string("[sim]\n" + body, "sim.toml", amc::sim::read_sim_config); });
  };
  const std::string rest = "seed = 1\ntrue_state_rate_hz = 50\nfall_tilt_rad = 0.8\n";  // lines 4-6
  CHECK(error_in("step_s = 0\ninput_noise_sigma = [0, 0, 0]\n" + rest) ==
        "sim.toml:2:10: sim.step_s: must be in (0, 0.01], got 0");
  CHECK(error_in("step_s = 0.001\ninput_noise_sigma = [0, -1, 0]\n" + rest) ==
        "sim.toml:3:25: sim.input_noise_sigma[1]: must be >= 0, got -1");
  // The file does not know the robot: one sigma per input is the simulator's check (below); none is refused here.
  CHECK(error_in("step_s = 0.001\ninput_noise_sigma = []\n" + rest) ==
        "sim.toml:3:21: sim.input_noise_sigma: must have 1 to 32 elements, got 0");
  const SimConfig two = amc::config::load_string("[sim]\nstep_s = 0.001\ninput_noise_sigma = [0, 0]\n" + rest,
                                                 "sim.toml", amc::sim::read_sim_config);
  CHECK(two.input_noise_sigma.size() == 2);
  // fall_tilt_rad is optional: without it the robot's own (< 0 here).
  const SimConfig no_fall = amc::config::load_string(
      "[sim]\nstep_s = 0.001\ninput_noise_sigma = [0.1]\nseed = 1\ntrue_state_rate_hz = 50\n", "sim.toml",
      amc::sim::read_sim_config);
  CHECK(no_fall.fall_tilt_rad < 0);
  CHECK(amc::sim::Simulator<amc::robots::CartPoleRobot>(amc::robots::CartPoleRobot{}, no_fall,
                                                        amc::robots::CartPoleRobot::State::Zero())
            .fall_tilt_rad() == 0.6);
  CHECK_THAT(error_in("step_s = 0.001\ninput_noise_sigma = [0, 0, 0]\nseed = -1\ntrue_state_rate_hz = 50\nfall_tilt_rad = 0.8\n"), Catch::Matchers::StartsWith("sim.toml:4:8: sim.seed: "));
  CHECK_THAT(error_in("step_s = 0.01\ninput_noise_sigma = [0, 0, 0]\nseed = 1\ntrue_state_rate_hz = 101\nfall_tilt_rad = 0.8\n"), Catch::Matchers::StartsWith("sim.toml:5:22: sim.true_state_rate_hz: must be at most 1 / step_s = 100 Hz"));
  CHECK_THAT(error_in("step_s = 0.001\ninput_noise_sigma = [0, 0, 0]\nseed = 1\ntrue_state_rate_hz = 50\nfall_tilt_rad = 2\n"), Catch::Matchers::StartsWith("sim.toml:6:17: sim.fall_tilt_rad: must be in (0, "));
  CHECK_THAT(error_in("step_s = 0.001\ninput_noise_sigma = [0, 0, 0]\n" + rest + "noise = 1\n"), Catch::Matchers::StartsWith("sim.toml:7:9: sim.noise: unknown key"));

  // [sim.realtime]: the shipped values are the defaults; each is checked.
  CHECK(c.realtime.lock_memory);
  CHECK(c.realtime.fifo_priority == 70);
  CHECK(c.realtime.cpu == -1);
  CHECK(no_fall.realtime.fifo_priority == 70);
  const std::string base = "step_s = 0.001\ninput_noise_sigma = [0, 0, 0]\n" + rest;  // lines 2-6
  const SimConfig own = amc::config::load_string(
      "[sim]\n" + base + "[sim.realtime]\nlock_memory = false\nfifo_priority = 0\ncpu = 1\n", "sim.toml",
      amc::sim::read_sim_config);
  CHECK_FALSE(own.realtime.lock_memory);
  CHECK(own.realtime.fifo_priority == 0);
  CHECK(own.realtime.cpu == 1);
  CHECK_THAT(error_in(base + "[sim.realtime]\nfifo_priority = 100\n"),
             Catch::Matchers::StartsWith("sim.toml:8:17: sim.realtime.fifo_priority: must be in [0, 99]"));
  CHECK_THAT(error_in(base + "[sim.realtime]\ncpu = -2\n"),
             Catch::Matchers::StartsWith("sim.toml:8:7: sim.realtime.cpu: must be >= -1"));
  CHECK_THAT(error_in(base + "[sim.realtime]\npriority = 1\n"),
             Catch::Matchers::StartsWith("sim.toml:8:12: sim.realtime.priority: unknown key"));
}

TEST_CASE("input_noise_sigma of another length than the robot's inputs is refused when the simulator is made",
          "[sim][simulator]") {
  SimConfig c = ballbot_noise_free();
  c.input_noise_sigma = {0.1, 0.1};
  CHECK_THROWS_WITH(BallbotSimulator(BallbotRobot{}, c, State::Zero()),
                    "Simulator: input_noise_sigma needs one value per input (3)");
  c.input_noise_sigma = {0.1, 0.1, 0.1};
  using CartPoleSim = amc::sim::Simulator<amc::robots::CartPoleRobot>;
  const amc::robots::CartPoleRobot cartpole;
  CHECK_THROWS_WITH(CartPoleSim(cartpole, c, CartPoleSim::State::Zero()),
                    "Simulator: input_noise_sigma needs one value per input (1)");
  c.input_noise_sigma = {0.1};
  CHECK_NOTHROW(CartPoleSim(cartpole, c, CartPoleSim::State::Zero()));
  c.input_noise_sigma.clear();  // none: a noise-free plant
  CHECK_NOTHROW(BallbotSimulator(BallbotRobot{}, c, State::Zero()));
  c.input_noise_sigma = {0.1, -0.1, 0.1};
  CHECK_THROWS_AS(BallbotSimulator(BallbotRobot{}, c, State::Zero()), std::invalid_argument);
}

// ---------------------------------------------------------------------------
// The cart-pole.

namespace {

using amc::robots::CartPoleRobot;
using CartPoleSim = amc::sim::Simulator<CartPoleRobot>;
using CP = amc::model::CartPoleModel;
using CI = CP::Index;

SimConfig cartpole_noise_free() {
  SimConfig c;
  c.step_s = 0.001;
  c.input_noise_sigma = {0.0};
  c.seed = 3;
  return c;
}

}  // namespace

TEST_CASE("cart-pole: without input and noise the energy is conserved, a force push changes it", "[sim][cartpole]") {
  const CartPoleRobot robot;
  const CP& model = robot.model();
  // m_p g l: the scale of the pole's potential energy (0.49 J).
  const double scale = robot.parameters().pole_mass * robot.parameters().gravity * robot.parameters().pole_length;
  // The largest energy drift over 10 s (several swings; the second start spins over the top).
  auto drift_over_10s = [&](const CP::State& x0, double step_s) {
    SimConfig c = cartpole_noise_free();
    c.step_s = step_s;
    CartPoleSim sim(robot, c, x0);
    const double e0 = model.energy(x0);
    double drift = 0.0;
    for (int k = 0; k * step_s < 10.0; ++k) {
      sim.step();
      drift = std::max(drift, std::abs(model.energy(sim.state()) - e0));
    }
    return drift;
  };
  for (const CP::State& x0 : {CP::State(0.0, 0.3, 1.0, 0.5), CP::State(-1.0, -0.5, 3.0, 4.0), CP::State(0.2, 1.0, 0.1, 0.0)}) {
    const double drift = drift_over_10s(x0, 0.001);
    const double coarse = drift_over_10s(x0, 0.01);
    INFO("from " << x0.transpose() << ": energy " << model.energy(x0) << " J, largest drift " << drift
                 << " J at 1 ms, " << coarse << " J at 10 ms");
    // Frictionless and unforced, only RK4's truncation changes E, as h^4: at 1 ms it stays
    // below 1e-10 of m_p g l here; 1e-8 leaves two decades for the platform's rounding.
    REQUIRE(drift <= 1e-8 * scale);
    // The bound resolves the integrator: 10 ms steps (1e4 times RK4's error) break it on the
    // swinging starts.
    if (x0[CI::angle_rate] != 0.0) CHECK(coarse > 1e-8 * scale);
  }
  // The same start under a 2 N push on the cart for 0.1 s: work F dx is done, the check sees it.
  CartPoleSim pushed(robot, cartpole_noise_free(), CP::State(0.0, 0.3, 1.0, 0.5));
  pushed.push(PushEvent{0.0, PushEvent::Kind::force, 2.0, 0.0, 0.1});
  for (int k = 0; k < 200; ++k) pushed.step();
  CHECK(std::abs(model.energy(pushed.state()) - model.energy(CP::State(0.0, 0.3, 1.0, 0.5))) > 1e-3 * scale);
}

TEST_CASE("cart-pole: a velocity push adds x to the cart's velocity and y to the pole's rate, nothing else",
          "[sim][cartpole]") {
  const CartPoleRobot robot;
  const CP::State x0(0.4, -0.2, 2.5, 0.7);
  CartPoleSim sim(robot, cartpole_noise_free(), x0);
  sim.push(body_rate(0.3, -1.5));
  const CP::State& x = sim.state();
  CHECK(x[CI::position] == x0[CI::position]);
  CHECK(x[CI::angle] == x0[CI::angle]);
  CHECK(x[CI::velocity] == Approx(-0.2 + 0.3).epsilon(1e-15));
  CHECK(x[CI::angle_rate] == Approx(0.7 - 1.5).epsilon(1e-15));
  CHECK(sim.time_s() == 0.0);  // instantaneous
}

TEST_CASE("cart-pole: a place push sets it down upright and at rest at x", "[sim][cartpole]") {
  const CartPoleRobot robot;
  CartPoleSim sim(robot, cartpole_noise_free(), CP::State(0.4, -0.2, 0.3, 0.7));
  PushEvent p;
  p.kind = PushEvent::Kind::place;
  p.x = -1.25;
  sim.push(p);
  CHECK(sim.state() == CP::State(-1.25, 0.0, std::numbers::pi, 0.0));
  CHECK(sim.tilt_rad() == 0.0);
  CHECK(sim.time_s() == 0.0);
  // Upright at rest and unforced it stays (it is an equilibrium; only rounding of sin(pi) could move it).
  for (int k = 0; k < 200; ++k) sim.step();
  CHECK(std::abs(sim.state()[CI::position] + 1.25) <= 1e-12);
  CHECK(sim.tilt_rad() <= 1e-12);
}

TEST_CASE("cart-pole: a hanging pole has not fallen, once it was up, beyond 0.6 rad it has", "[sim][cartpole]") {
  const CartPoleRobot robot;
  CartPoleSim sim(robot, cartpole_noise_free(), CP::State::Zero());  // hanging down at rest
  CHECK(sim.fall_tilt_rad() == 0.6);  // the robot's: the config gave none
  CHECK(sim.tilt_rad() == Approx(std::numbers::pi));
  // Swinging below (an uncontrolled push of the pole) is not a fall.
  sim.push(body_rate(0.0, 3.0));
  for (int k = 0; k < 3000; ++k) {
    sim.step();
    REQUIRE(!sim.fallen());
  }
  CHECK(!sim.been_up());
  // Up (set upright), then tipped: it falls at the first step beyond 0.6 rad.
  PushEvent up;
  up.kind = PushEvent::Kind::place;
  sim.push(up);
  sim.step();
  CHECK(sim.been_up());
  CHECK(!sim.fallen());
  sim.push(body_rate(0.0, 0.5));
  int k = 0;
  while (!sim.fallen() && k < 5000) {
    REQUIRE(sim.tilt_rad() <= 0.6);
    sim.step();
    ++k;
  }
  REQUIRE(sim.fallen());
  CHECK(sim.tilt_rad() > 0.6);
  CHECK(sim.tilt_rad() < 0.62);  // a 1 ms step of a pole falling at a few rad/s
  // Hanging again afterwards: still fallen.
  for (int i = 0; i < 2000; ++i) sim.step();
  CHECK(sim.fallen());
}

TEST_CASE("before its first command the robot holds its equilibrium input: a quadrotor in the air hovers",
          "[sim][quadrotor]") {
  using amc::robots::QuadrotorRobot;
  const QuadrotorRobot robot;
  SimConfig c;
  c.step_s = 0.001;
  QuadrotorRobot::Model::State x0 = QuadrotorRobot::Model::State::Zero();
  x0(1) = 1.0;  // z: 1 m up, level, at rest
  amc::sim::Simulator<QuadrotorRobot> sim(robot, c, x0);
  const double hover = 0.5 * robot.parameters().mass * robot.parameters().gravity;
  REQUIRE(sim.commanded_torque().isApproxToConstant(hover));
  for (int k = 0; k < 500; ++k) sim.step();  // 0.5 s with no command
  // Zero thrust would have dropped it g t^2 / 2 = 1.2 m; in hover it stays put.
  CHECK((sim.state() - x0).cwiseAbs().maxCoeff() < 1e-9);
  sim.set_torque(QuadrotorRobot::Model::Input::Zero());
  for (int k = 0; k < 100; ++k) sim.step();
  CHECK(sim.state()(1) == Approx(1.0 - 0.5 * robot.parameters().gravity * 0.01).epsilon(1e-6));
}

TEST_CASE("SensorDropout: no state for its duration from each start, then the first one again", "[sim]") {
  amc::sim::SensorDropout d(80);
  using Gate = amc::sim::SensorDropout::Gate;
  CHECK(d.at(0) == Gate::write);
  d.start(100);
  CHECK(d.at(100) == Gate::drop);
  CHECK(d.at(179) == Gate::drop);
  CHECK(d.at(180) == Gate::over);
  CHECK(d.at(181) == Gate::write);
  // A start during a dropout runs it from then on.
  d.start(200);
  CHECK(d.at(250) == Gate::drop);
  d.start(260);
  CHECK(d.at(300) == Gate::drop);
  CHECK(d.at(340) == Gate::over);
}
