// The ballbot's description: goal and position in the ball's plane, tilt,
// pushes, limits, its position coordinates.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <utility>

#include "amc/robots/ballbot_robot.hpp"
#include "amc/robots/cartpole_robot.hpp"
#include "amc/robots/quadrotor_robot.hpp"
#include "amc/robots/registry.hpp"

using amc::robots::BallbotRobot;
using amc::robots::PushKind;
using amc::robots::TaskPoint;
using I = BallbotRobot::Model::Index;

TEST_CASE("ballbot robot: goal state, task position and position coordinates agree", "[robots][ballbot]") {
  const BallbotRobot robot;
  const double r = robot.parameters().ball_radius;
  TaskPoint p(2);
  p << 0.5, -0.25;
  const BallbotRobot::State g = robot.goal_state(p);
  // Ball centre (r phi_y, -r phi_x): phi_y = X / r, phi_x = -Y / r; upright at rest.
  CHECK(g[I::phi_y] == Approx(0.5 / r));
  CHECK(g[I::phi_x] == Approx(0.25 / r));
  CHECK(g.norm() == Approx(std::hypot(0.5, 0.25) / r));
  CHECK(amc::robots::distance(robot.task_position(g), p) < 1e-12);
  const auto c = robot.position();
  REQUIRE(c.count == 2);
  for (int k = 0; k < 2; ++k) {
    CHECK(g[c.index[static_cast<std::size_t>(k)]] * c.metres_per_unit[static_cast<std::size_t>(k)] ==
          Approx(p[k]));
  }
  CHECK(robot.input_upper() == -robot.input_lower());
  CHECK(robot.input_upper()[0] == robot.parameters().max_motor_torque);
}

TEST_CASE("ballbot robot: a body-rate push changes the world angular velocity, a place sets it down", "[robots][ballbot]") {
  const BallbotRobot robot;
  BallbotRobot::State x = BallbotRobot::State::Zero();
  x[I::theta_z] = 0.7;  // yawed: the world-frame push is not along the body axes
  robot.push(PushKind::velocity, 0.2, -0.1, x);
  // At zero tilt the world rate is Rz(th_z) (dth_x, dth_y) + (0, 0, dth_z).
  const double c = std::cos(0.7), s = std::sin(0.7);
  CHECK(c * x[I::theta_x_rate] - s * x[I::theta_y_rate] == Approx(0.2));
  CHECK(s * x[I::theta_x_rate] + c * x[I::theta_y_rate] == Approx(-0.1));
  CHECK(x[I::theta_z_rate] == Approx(0.0).margin(1e-15));
  robot.push(PushKind::place, 1.0, 2.0, x);
  CHECK(x[I::theta_z] == 0.7);  // yaw kept
  CHECK(x[I::theta_x_rate] == 0.0);
  CHECK(robot.task_position(x)[0] == Approx(1.0));
  CHECK(robot.task_position(x)[1] == Approx(2.0));
  CHECK(robot.tilt(x) == 0.0);
  CHECK_THROWS_AS(robot.push(PushKind::velocity, NAN, 0.0, x), std::invalid_argument);
}

namespace {
BallbotRobot robot_with_offset(double off_x, double off_y) {
  amc::model::BallbotParameters p;
  p.body_com_offset_x = off_x;
  p.body_com_offset_y = off_y;
  return BallbotRobot(p);
}
}  // namespace

TEST_CASE("ballbot robot: without a CoM offset the goal is upright, exactly", "[robots][ballbot]") {
  const BallbotRobot robot;
  TaskPoint p(2);
  p << -1.5, 0.75;
  const BallbotRobot::State g = robot.goal_state(p);
  for (int i = 0; i < BallbotRobot::Model::nx; ++i) {
    if (i == I::phi_x || i == I::phi_y) continue;
    REQUIRE(g[i] == 0.0);
    REQUIRE_FALSE(std::signbit(g[i]));  // +0, as the on-axis model's
  }
  CHECK(robot.tilt(g) == 0.0);
}

