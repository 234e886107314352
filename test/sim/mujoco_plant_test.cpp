// The MuJoCo plant behind the Simulator: the robot's state read back from
// MuJoCo is the one put in; near where the two physics agree (rolling
// without slip) it moves as the model does; pushes reach it; it is
// repeatable; its step does not allocate.

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <string>

#include "allocation_counter.hpp"
#include "amc/robots/registry.hpp"
#include "amc/sim/mujoco_plant.hpp"
#include "amc/sim/simulator.hpp"

namespace {

using amc::robots::BallbotRobot;
using amc::robots::CartPoleRobot;
using amc::sim::MujocoPlant;
using amc::sim::PushEvent;
using amc::sim::SimConfig;
using amc::sim::Simulator;
using I = BallbotRobot::Model::Index;
using State = BallbotRobot::State;
using Input = BallbotRobot::Input;

std::string robot_config(const std::string& name) { return std::string(AMC_SOURCE_DIR) + "/config/robots/" + name; }

SimConfig noise_free() {
  SimConfig c;
  c.step_s = 0.001;
  c.input_noise_sigma = {0.0, 0.0, 0.0};
  return c;
}

std::unique_ptr<amc::sim::PlantEngine<BallbotRobot::Model>> mujoco_rezero(const BallbotRobot& robot) {
  return std::make_unique<MujocoPlant<BallbotRobot>>(robot, robot_config("rezero.xml"), 0.001);
}

State leaning(const BallbotRobot& robot) {
  State x = robot.goal_state(amc::robots::TaskPoint::Zero(2));
  x[I::theta_x] = 0.04, x[I::theta_y] = -0.03, x[I::theta_z] = 0.5;
  x[I::theta_x_rate] = 0.1, x[I::phi_y_rate] = 0.4;
  return x;
}

}  // namespace

