// The cart-pole's description: upright is th = pi, the tilt wraps, pushes
// act on the cart and the pole, a force push adds to the cart's input.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "amc/robots/cartpole_robot.hpp"

using amc::robots::CartPoleRobot;
using amc::robots::PushKind;
using amc::robots::TaskPoint;
using I = CartPoleRobot::Model::Index;

TEST_CASE("cart-pole robot: goal upright over the cart, tilt wraps around the circle", "[robots][cartpole]") {
  const CartPoleRobot robot;
  TaskPoint p(1);
  p << -0.3;
  const CartPoleRobot::State g = robot.goal_state(p);
  CHECK(g == CartPoleRobot::State(-0.3, 0.0, std::numbers::pi, 0.0));
  CHECK(robot.task_position(g)[0] == -0.3);
  CHECK(robot.tilt(g) == 0.0);
  CartPoleRobot::State x = g;
  x[I::angle] = 0.0;  // hanging down
  CHECK(robot.tilt(x) == Approx(std::numbers::pi));
  x[I::angle] = 3 * std::numbers::pi + 0.2;  // one turn further, 0.2 past upright
  CHECK(robot.tilt(x) == Approx(0.2));
  x[I::angle] = -std::numbers::pi - 0.1;
  CHECK(robot.tilt(x) == Approx(0.1));
  CHECK(robot.position().count == 1);
  CHECK(robot.position().index[0] == I::position);
}

TEST_CASE("cart-pole robot: pushes and the force on the cart", "[robots][cartpole]") {
  const CartPoleRobot robot;
  CartPoleRobot::State x(0.1, 0.2, 1.0, -0.5);
  robot.push(PushKind::velocity, 0.5, 1.5, x);
  CHECK(x == CartPoleRobot::State(0.1, 0.7, 1.0, 1.0));
  robot.push(PushKind::place, 2.0, 0.0, x);
  CHECK(x == CartPoleRobot::State(2.0, 0.0, std::numbers::pi, 0.0));
  // A force push of F on the cart is an input of u + F.
  const CartPoleRobot::State s(0.0, 0.3, 2.0, 0.4);
  CartPoleRobot::State with_push, with_input;
  robot.dynamics_with_force(s, CartPoleRobot::Input(1.0), Eigen::Vector2d(2.5, 99.0), with_push);
  robot.model().dynamics(s, CartPoleRobot::Input(3.5), with_input);
  CHECK(with_push.isApprox(with_input, 1e-15));
  CHECK_THROWS_AS(robot.push(PushKind::force, 1.0, 0.0, x), std::invalid_argument);
}
