// The ballbot's description: goal and position in the ball's plane, tilt,
// pushes, limits, its position coordinates.
#include <catch2/catch.hpp>

#include <cmath>
#include <utility>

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
    REQUIRE_FALSE(std::signbit(g[i]));  // +0, as before the offset existed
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
