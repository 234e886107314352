// Ballbot geometry helpers and the body-force (push) dynamics: ball position
// and its inverse, CoM position/velocity, tilt, J_com^T F. Checked against
// rotation matrices and finite differences written here, not the model's own
// trigonometry.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "amc/model/ballbot.hpp"
#include "model_test_support.hpp"

using amc::model::BallbotModel;
using amc::model::BallbotParameters;
using I = BallbotModel::Index;
using State = BallbotModel::State;
using Input = BallbotModel::Input;
using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

constexpr int kQ[5] = {I::phi_x, I::phi_y, I::theta_x, I::theta_y, I::theta_z};

Matrix3d orientation(const State& x) {
  return (Eigen::AngleAxisd(x(I::theta_z), Vector3d::UnitZ()) * Eigen::AngleAxisd(x(I::theta_y), Vector3d::UnitY()) *
          Eigen::AngleAxisd(x(I::theta_x), Vector3d::UnitX()))
      .toRotationMatrix();
}

// p_com from the conventions: ball centre (r phi_y, -r phi_x, r) plus R (o_x, o_y, l).
Vector3d com_from_rotation(const BallbotParameters& p, const State& x) {
  const Vector3d centre(p.ball_radius * x(I::phi_y), -p.ball_radius * x(I::phi_x), p.ball_radius);
  return centre + orientation(x) * Vector3d(p.body_com_offset_x, p.body_com_offset_y, p.body_com_height);
}

// Non-default geometry so that swapped r and l would show.
BallbotParameters test_parameters() {
  BallbotParameters p;
  p.ball_radius = 0.11;
  p.body_com_height = 0.27;
  return p;
}

// The same with the CoM off the axis (x and y apart, so that a swap would show).
BallbotParameters offset_parameters() {
  BallbotParameters p = test_parameters();
  p.body_com_offset_x = 0.04;
  p.body_com_offset_y = -0.015;
  return p;
}

}  // namespace

TEST_CASE("ballbot ball position follows the convention and set_ball_position inverts it", "[model][ballbot]") {
  const BallbotParameters p = test_parameters();
  const BallbotModel model(p);
  State x = State::Zero();
  x(I::phi_y) = 2.0;  // rolling about world y moves the ball along +x
  x(I::phi_x) = 3.0;  // rolling about world x moves it along -y
  const Vector2d pos = model.ball_position(x);
  CHECK(pos.x() == Approx(2.0 * p.ball_radius).epsilon(1e-15));
  CHECK(pos.y() == Approx(-3.0 * p.ball_radius).epsilon(1e-15));

  std::mt19937 rng(11);
  for (int n = 0; n < 20; ++n) {
    State y = amc::model::test::random_ballbot_state(rng);
    const State before = y;
    const Vector2d target(amc::model::test::uniform(rng, -5, 5), amc::model::test::uniform(rng, -5, 5));
    model.set_ball_position(y, target);
    REQUIRE((model.ball_position(y) - target).norm() <= 1e-14 * (1 + target.norm()));
    // Only phi_x and phi_y changed.
    for (int i = 0; i < 10; ++i) {
      if (i != I::phi_x && i != I::phi_y) REQUIRE(y(i) == before(i));
    }
    // The ball centre of the conventions is where the position says.
    REQUIRE(Vector2d(p.ball_radius * y(I::phi_y), -p.ball_radius * y(I::phi_x)).isApprox(target, 1e-14));
  }
}

TEST_CASE("ballbot tilt is the angle between body z and world z", "[model][ballbot]") {
  std::mt19937 rng(12);
  for (int n = 0; n < 50; ++n) {
    State x = amc::model::test::random_ballbot_state(rng);
    const double expected = std::acos(std::clamp((orientation(x) * Vector3d::UnitZ()).z(), -1.0, 1.0));
    REQUIRE(BallbotModel::tilt(x) == Approx(expected).margin(1e-12));
  }
  State x = State::Zero();
  CHECK(BallbotModel::tilt(x) == 0.0);
  x(I::theta_x) = 1e-9;  // acos would lose this entirely
  CHECK(BallbotModel::tilt(x) == Approx(1e-9).epsilon(1e-12));
  x(I::theta_x) = -0.3;
  x(I::theta_z) = 2.0;  // yaw does not tilt
  CHECK(BallbotModel::tilt(x) == Approx(0.3).epsilon(1e-14));
}