TEST_CASE("the MuJoCo plant reads back the state it was put in, yaw unwrapped", "[mujoco]") {
  const BallbotRobot robot;
  MujocoPlant<BallbotRobot> plant(robot, robot_config("rezero.xml"), 0.001);
  mjModel* m = plant.mujoco().model();
  mjData* d = plant.mujoco().data();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int sample = 0; sample < 50; ++sample) {
    State x;
    for (int i = 0; i < 10; ++i) x[i] = unit(rng);
    x[I::theta_x] *= 0.5, x[I::theta_y] *= 0.5;
    x[I::theta_z] = 10.0 * unit(rng);  // many turns: the read-back unwraps from the previous state
    // Some ball orientation of its own.
    Eigen::Vector4d q(unit(rng), unit(rng), unit(rng), unit(rng));
    q.normalize();
    for (int k = 0; k < 4; ++k) d->qpos[3 + k] = q[k];
    plant.binding().set_state(x, m, d);
    State back = x;
    back[I::theta_z] = x[I::theta_z] + 0.3;  // the previous state, near
    plant.binding().get_state(m, d, back);
    INFO("sample " << sample);
    CHECK((back - x).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("near upright the MuJoCo plant moves as the model does", "[mujoco]") {
  const BallbotRobot robot;
  Simulator<BallbotRobot> model(robot, noise_free(), leaning(robot));
  Simulator<BallbotRobot> mujoco(robot, noise_free(), leaning(robot), mujoco_rezero(robot));
  CHECK(mujoco.describe_plant().find("MuJoCo 2.2.2, ") == 0);
  CHECK(mujoco.describe_plant().find("rezero.xml, 2000 Hz") != std::string::npos);
  const Input u(0.8, -0.5, 0.3);
  model.set_torque(u);
  mujoco.set_torque(u);
  double worst_tilt = 0, worst_position = 0;
  for (int k = 0; k < 400; ++k) {
    model.step();
    mujoco.step();
    worst_tilt = std::max(worst_tilt, std::abs(model.tilt_rad() - mujoco.tilt_rad()));
    worst_position = std::max(worst_position, (robot.task_position(model.state()) - robot.task_position(mujoco.state())).norm());
  }
  // In 0.4 s the lean grows from 0.05 to ~0.1 rad and the ball travels ~0.1 m; the
  // soft contact (it settles 0.13 mm into the floor at the start) and the
  // ball's spin keep the two apart by well under a percent of that.
  INFO("tilt " << worst_tilt << " rad, position " << worst_position << " m");
  CHECK(model.tilt_rad() > 0.08);
  CHECK(worst_tilt < 1e-3);
  CHECK(worst_position < 1e-3);
}

TEST_CASE("pushes reach the MuJoCo plant as they reach the model", "[mujoco]") {
  const BallbotRobot robot;
  const State x0 = robot.goal_state(amc::robots::TaskPoint::Zero(2));
  Simulator<BallbotRobot> model(robot, noise_free(), x0);
  Simulator<BallbotRobot> mujoco(robot, noise_free(), x0, mujoco_rezero(robot));
  SECTION("a body-rate push") {
    PushEvent p;
    p.kind = PushEvent::Kind::body_rate;
    p.x = 0.3, p.y = -0.2;
    model.push(p);
    mujoco.push(p);
    mujoco.step();
    model.step();
    CHECK(mujoco.state()[I::theta_x_rate] == Approx(model.state()[I::theta_x_rate]).margin(1e-4));
    CHECK(mujoco.state()[I::theta_y_rate] == Approx(model.state()[I::theta_y_rate]).margin(1e-4));
  }
  SECTION("a force push") {
    PushEvent p;
    p.kind = PushEvent::Kind::force;
    p.x = 40, p.y = 25, p.duration_s = 0.1;
    model.push(p);
    mujoco.push(p);
    for (int k = 0; k < 150; ++k) {
      model.step();
      mujoco.step();
    }
    // The push sets the ball rolling at ~1.3 rad/s; the two agree to a few tenths of a percent.
    CHECK(std::abs(model.state()[I::phi_y_rate]) > 1.0);
    for (const int i : {I::theta_x_rate, I::theta_y_rate, I::phi_x_rate, I::phi_y_rate}) {
      INFO("coordinate " << i);
      CHECK(mujoco.state()[i] == Approx(model.state()[i]).margin(3e-3 * std::abs(model.state()[i]) + 1e-4));
    }
  }
  SECTION("a place push sets the robot down where asked") {
    PushEvent p;
    p.kind = PushEvent::Kind::place;
    p.x = 1.5, p.y = -0.5;
    mujoco.push(p);
    mujoco.step();
    const auto at = robot.task_position(mujoco.state());
    CHECK(at[0] == Approx(1.5).margin(1e-4));
    CHECK(at[1] == Approx(-0.5).margin(1e-4));
  }
}

TEST_CASE("the MuJoCo plant is repeatable and its step does not allocate", "[mujoco]") {
  const BallbotRobot robot;
  SimConfig noisy = noise_free();
  noisy.input_noise_sigma = {0.5, 0.5, 0.5};
  noisy.seed = 11;
  Simulator<BallbotRobot> a(robot, noisy, leaning(robot), mujoco_rezero(robot));
  Simulator<BallbotRobot> b(robot, noisy, leaning(robot), mujoco_rezero(robot));
  for (int k = 0; k < 200; ++k) {
    a.step();
    b.step();
  }
  CHECK(a.state() == b.state());  // bit for bit
  CHECK(a.state() != leaning(robot));
  const long before = amc::test::allocations();
  for (int k = 0; k < 100; ++k) a.step();
  CHECK(amc::test::allocations() == before);
}

TEST_CASE("a bad number in MuJoCo's step leaves a non-finite state, as on the model", "[mujoco]") {
  const BallbotRobot robot;
  Simulator<BallbotRobot> model(robot, noise_free(), leaning(robot));
  Simulator<BallbotRobot> mujoco(robot, noise_free(), leaning(robot), mujoco_rezero(robot));
  mujoco.step();
  REQUIRE(mujoco.state().allFinite());
  // A NaN torque: MuJoCo would zero it and step on; the plant says the state is gone, as the model's does.
  const Input bad(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0);
  model.set_torque(bad);
  mujoco.set_torque(bad);
  model.step();
  mujoco.step();
  CHECK_FALSE(model.state().allFinite());
  CHECK_FALSE(mujoco.state().allFinite());
}

TEST_CASE("the cart-pole on MuJoCo swings as the model does", "[mujoco]") {
  const CartPoleRobot robot;
  SimConfig c;
  c.step_s = 0.001;
  const CartPoleRobot::State x0(0.0, 0.0, 0.3, 0.0);
  Simulator<CartPoleRobot> model(robot, c, x0);
  Simulator<CartPoleRobot> mujoco(robot, c, x0,
                                  std::make_unique<MujocoPlant<CartPoleRobot>>(robot, robot_config("cartpole.xml"), 0.001));
  model.set_torque(CartPoleRobot::Input(2.0));
  mujoco.set_torque(CartPoleRobot::Input(2.0));
  for (int k = 0; k < 2000; ++k) {
    model.step();
    mujoco.step();
  }
  // Both RK4 at 1 kHz on the same equations: 2 s of swinging agree to the integrators' rounding.
  CHECK((model.state() - mujoco.state()).cwiseAbs().maxCoeff() < 1e-6);
}
