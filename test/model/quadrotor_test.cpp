// Planar quadrotor model: the stated equations, exact Jacobians, energy rate
// equal to the thrusts' power, hover equilibrium and its linearization, and
// its parameter table.

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include <Eigen/Dense>

#include "amc/config/error.hpp"
#include "amc/config/reader.hpp"
#include "amc/model/quadrotor.hpp"
#include "amc/model/robot_file.hpp"
#include "model_test_support.hpp"

using amc::model::QuadrotorModel;
using amc::model::QuadrotorParameters;
using State = QuadrotorModel::State;
using Input = QuadrotorModel::Input;
using I = QuadrotorModel::Index;
using amc::model::test::uniform;

namespace {

// Any pitch (the model is valid upside down too), positions far from the origin.
State random_quadrotor_state(std::mt19937& rng) {
  State x;
  x << uniform(rng, -5, 5), uniform(rng, -5, 5), uniform(rng, -std::numbers::pi, std::numbers::pi),
      uniform(rng, -3, 3), uniform(rng, -3, 3), uniform(rng, -6, 6);
  return x;
}

Input random_thrust(std::mt19937& rng) { return Input(uniform(rng, 0, 5), uniform(rng, 0, 5)); }

QuadrotorParameters load_table(const std::string& text) {
  return amc::config::load_string(text, "quadrotor.toml", [](amc::config::TableReader& root) {
    amc::config::TableReader table = root.table("quadrotor");
    return amc::model::read_quadrotor_parameters(table);
  });
}

std::string load_error(const std::string& text) {
  try {
    load_table(text);
  } catch (const amc::config::ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("quadrotor f equals the planar rigid-body equations", "[model][quadrotor]") {
  QuadrotorParameters p;
  p.mass = 0.7;  // not the defaults, so that swapped parameters show
  p.inertia = 0.011;
  p.arm_length = 0.21;
  p.gravity = 9.7;
  const QuadrotorModel model(p);
  std::mt19937 rng(21);
  for (int n = 0; n < 100; ++n) {
    const State x = random_quadrotor_state(rng);
    const Input u = random_thrust(rng);
    const double th = x(I::pitch), sum = u(0) + u(1);
    State xdot;
    model.dynamics(x, u, xdot);
    REQUIRE(xdot(I::x) == x(I::x_rate));
    REQUIRE(xdot(I::z) == x(I::z_rate));
    REQUIRE(xdot(I::pitch) == x(I::pitch_rate));
    REQUIRE(xdot(I::x_rate) == Approx(-sum * std::sin(th) / p.mass).margin(1e-13));
    REQUIRE(xdot(I::z_rate) == Approx(sum * std::cos(th) / p.mass - p.gravity).margin(1e-13));
    REQUIRE(xdot(I::pitch_rate) == Approx(p.arm_length * (u(0) - u(1)) / p.inertia).margin(1e-12));
  }
  // The sign convention: rotor 1 (the +x side) stronger pitches up, and a
  // positive pitch pushes towards -x.
  State x = State::Zero();
  State xdot;
  model.dynamics(x, Input(3.0, 2.0), xdot);
  CHECK(xdot(I::pitch_rate) > 0);
  x(I::pitch) = 0.3;
  model.dynamics(x, Input(3.0, 3.0), xdot);
  CHECK(xdot(I::x_rate) < 0);
}

TEST_CASE("quadrotor A and B match central finite differences", "[model][quadrotor]") {
  const QuadrotorModel model;
  std::mt19937 rng(22);
  const auto f = [&](const State& x, const Input& u, State& xdot) { model.dynamics(x, u, xdot); };
  for (int n = 0; n < 100; ++n) {
    const State x = random_quadrotor_state(rng);
    const Input u = random_thrust(rng);
    State xdot, xdot_ref;
    QuadrotorModel::StateMatrix A, A_fd;
    QuadrotorModel::InputMatrix B, B_fd;
    model.jacobians(x, u, xdot, A, B);
    model.dynamics(x, u, xdot_ref);
    REQUIRE((xdot - xdot_ref).cwiseAbs().maxCoeff() <= 1e-13 * (1.0 + xdot_ref.cwiseAbs().maxCoeff()));
    amc::model::test::central_differences<6, 2>(f, x, u, A_fd, B_fd);
    REQUIRE(amc::model::test::max_relative_error(A, A_fd) < 1e-6);
    REQUIRE(amc::model::test::max_relative_error(B, B_fd) < 1e-6);
    // Translation invariance (robot.hpp's position coordinates): no column for x, z.
    REQUIRE(A.col(I::x).isZero(0.0));
    REQUIRE(A.col(I::z).isZero(0.0));
  }
}

TEST_CASE("quadrotor energy: its rate is the thrusts' power", "[model][quadrotor]") {
  const QuadrotorModel model;
  const double m = model.parameters().mass, g = model.parameters().gravity, l = model.parameters().arm_length;
  std::mt19937 rng(23);
  for (int n = 0; n < 50; ++n) {
    const State x = random_quadrotor_state(rng);
    const Input u = random_thrust(rng);
    State xdot;
    model.dynamics(x, u, xdot);
    const double eps = 1e-6;
    const double dE_dt = (model.energy(x + eps * xdot) - model.energy(x - eps * xdot)) / (2 * eps);
    const double th = x(I::pitch);
    const double power = (u(0) + u(1)) * (-std::sin(th) * x(I::x_rate) + std::cos(th) * x(I::z_rate)) +
                         l * (u(0) - u(1)) * x(I::pitch_rate);
    REQUIRE(dE_dt == Approx(power).margin(1e-6 * (1 + std::abs(power))));
  }
  // Potential m g z: one metre up costs m g joules.
  State x = State::Zero();
  x(I::z) = 1.0;
  CHECK(model.energy(x) == Approx(m * g));
}

TEST_CASE("quadrotor hovers at m g / 2 per rotor, the hover is a controllable chain of integrators",
          "[model][quadrotor]") {
  const QuadrotorModel model;
  const double hover = model.hover_thrust();
  CHECK(hover == Approx(0.5 * 0.5 * 9.81));
  State x = State::Zero();
  x(I::x) = 3.0;
  x(I::z) = 1.0;
  State xdot;
  QuadrotorModel::StateMatrix A;
  QuadrotorModel::InputMatrix B;
  model.jacobians(x, Input::Constant(hover), xdot, A, B);
  REQUIRE(xdot.cwiseAbs().maxCoeff() < 1e-14);
  // 10 % less thrust: it sinks at 0.1 g.
  model.dynamics(x, Input::Constant(0.9 * hover), xdot);
  CHECK(xdot(I::z_rate) == Approx(-0.1 * model.parameters().gravity));
  // Chains of integrators (dth -> th -> dx -> x through -g, dz -> z): A is
  // nilpotent, A^4 = 0 exactly (a numerical eigenvalue solver would see
  // eps^(1/4) ~ 1e-4 on the 4-chain), and the pair is controllable.
  const QuadrotorModel::StateMatrix A4 = A * A * A * A;
  REQUIRE(A4.isZero(0.0));
  REQUIRE(!(A * A * A).isZero(0.0));
  CHECK(A(I::x_rate, I::pitch) == Approx(-model.parameters().gravity));
  const auto C = amc::model::test::controllability_matrix<6, 2>(A, B);
  Eigen::JacobiSVD<Eigen::Matrix<double, 6, 12>> svd(C);
  REQUIRE(svd.singularValues()(5) / svd.singularValues()(0) > 1e-8);
}

TEST_CASE("quadrotor parameter table: every key read, checked, unknown and missing keys refused",
          "[model][quadrotor][config]") {
  const std::string all = "[quadrotor]\nmass = 0.6\ninertia = 0.007\narm_length = 0.2\ngravity = 9.8\nmax_thrust = 4.5\n";
  const QuadrotorParameters p = load_table(all);
  // Distinct from the defaults, so a key read into the wrong field shows.
  CHECK(p.mass == 0.6);
  CHECK(p.inertia == 0.007);
  CHECK(p.arm_length == 0.2);
  CHECK(p.gravity == 9.8);
  CHECK(p.max_thrust == 4.5);
  CHECK_THAT(load_error("[quadrotor]\nmass = 0.6\ninertia = 0.007\ngravity = 9.8\nmax_thrust = 4.5\n"),
             Catch::Contains("arm_length: missing required key"));
  CHECK_THAT(load_error("[quadrotor]\nmas = 0.6\ninertia = 0.007\narm_length = 0.2\ngravity = 9.8\nmax_thrust = 4.5\n"),
             Catch::Contains("did you mean \"mass\""));
  CHECK_THAT(load_error("[quadrotor]\nmass = -0.6\ninertia = 0.007\narm_length = 0.2\ngravity = 9.8\nmax_thrust = 4.5\n"),
             Catch::Contains("quadrotor.toml:2:") && Catch::Contains("mass"));
  // 2 x 2 N cannot carry 0.5 kg: refused at max_thrust.
  CHECK_THAT(load_error("[quadrotor]\nmass = 0.5\ninertia = 0.005\narm_length = 0.15\ngravity = 9.81\nmax_thrust = 2.0\n"),
             Catch::Contains("max_thrust: must exceed the hover thrust"));
}

TEST_CASE("config/robots/quadrotor.toml equals the QuadrotorParameters defaults", "[model][quadrotor][config]") {
  const QuadrotorParameters p = amc::config::load_file(std::string(AMC_SOURCE_DIR) + "/config/robots/quadrotor.toml",
                                                       [](amc::config::TableReader& root) {
                                                         amc::model::leave_plant_tables(root);
                                                         amc::config::TableReader t = root.table("quadrotor");
                                                         return amc::model::read_quadrotor_parameters(t);
                                                       });
  const QuadrotorParameters d;
  CHECK(p.mass == d.mass);
  CHECK(p.inertia == d.inertia);
  CHECK(p.arm_length == d.arm_length);
  CHECK(p.gravity == d.gravity);
  CHECK(p.max_thrust == d.max_thrust);
}