TEST_CASE("ballbot CoM position, velocity and J_com^T F match rotation matrices and finite differences",
          "[model][ballbot]") {
  const BallbotParameters p = GENERATE(test_parameters(), offset_parameters());
  const BallbotModel model(p);
  std::mt19937 rng(13);
  for (int n = 0; n < 50; ++n) {
    const State x = amc::model::test::random_ballbot_state(rng);
    REQUIRE((model.com_position(x) - com_from_rotation(p, x)).norm() <= 1e-13);

    // J_com by central differences of p_com in each coordinate q_j.
    Eigen::Matrix<double, 3, 5> J_fd;
    const double h = 1e-5;
    for (int j = 0; j < 5; ++j) {
      State xp = x, xm = x;
      xp(kQ[j]) += h;
      xm(kQ[j]) -= h;
      J_fd.col(j) = (com_from_rotation(p, xp) - com_from_rotation(p, xm)) / (2 * h);
    }
    Eigen::Matrix<double, 5, 1> dq;
    for (int j = 0; j < 5; ++j) dq(j) = x(kQ[j] + 1);
    // FD truncation ~ h^2 l / 6 ~ 5e-12 per unit rate; rounding ~ 1e-16 / h ~ 1e-11.
    REQUIRE((model.com_velocity(x) - J_fd * dq).norm() <= 1e-9);

    const Vector2d F(amc::model::test::uniform(rng, -50, 50), amc::model::test::uniform(rng, -50, 50));
    const Eigen::Matrix<double, 5, 1> Q = model.body_force_generalized(x, F);
    const Eigen::Matrix<double, 5, 1> Q_fd = J_fd.transpose() * Vector3d(F.x(), F.y(), 0.0);
    INFO("Q " << Q.transpose() << "\nQ_fd " << Q_fd.transpose());
    REQUIRE((Q - Q_fd).norm() <= 1e-8);
  }
}

TEST_CASE("ballbot with a body force: zero force is plain f, power balance dE/dt = tau.omega + F.v_com",
          "[model][ballbot]") {
  const BallbotModel model(GENERATE(BallbotParameters{}, offset_parameters()));
  std::mt19937 rng(14);
  int significant = 0;  // samples where the push power is large enough to matter
  for (int n = 0; n < 50; ++n) {
    const State x = amc::model::test::random_ballbot_state(rng);
    const Input u = amc::model::test::random_ballbot_input(rng);
    State plain, pushed;
    model.dynamics(x, u, plain);
    model.dynamics_with_body_force(x, u, Vector2d::Zero(), pushed);
    REQUIRE(pushed == plain);  // bit for bit

    const Vector2d F(amc::model::test::uniform(rng, -50, 50), amc::model::test::uniform(rng, -50, 50));
    model.dynamics_with_body_force(x, u, F, pushed);
    // The force does move the robot: a change far above rounding.
    REQUIRE((pushed - plain).cwiseAbs().maxCoeff() > 1e-3);
    const double eps = 1e-6;
    const double dE_dt = (model.energy(x + eps * pushed) - model.energy(x - eps * pushed)) / (2 * eps);
    const double motor = u.dot(model.wheel_speeds(x));
    const double push = Vector3d(F.x(), F.y(), 0.0).dot(model.com_velocity(x));
    INFO("dE/dt " << dE_dt << " motor power " << motor << " push power " << push);
    // Scale: the sum of the magnitudes of the power terms; FD error ~1e-9 relative.
    const double scale = u.cwiseAbs().dot(model.wheel_speeds(x).cwiseAbs()) + F.norm() * model.com_velocity(x).norm() + 1.0;
    REQUIRE(std::abs(dE_dt - motor - push) <= 1e-6 * scale);
    if (std::abs(push) > 1e3 * 1e-6 * scale) ++significant;
  }
  // The balance would also hold with the push term dropped if it were always tiny.
  REQUIRE(significant >= 40);
}