TEST_CASE("ballbot robot with a CoM offset of +-10 mm: the goal state is an equilibrium, leaning", "[robots][ballbot]") {
  for (const double off_x : {-0.01, 0.0, 0.01}) {
    for (const double off_y : {-0.01, 0.0, 0.01}) {
      if (off_x == 0.0 && off_y == 0.0) continue;
      const BallbotRobot robot = robot_with_offset(off_x, off_y);
      INFO("offset (" << off_x << ", " << off_y << ") m");
      for (const auto& [X, Y] : {std::pair{0.0, 0.0}, std::pair{0.5, -0.25}, std::pair{-3.0, 7.0}}) {
        TaskPoint p(2);
        p << X, Y;
        const BallbotRobot::State g = robot.goal_state(p);
        CHECK(amc::robots::distance(robot.task_position(g), p) < 1e-12);
        // At rest, leaning so that the CoM is above the ball centre.
        for (int i : {I::theta_x_rate, I::theta_y_rate, I::theta_z_rate, I::phi_x_rate, I::phi_y_rate, I::theta_z})
          REQUIRE(g[i] == 0.0);
        const double offset = std::hypot(off_x, off_y);
        CHECK(robot.tilt(g) == Approx(std::atan(offset / robot.parameters().body_com_height)).epsilon(1e-3));
        BallbotRobot::State xdot;
        robot.model().dynamics(g, robot.equilibrium_input(), xdot);
        REQUIRE(xdot.cwiseAbs().maxCoeff() <= 1e-12);
        // Upright at the same place is not one: the body falls towards the offset.
        BallbotRobot::State upright = g;
        upright[I::theta_x] = upright[I::theta_y] = 0.0;
        robot.model().dynamics(upright, robot.equilibrium_input(), xdot);
        REQUIRE(xdot.cwiseAbs().maxCoeff() > 0.1);
      }
      // Set down somewhere: balanced as the goal state, yaw kept.
      BallbotRobot::State x = BallbotRobot::State::Zero();
      x[I::theta_z] = -2.0;
      x[I::theta_x_rate] = 1.0;
      robot.push(PushKind::place, 1.0, 2.0, x);
      const BallbotRobot::State g = robot.goal_state(robot.task_position(x));
      CHECK(x[I::theta_z] == -2.0);
      CHECK(x[I::theta_x] == g[I::theta_x]);
      CHECK(x[I::theta_y] == g[I::theta_y]);
      CHECK(x[I::theta_x_rate] == 0.0);
      BallbotRobot::State xdot;
      robot.model().dynamics(x, robot.equilibrium_input(), xdot);
      REQUIRE(xdot.cwiseAbs().maxCoeff() <= 1e-12);
    }
  }
}

// What the ballbot offers the parameter estimator; the other robots do not
// model such parameters and so are not estimable.
static_assert(!amc::robots::EstimableRobot<amc::robots::CartPoleRobot>);
static_assert(!amc::robots::EstimableRobot<amc::robots::QuadrotorRobot>);
static_assert(amc::robots::estimated_parameter_count<BallbotRobot> == 3);

TEST_CASE("ballbot robot: its estimated parameters, their bounds about the robot file's mass, and a robot with others",
          "[robots][ballbot][estimation]") {
  CHECK_FALSE(amc::robots::EstimableRobot<amc::robots::CartPoleRobot>);
  const BallbotRobot robot =
      amc::robots::load_robot<BallbotRobot>(std::string(AMC_SOURCE_DIR) + "/config/robots/rezero_mismatch.toml");
  const auto p = robot.estimated_parameters();
  CHECK(p[0] == 0.008);
  CHECK(p[1] == -0.005);
  CHECK(p[2] == 20.526);
  CHECK(BallbotRobot::estimated_parameter_names[2] == "body_mass");

  const BallbotRobot other = robot.with_estimated_parameters({0.01, 0.002, 30.0});
  CHECK(other.estimated_parameters() == std::array<double, 3>{0.01, 0.002, 30.0});
  CHECK(other.parameters().body_com_height == robot.parameters().body_com_height);
  CHECK(other.parameters().body_inertia_x == robot.parameters().body_inertia_x);
  // The model is rebuilt: its goal is the new offset's lean, an equilibrium.
  const BallbotRobot::State g = other.goal_state(amc::robots::task_point<BallbotRobot>(0.0, 0.0));
  CHECK(g[I::theta_x] == Approx(std::atan2(0.002, other.parameters().body_com_height)));
  BallbotRobot::State xdot;
  other.model().dynamics(g, other.equilibrium_input(), xdot);
  CHECK(xdot.cwiseAbs().maxCoeff() < 1e-12);
  // The bounds stay those of the robot file's mass, whatever the values now.
  for (const BallbotRobot* r : {&robot, &other}) {
    CHECK(r->estimated_parameter_lower() == std::array<double, 3>{-0.03, -0.03, 0.5 * 20.526});
    CHECK(r->estimated_parameter_upper() == std::array<double, 3>{0.03, 0.03, 2.0 * 20.526});
  }
  // Back to the file's values: the same model.
  const BallbotRobot back = other.with_estimated_parameters(p);
  BallbotRobot::State x = g, a, b;
  x[I::theta_x_rate] = 0.3;
  robot.model().dynamics(x, BallbotRobot::Input(0.5, -0.2, 0.1), a);
  back.model().dynamics(x, BallbotRobot::Input(0.5, -0.2, 0.1), b);
  CHECK((a - b).cwiseAbs().maxCoeff() == 0.0);
}
