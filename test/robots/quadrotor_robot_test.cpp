// The planar quadrotor's description: the goal is a level hover at (x, z)
// held by the hover thrust, the tilt is the wrapped pitch, pushes change the
// horizontal velocity and the pitch rate, a force push is a world force on the
// centre of mass; and its robot file goes through the registry.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <string>
#include <type_traits>
#include <vector>

#include "amc/robots/quadrotor_robot.hpp"
#include "amc/robots/registry.hpp"

using amc::robots::PushKind;
using amc::robots::QuadrotorRobot;
using amc::robots::TaskPoint;
using I = QuadrotorRobot::Model::Index;
using State = QuadrotorRobot::State;
using Input = QuadrotorRobot::Input;

namespace {
State state(double x, double z, double th, double dx, double dz, double dth) {
  State s;
  s << x, z, th, dx, dz, dth;
  return s;
}
}  // namespace

TEST_CASE("quadrotor robot: goal is a level hover at (x, z), held by the hover thrust", "[robots][quadrotor]") {
  const QuadrotorRobot robot;
  TaskPoint p(2);
  p << -0.4, 1.3;
  const State g = robot.goal_state(p);
  CHECK(g == state(-0.4, 1.3, 0, 0, 0, 0));
  CHECK(robot.task_position(g) == p);
  CHECK(robot.tilt(g) == 0.0);
  // The equilibrium input holds the goal: f(goal, u_eq) = 0.
  const Input u = robot.equilibrium_input();
  CHECK(u == Input::Constant(0.5 * 0.5 * 9.81));
  State xdot;
  robot.model().dynamics(g, u, xdot);
  CHECK(xdot.cwiseAbs().maxCoeff() < 1e-14);
  // The task position sits in x and z, one metre per unit.
  CHECK(robot.position().count == 2);
  CHECK(robot.position().index[0] == I::x);
  CHECK(robot.position().index[1] == I::z);
  // Limits: rotors push only, up to max_thrust; the hover is inside them.
  CHECK(robot.input_lower() == Input::Zero());
  CHECK(robot.input_upper() == Input::Constant(5.0));
  CHECK((robot.input_upper().array() > u.array()).all());
}

TEST_CASE("quadrotor robot: tilt is the pitch, wrapped", "[robots][quadrotor]") {
  const QuadrotorRobot robot;
  State x = state(0, 1, -0.3, 0, 0, 0);
  CHECK(robot.tilt(x) == Approx(0.3));
  x[I::pitch] = 2 * std::numbers::pi + 0.2;  // one turn further
  CHECK(robot.tilt(x) == Approx(0.2));
  x[I::pitch] = std::numbers::pi;  // upside down
  CHECK(robot.tilt(x) == Approx(std::numbers::pi));
  CHECK(QuadrotorRobot::fall_tilt_rad == 1.0);
}

TEST_CASE("quadrotor robot: pushes and the force on the centre of mass", "[robots][quadrotor]") {
  const QuadrotorRobot robot;
  State x = state(0.1, 1.0, 0.2, 0.3, -0.1, 0.5);
  robot.push(PushKind::velocity, 0.5, -1.5, x);
  CHECK(x == state(0.1, 1.0, 0.2, 0.8, -0.1, -1.0));  // dx + 0.5, dth - 1.5, nothing else
  robot.push(PushKind::place, 2.0, 0.7, x);
  CHECK(x == state(2.0, 0.7, 0, 0, 0, 0));
  CHECK_THROWS_AS(robot.push(PushKind::force, 1.0, 0.0, x), std::invalid_argument);
  CHECK_THROWS_AS(robot.push(PushKind::velocity, NAN, 0.0, x), std::invalid_argument);
  // A world force (F_x, F_z) adds F / m to (ddx, ddz) and nothing to the pitch.
  const State s = state(0.0, 1.0, 0.4, 0.3, 0.2, -0.1);
  const Input u(2.0, 3.0);
  State with_push, without;
  robot.dynamics_with_force(s, u, Eigen::Vector2d(1.0, -2.0), with_push);
  robot.model().dynamics(s, u, without);
  const double m = robot.parameters().mass;
  CHECK(with_push[I::x_rate] == Approx(without[I::x_rate] + 1.0 / m));
  CHECK(with_push[I::z_rate] == Approx(without[I::z_rate] - 2.0 / m));
  for (int i : {I::x, I::z, I::pitch, I::pitch_rate}) CHECK(with_push[i] == without[i]);
  // An upward force of m g with no thrust hovers it.
  robot.dynamics_with_force(robot.goal_state(robot.task_position(s)), Input::Zero(),
                            Eigen::Vector2d(0.0, m * robot.parameters().gravity), with_push);
  CHECK(with_push.cwiseAbs().maxCoeff() < 1e-14);
}

TEST_CASE("quadrotor robot: its robot file goes through the registry", "[robots][quadrotor]") {
  const std::string file = std::string(AMC_SOURCE_DIR) + "/config/robots/quadrotor.toml";
  CHECK(amc::robots::robot_kind(file) == "quadrotor");
  const double max_thrust = amc::robots::with_robot(file, [](const auto& r) {
    if constexpr (std::is_same_v<std::decay_t<decltype(r)>, QuadrotorRobot>) return r.parameters().max_thrust;
    else return -1.0;
  });
  CHECK(max_thrust == 5.0);
  const auto d = amc::robots::load_description(file);
  REQUIRE(d);
  CHECK(d->nx() == 6);
  CHECK(d->nu() == 2);
  CHECK(d->task_dim() == 2);
  CHECK(d->task_axis(1) == "z");
  std::vector<double> x(6);
  TaskPoint p(2);
  p << 0.75, 1.25;
  d->goal_state(p, x);
  CHECK(amc::robots::distance(d->task_position(x), p) < 1e-12);
  CHECK(d->tilt(x) == 0.0);
}

TEST_CASE("quadrotor robot: fallen when pitched beyond 1 rad or on the ground", "[robots][quadrotor]") {
  const QuadrotorRobot robot;
  TaskPoint p(2);
  p << 0.0, 1.0;
  QuadrotorRobot::State x = robot.goal_state(p);
  CHECK_FALSE(robot.fallen(x));
  x[QuadrotorRobot::Model::Index::pitch] = 0.99;
  CHECK_FALSE(robot.fallen(x));
  x[QuadrotorRobot::Model::Index::pitch] = -1.01;
  CHECK(robot.fallen(x));
  x = robot.goal_state(p);
  x[QuadrotorRobot::Model::Index::z] = 0.0;  // level, but on the ground
  CHECK(robot.fallen(x));
  x[QuadrotorRobot::Model::Index::z] = std::nan("");
  CHECK(robot.fallen(x));
}
