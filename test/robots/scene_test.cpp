// How each robot draws itself (scene.hpp): the shapes sit where the state
// says, and their orientation carries the robot's tilt.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>

#include "amc/robots/ballbot_robot.hpp"
#include "amc/robots/cartpole_robot.hpp"
#include "amc/robots/quadrotor_robot.hpp"
#include "amc/robots/registry.hpp"

using amc::robots::SceneShape;
using amc::robots::TaskPoint;

namespace {

// The angle between a shape's local z axis and the world's.
double axis_tilt(const SceneShape& s) {
  const Eigen::Vector3d b = s.orientation * Eigen::Vector3d::UnitZ();
  return std::atan2(b.head<2>().norm(), b.z());
}

}  // namespace

TEST_CASE("ballbot scene: the ball at its position on the floor, the body at the state's tilt", "[robots][scene]") {
  const amc::robots::BallbotRobot robot;
  using I = amc::robots::BallbotRobot::Model::Index;
  const double r = robot.parameters().ball_radius, l = robot.parameters().body_com_height;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-0.7, 0.7), ball(-20.0, 20.0);
  for (int k = 0; k < 200; ++k) {
    amc::robots::BallbotRobot::State x = amc::robots::BallbotRobot::State::Zero();
    x[I::theta_x] = angle(rng);
    x[I::theta_y] = angle(rng);
    x[I::theta_z] = 4.0 * angle(rng);
    x[I::phi_x] = ball(rng);
    x[I::phi_y] = ball(rng);
    const auto shapes = robot.shapes(x);
    REQUIRE(shapes.size() == 2);
    const TaskPoint p = robot.task_position(x);
    CHECK(shapes[0].kind == SceneShape::Kind::sphere);
    CHECK((shapes[0].position - Eigen::Vector3d(p[0], p[1], r)).norm() < 1e-12);
    CHECK(shapes[0].size.x() == 2.0 * r);
    CHECK(shapes[1].name == "body");
    CHECK(axis_tilt(shapes[1]) == Approx(robot.tilt(x)).margin(1e-12));
    // The body's centre is the CoM, l along its axis from the ball centre.
    const Eigen::Vector3d axis = shapes[1].orientation * Eigen::Vector3d::UnitZ();
    CHECK((shapes[1].position - shapes[0].position - l * axis).norm() < 1e-12);
    CHECK((robot.world_point(p) - Eigen::Vector3d(p[0], p[1], 0.0)).norm() == 0.0);
  }
  // Yaw alone turns the body about its axis: upright stays upright.
  amc::robots::BallbotRobot::State x = amc::robots::BallbotRobot::State::Zero();
  x[I::theta_z] = 1.0;
  CHECK(axis_tilt(robot.shapes(x)[1]) < 1e-15);
  // th_x > 0 tips the body axis towards -y (R = Rz Ry Rx: Rx(th) e_z = (0, -sin th, cos th)).
  x = amc::robots::BallbotRobot::State::Zero();
  x[I::theta_x] = 0.3;
  CHECK((robot.shapes(x)[1].orientation * Eigen::Vector3d::UnitZ()).y() == Approx(-std::sin(0.3)));
}

TEST_CASE("cart-pole scene: the pole points from the pivot as its angle says", "[robots][scene]") {
  const amc::robots::CartPoleRobot robot;
  const double l = robot.parameters().pole_length;
  for (double th : {0.0, 0.4, std::numbers::pi / 2, std::numbers::pi, 4.0}) {
    const amc::robots::CartPoleRobot::State x(0.7, 0.0, th, 0.0);
    const auto shapes = robot.shapes(x);
    REQUIRE(shapes.size() == 2);
    INFO("th " << th);
    CHECK(shapes[0].position.x() == 0.7);
    // The tip at (p + l sin th, -l cos th) from the pivot's height, in the x-z plane.
    const Eigen::Vector3d axis = shapes[1].orientation * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d tip = shapes[1].position + 0.5 * l * axis;
    CHECK(tip.x() == Approx(0.7 + l * std::sin(th)));
    CHECK(tip.y() == Approx(0.0).margin(1e-15));
    CHECK(tip.z() - shapes[0].position.z() == Approx(-l * std::cos(th)).margin(1e-12));
    CHECK(axis_tilt(shapes[1]) == Approx(robot.tilt(x)).margin(1e-12));
  }
  // Hanging down, the pole stays above the floor.
  const auto down = robot.shapes(amc::robots::CartPoleRobot::State::Zero());
  CHECK(down[1].position.z() - 0.5 * l > 0.0);
}

TEST_CASE("quadrotor scene: the frame pitched, rotor 1 on its +x side", "[robots][scene]") {
  const amc::robots::QuadrotorRobot robot;
  const double l = robot.parameters().arm_length;
  amc::robots::QuadrotorRobot::State x = amc::robots::QuadrotorRobot::State::Zero();
  x[0] = 1.5;
  x[1] = 2.0;
  x[2] = 0.3;
  const auto shapes = robot.shapes(x);
  REQUIRE(shapes.size() == 3);
  CHECK((shapes[0].position - Eigen::Vector3d(1.5, 0.0, 2.0)).norm() < 1e-15);
  CHECK(axis_tilt(shapes[0]) == Approx(robot.tilt(x)));
  // th > 0 tips the thrust towards -x, so the +x rotor rises.
  const Eigen::Vector3d thrust = shapes[0].orientation * Eigen::Vector3d::UnitZ();
  CHECK(thrust.x() == Approx(-std::sin(0.3)));
  CHECK(shapes[1].name == "rotor_1");
  CHECK(shapes[1].position.x() > shapes[2].position.x());
  CHECK(shapes[1].position.z() > shapes[2].position.z());
  CHECK((shapes[1].position - shapes[2].position).norm() == Approx(2.0 * l));
  TaskPoint p(2);
  p << 1.0, 3.0;
  CHECK((robot.world_point(p) - Eigen::Vector3d(1.0, 0.0, 3.0)).norm() == 0.0);
}

TEST_CASE("a description draws its robot as the robot does", "[robots][scene]") {
  const amc::robots::BallbotRobot robot;
  const amc::robots::DescriptionOf<amc::robots::BallbotRobot> description(robot);
  amc::robots::BallbotRobot::State x = amc::robots::BallbotRobot::State::Zero();
  x[0] = 0.1;
  x[2] = -0.2;
  const auto a = robot.shapes(x);
  const auto b = description.shapes(std::span<const double>(x.data(), 10));
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].position == b[i].position);
    CHECK(a[i].orientation.coeffs() == b[i].orientation.coeffs());
  }
  CHECK_THROWS_AS(description.world_point(TaskPoint(1)), std::invalid_argument);
}
