// The ballbot's description: goal and position in the ball's plane, tilt,
// pushes, limits, its position coordinates.
#include <catch2/catch.hpp>

#include <cmath>

#include "amc/robots/ballbot_robot.hpp"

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
