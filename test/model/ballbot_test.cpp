// Ballbot model: exact Jacobians, energy, symmetries, planar motion,
// upright linearization. The physics is checked against independent
// first-principles computations written here (rotation matrices, not the
// generated code), so a wrong derivation cannot pass by agreeing with itself.

#include <catch2/catch.hpp>

#include <cmath>
#include <algorithm>
#include <complex>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Dense>

#include "amc/model/ballbot.hpp"
#include "amc/model/linear_analysis.hpp"
#include "amc/model/odeint_integrator.hpp"
#include "model_test_support.hpp"

using amc::model::BallbotModel;
using amc::model::BallbotParameters;
using amc::model::OdeintRk4Integrator;
using I = BallbotModel::Index;
using State = BallbotModel::State;
using Input = BallbotModel::Input;
using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

Matrix3d rot_x(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix(); }
Matrix3d rot_y(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix(); }
Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix(); }
Matrix3d skew(const Vector3d& v) {
  Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}
Vector3d vee(const Matrix3d& s) { return Vector3d(s(2, 1), s(0, 2), s(1, 0)); }

Matrix3d orientation(const State& x) { return rot_z(x(I::theta_z)) * rot_y(x(I::theta_y)) * rot_x(x(I::theta_x)); }

// Body angular velocity in body axes from [w]x = R^T dR/dt, with dR/dt by the
// product rule (d/da Rk(a) = Rk(a) [e_k]x) -- independent of the generator's Euler-rate formula.
Vector3d body_angular_velocity(const State& x) {
  const Matrix3d Rx = rot_x(x(I::theta_x)), Ry = rot_y(x(I::theta_y)), Rz = rot_z(x(I::theta_z));
  const Matrix3d dR = Rz * skew(Vector3d::UnitZ()) * Ry * Rx * x(I::theta_z_rate) +
                      Rz * Ry * skew(Vector3d::UnitY()) * Rx * x(I::theta_y_rate) +
                      Rz * Ry * Rx * skew(Vector3d::UnitX()) * x(I::theta_x_rate);
  return vee((Rz * Ry * Rx).transpose() * dR);
}

// Euler-rate matrix E(theta): omega_body = E theta_dot (Z-Y-X angles).
Matrix3d euler_rate_matrix(double thx, double thy) {
  Matrix3d E;
  E << 1, 0, -std::sin(thy), 0, std::cos(thx), std::sin(thx) * std::cos(thy), 0, -std::sin(thx),
      std::cos(thx) * std::cos(thy);
  return E;
}

// d(omega_body)/dt from angles, rates and angular accelerations (derivative of E theta_dot).
Vector3d body_angular_acceleration(const State& x, const State& xdot) {
  const double sx = std::sin(x(I::theta_x)), cx = std::cos(x(I::theta_x));
  const double sy = std::sin(x(I::theta_y)), cy = std::cos(x(I::theta_y));
  const double dx = x(I::theta_x_rate), dy = x(I::theta_y_rate), dz = x(I::theta_z_rate);
  const double ax = xdot(I::theta_x_rate), ay = xdot(I::theta_y_rate), az = xdot(I::theta_z_rate);
  return Vector3d(ax - cy * dy * dz - sy * az,
                  -sx * dx * dy + cx * ay + cx * dx * cy * dz - sx * sy * dy * dz + sx * cy * az,
                  -cx * dx * dy - sx * ay - sx * dx * cy * dz - cx * sy * dy * dz + cx * cy * az);
}

// Kinetic + potential energy from the geometric definitions of the model.
double first_principles_energy(const BallbotParameters& p, const State& x) {
  const Matrix3d R = orientation(x);
  const Vector3d w_ball(x(I::phi_x_rate), x(I::phi_y_rate), 0.0);
  const Vector3d v_ball(p.ball_radius * x(I::phi_y_rate), -p.ball_radius * x(I::phi_x_rate), 0.0);
  const Vector3d w_body = body_angular_velocity(x);
  // d/dt (R o) = R [w_body]x o, o = (o_x, o_y, l) the CoM in body axes
  const Vector3d com(p.body_com_offset_x, p.body_com_offset_y, p.body_com_height);
  const Vector3d v_body = v_ball + R * w_body.cross(com);
  const Vector3d inertia(p.body_inertia_x, p.body_inertia_y, p.body_inertia_z);
  const double kinetic = 0.5 * p.ball_mass * v_ball.squaredNorm() + 0.5 * p.ball_inertia * w_ball.squaredNorm() +
                         0.5 * p.body_mass * v_body.squaredNorm() +
                         0.5 * w_body.dot(inertia.cwiseProduct(w_body));
  const double com_height = p.ball_radius + (R * com).z();
  return kinetic + p.gravity * (p.body_mass * com_height + p.ball_mass * p.ball_radius);
}

Vector3d first_principles_wheel_speeds(const BallbotParameters& p, const State& x) {
  const double alpha = p.wheel_zenith_angle_deg * std::numbers::pi / 180.0;
  const Vector3d w_ball(x(I::phi_x_rate), x(I::phi_y_rate), 0.0);
  const Vector3d relative = orientation(x).transpose() * w_ball - body_angular_velocity(x);
  Vector3d omega;
  for (int i = 0; i < 3; ++i) {
    const double beta = i * 2.0 * std::numbers::pi / 3.0;
    const Vector3d d(-std::cos(alpha) * std::cos(beta), -std::cos(alpha) * std::sin(beta), std::sin(alpha));
    omega(i) = p.ball_radius / p.wheel_radius * d.dot(relative);
  }
  return omega;
}

double max_tilt(const State& x) { return std::max(std::abs(x(I::theta_x)), std::abs(x(I::theta_y))); }

BallbotParameters with_offset(double off_x, double off_y, BallbotParameters p = {}) {
  p.body_com_offset_x = off_x;
  p.body_com_offset_y = off_y;
  return p;
}

// On the axis, then off it: the generated functions of both models.
const BallbotParameters kOffsetCases[] = {with_offset(0.0, 0.0), with_offset(0.01, -0.01), with_offset(-0.05, 0.03)};

}  // namespace

TEST_CASE("ballbot A and B match central finite differences on 100 random states", "[model][ballbot]") {
  const BallbotParameters p = GENERATE(from_range(std::begin(kOffsetCases), std::end(kOffsetCases)));
  INFO("CoM offset (" << p.body_com_offset_x << ", " << p.body_com_offset_y << ") m");
  const BallbotModel model(p);
  REQUIRE(model.has_com_offset() == (p.body_com_offset_x != 0.0 || p.body_com_offset_y != 0.0));
  std::mt19937 rng(1);
  const auto f = [&](const State& x, const Input& u, State& xdot) { model.dynamics(x, u, xdot); };
  double worst = 0.0;
  for (int n = 0; n < 100; ++n) {
    const State x = amc::model::test::random_ballbot_state(rng);
    const Input u = amc::model::test::random_ballbot_input(rng);
    State xdot, xdot_ref;
    BallbotModel::StateMatrix A, A_fd;
    BallbotModel::InputMatrix B, B_fd;
    model.jacobians(x, u, xdot, A, B);
    model.dynamics(x, u, xdot_ref);
    REQUIRE((xdot - xdot_ref).cwiseAbs().maxCoeff() <= 1e-12 * (1.0 + xdot_ref.cwiseAbs().maxCoeff()));
    amc::model::test::central_differences<10, 3>(f, x, u, A_fd, B_fd);
    const double err = std::max(amc::model::test::max_relative_error(A, A_fd), amc::model::test::max_relative_error(B, B_fd));
    worst = std::max(worst, err);
    INFO("state " << n << ": " << x.transpose());
    REQUIRE(err < 1e-6);
  }
  WARN("worst relative Jacobian error vs finite differences: " << worst);
}

TEST_CASE("ballbot energy and wheel speeds equal first-principles geometry", "[model][ballbot]") {
  // Non-default inertias (and offsets, x and y apart) so that a swapped parameter would show.
  BallbotParameters p = GENERATE(from_range(std::begin(kOffsetCases), std::end(kOffsetCases)));
  p.body_inertia_x = 1.7;
  p.body_inertia_y = 1.9;
  p.body_inertia_z = 0.2;
  p.wheel_zenith_angle_deg = 50.0;
  const BallbotModel model(p);
  std::mt19937 rng(2);
  for (int n = 0; n < 50; ++n) {
    const State x = amc::model::test::random_ballbot_state(rng);
    const double e_ref = first_principles_energy(p, x);
    REQUIRE(std::abs(model.energy(x) - e_ref) <= 1e-12 * std::abs(e_ref));
    const Vector3d w_ref = first_principles_wheel_speeds(p, x);
    REQUIRE((model.wheel_speeds(x) - w_ref).cwiseAbs().maxCoeff() <= 1e-12 * (1.0 + w_ref.cwiseAbs().maxCoeff()));
  }
}

TEST_CASE("ballbot power balance: dE/dt along f equals motor power tau^T omega", "[model][ballbot]") {
  // This pins the generalized forces (virtual power) to the wheel kinematics.
  const BallbotModel model(GENERATE(from_range(std::begin(kOffsetCases), std::end(kOffsetCases))));
  std::mt19937 rng(3);
  for (int n = 0; n < 50; ++n) {
    const State x = amc::model::test::random_ballbot_state(rng);
    const Input u = amc::model::test::random_ballbot_input(rng);
    State xdot;
    model.dynamics(x, u, xdot);
    const double eps = 1e-6;
    const double dE_dt = (model.energy(x + eps * xdot) - model.energy(x - eps * xdot)) / (2 * eps);
    const Vector3d omega = model.wheel_speeds(x);
    const double power = u.dot(omega);
    INFO("dE/dt " << dE_dt << " motor power " << power);
    REQUIRE(std::abs(dE_dt - power) <= 1e-6 * (u.cwiseAbs().dot(omega.cwiseAbs()) + 1.0));
  }
}

TEST_CASE("ballbot energy is conserved without input (RK4 at 1 kHz)", "[model][ballbot]") {
  const BallbotModel model(GENERATE(from_range(std::begin(kOffsetCases), std::end(kOffsetCases))));
  OdeintRk4Integrator<BallbotModel> integrator(model);
  std::mt19937 rng(4);
  const Input zero = Input::Zero();
  double worst = 0.0;
  for (int n = 0; n < 10; ++n) {
    State x = amc::model::test::random_ballbot_state(rng);
    const double e0 = model.energy(x);
    double t = 0.0;
    for (; t < 10.0 && max_tilt(x) < 1.2; t += 1e-3) {
      integrator.step(x, zero, 1e-3);
      worst = std::max(worst, std::abs(model.energy(x) - e0) / std::abs(e0));
    }
    INFO("trajectory " << n << " ran " << t << " s");
    REQUIRE(t > 0.1);  // it did move before falling over
    REQUIRE(worst < 1e-6);
  }
  WARN("worst relative energy drift: " << worst);
}

// Mirror x <-> y (world reflection S swapping the x and y axes, and the same
// swap of the body axes). It maps positions p -> S p, angular velocities
// (pseudovectors) w -> -S w, the orientation R -> S R S. Consequences:
//   ball centre (r phi_y, -r phi_x) -> (-r phi_x, r phi_y): phi_x' = -phi_y, phi_y' = -phi_x (rates alike);
//   body: S Rx(a) S = Ry(-a), S Ry(b) S = Rx(-b), S Rz(c) S = Rz(-c), so
//   R' = Rz(-th_z) Rx(-th_y) Ry(-th_x) -- the *order* of the tilts flips, so in
//   Z-Y-X angles the map is th_x' ~ -th_y, th_y' ~ -th_x, th_z' ~ -th_z only to
//   first order. The test therefore mirrors exactly through R and w_body and
//   compares physical accelerations: ball (phi_x'', phi_y'') -> (-phi_y'', -phi_x''),
//   body angular acceleration dw' = -S dw.
// It is a symmetry only if I_ax = I_ay (the body swap must keep the inertia) and
// with zero torque: the body swap moves the wheel azimuths 0/120/240 deg to
// 90/-30/-150 deg, which is not the wheel set; with zero torque the massless
// wheels play no role.
TEST_CASE("ballbot mirror symmetry x <-> y with I_ax = I_ay and zero torque", "[model][ballbot]") {
  BallbotParameters p;
  p.body_inertia_y = p.body_inertia_x;
  const BallbotModel model(p);
  Matrix3d S;
  S << 0, 1, 0, 1, 0, 0, 0, 0, 1;
  std::mt19937 rng(5);
  const Input zero = Input::Zero();
  for (int n = 0; n < 50; ++n) {
    const State x = amc::model::test::random_ballbot_state(rng);
    // Mirrored state: orientation through the rotation matrix, rates through w_body.
    const Matrix3d Rm = S * orientation(x) * S;
    State xm;
    xm(I::theta_y) = std::asin(-Rm(2, 0));
    xm(I::theta_x) = std::atan2(Rm(2, 1), Rm(2, 2));
    xm(I::theta_z) = std::atan2(Rm(1, 0), Rm(0, 0));
    const Vector3d w_mirrored = -S * body_angular_velocity(x);
    const Vector3d rates = euler_rate_matrix(xm(I::theta_x), xm(I::theta_y)).inverse() * w_mirrored;
    xm(I::theta_x_rate) = rates(0);
    xm(I::theta_y_rate) = rates(1);
    xm(I::theta_z_rate) = rates(2);
    xm(I::phi_x) = -x(I::phi_y);
    xm(I::phi_y) = -x(I::phi_x);
    xm(I::phi_x_rate) = -x(I::phi_y_rate);
    xm(I::phi_y_rate) = -x(I::phi_x_rate);
    REQUIRE((orientation(xm) - Rm).cwiseAbs().maxCoeff() < 1e-12);
    REQUIRE((body_angular_velocity(xm) - w_mirrored).cwiseAbs().maxCoeff() < 1e-12);

    State xdot, xdot_m;
    model.dynamics(x, zero, xdot);
    model.dynamics(xm, zero, xdot_m);
    const double scale = 1.0 + xdot.cwiseAbs().maxCoeff();
    REQUIRE(std::abs(xdot_m(I::phi_x_rate) + xdot(I::phi_y_rate)) < 1e-10 * scale);
    REQUIRE(std::abs(xdot_m(I::phi_y_rate) + xdot(I::phi_x_rate)) < 1e-10 * scale);
    const Vector3d dw = body_angular_acceleration(x, xdot);
    const Vector3d dw_m = body_angular_acceleration(xm, xdot_m);
    REQUIRE((dw_m + S * dw).cwiseAbs().maxCoeff() < 1e-10 * scale);
  }
  // With I_ax != I_ay the same construction must break the symmetry.
  const BallbotModel asymmetric([] {
    BallbotParameters q;
    q.body_inertia_y = 1.5 * q.body_inertia_x;
    return q;
  }());
  State x = State::Zero();
  x(I::theta_x) = 0.3;
  x(I::theta_z_rate) = 1.5;
  State xm = State::Zero();  // one tilt only: the first-order map is exact (R' = Rz(0) Ry(-0.3)).
  xm(I::theta_y) = -0.3;
  // w_body = (0, sin(0.3), cos(0.3)) * 1.5 -> -S w = -(sin(0.3), 0, cos(0.3)) * 1.5 = E(0, -0.3) (0, 0, -1.5)
  xm(I::theta_z_rate) = -1.5;
  State xdot, xdot_m;
  asymmetric.dynamics(x, zero, xdot);
  asymmetric.dynamics(xm, zero, xdot_m);
  const Vector3d dw = body_angular_acceleration(x, xdot), dw_m = body_angular_acceleration(xm, xdot_m);
  REQUIRE((dw_m + S * dw).cwiseAbs().maxCoeff() > 1e-3);
}

// Mirror in the x-z plane (y -> -y), body axes likewise: S = diag(1, -1, 1),
// S Rx(a) S = Rx(-a), S Ry(b) S = Ry(b), S Rz(c) S = Rz(-c), so the Z-Y-X
// order is kept and the map is exact in coordinates:
//   th_x -> -th_x, th_y -> th_y, th_z -> -th_z, phi_x -> -phi_x, phi_y -> phi_y (rates alike).
// Body y -> -y maps wheel azimuth beta -> -beta: wheel 1 stays, wheels 2 and 3
// swap, and a torque (pseudoscalar about its axis) flips sign:
//   tau' = -(tau_1, tau_3, tau_2). Needs no inertia symmetry, holds with torque.
TEST_CASE("ballbot mirror symmetry y -> -y holds in coordinates, with torque", "[model][ballbot]") {
  const BallbotModel model;
  const Eigen::Matrix<double, 10, 1> sign = (Eigen::Matrix<double, 10, 1>() << -1, -1, 1, 1, -1, -1, -1, -1, 1, 1).finished();
  const BallbotModel::StateMatrix P = sign.asDiagonal();
  Eigen::Matrix3d Pu;
  Pu << -1, 0, 0, 0, 0, -1, 0, -1, 0;
  std::mt19937 rng(6);
  for (int n = 0; n < 50; ++n) {
    const State x = amc::model::test::random_ballbot_state(rng);
    const Input u = amc::model::test::random_ballbot_input(rng);
    State xdot, xdot_m;
    BallbotModel::StateMatrix A, A_m;
    BallbotModel::InputMatrix B, B_m;
    model.jacobians(x, u, xdot, A, B);
    model.jacobians(P * x, Pu * u, xdot_m, A_m, B_m);
    REQUIRE((xdot_m - P * xdot).cwiseAbs().maxCoeff() < 1e-12 * (1.0 + xdot.cwiseAbs().maxCoeff()));
    REQUIRE((A_m - P * A * P).cwiseAbs().maxCoeff() < 1e-10 * (1.0 + A.cwiseAbs().maxCoeff()));
    REQUIRE((B_m - P * B * Pu.transpose()).cwiseAbs().maxCoeff() < 1e-10 * (1.0 + B.cwiseAbs().maxCoeff()));
  }
}

// Rotating the world by c about z (body unchanged) is a symmetry for any
// torque: th_z -> th_z + c, and the ball angles rotate with the ball centre,
// (phi_y, -phi_x) -> Rz(c) (phi_y, -phi_x).
TEST_CASE("ballbot dynamics are invariant under yaw rotation", "[model][ballbot]") {
  const BallbotModel model;
  std::mt19937 rng(7);
  for (int n = 0; n < 50; ++n) {
    const State x = amc::model::test::random_ballbot_state(rng);
    const Input u = amc::model::test::random_ballbot_input(rng);
    const double c = amc::model::test::uniform(rng, -3.0, 3.0);
    const Eigen::Matrix2d Rc = Eigen::Rotation2Dd(c).toRotationMatrix();
    // Ball position (r phi_y, -r phi_x) rotates; (phi_x, phi_y) = (-y, x) / r.
    auto rotate_ball = [&](double phx, double phy, double& out_x, double& out_y) {
      const Eigen::Vector2d pos = Rc * Eigen::Vector2d(phy, -phx);
      out_x = -pos.y();
      out_y = pos.x();
    };
    State xr = x;
    xr(I::theta_z) += c;
    rotate_ball(x(I::phi_x), x(I::phi_y), xr(I::phi_x), xr(I::phi_y));
    rotate_ball(x(I::phi_x_rate), x(I::phi_y_rate), xr(I::phi_x_rate), xr(I::phi_y_rate));
    State xdot, xdot_r, expected;
    model.dynamics(x, u, xdot);
    model.dynamics(xr, u, xdot_r);
    expected = xdot;  // tilts, yaw and their rates are unchanged
    rotate_ball(xdot(I::phi_x), xdot(I::phi_y), expected(I::phi_x), expected(I::phi_y));
    rotate_ball(xdot(I::phi_x_rate), xdot(I::phi_y_rate), expected(I::phi_x_rate), expected(I::phi_y_rate));
    REQUIRE((xdot_r - expected).cwiseAbs().maxCoeff() < 1e-10 * (1.0 + xdot.cwiseAbs().maxCoeff()));
  }
}

// Restricted to the plane th_y = phi_y = th_z = 0 (rates zero) the body tilts
// about x and the ball rolls along y. The plane is the fixed set of the mirror
// x -> -x (S = diag(-1, 1, 1)), so it is invariant with zero torque. With
// torque it stays invariant when the motor torques give a reaction torque on
// the body along body x only: sum_i tau_i d_i has no y and no z component,
// i.e. tau_2 = tau_3 and tau_1 + tau_2 + tau_3 = 0, tau ~ (2, -1, -1).
// For the plane th_x = phi_x = th_z = 0 likewise tau ~ (0, 1, -1).
TEST_CASE("ballbot motion restricted to a plane stays in the plane", "[model][ballbot]") {
  const BallbotModel model;
  OdeintRk4Integrator<BallbotModel> integrator(model);
  struct Plane {
    int in_plane[4];
    int out_of_plane[6];
    Input in_plane_torque;
  };
  const Plane planes[2] = {
      {{I::theta_x, I::theta_x_rate, I::phi_x, I::phi_x_rate},
       {I::theta_y, I::theta_y_rate, I::theta_z, I::theta_z_rate, I::phi_y, I::phi_y_rate},
       Input(2, -1, -1)},
      {{I::theta_y, I::theta_y_rate, I::phi_y, I::phi_y_rate},
       {I::theta_x, I::theta_x_rate, I::theta_z, I::theta_z_rate, I::phi_x, I::phi_x_rate},
       Input(0, 1, -1)},
  };
  auto out_of_plane = [](const State& x, const Plane& plane) {
    double m = 0.0;
    for (int i : plane.out_of_plane) m = std::max(m, std::abs(x(i)));
    return m;
  };
  std::mt19937 rng(8);
  for (const Plane& plane : planes) {
    for (int n = 0; n < 5; ++n) {
      State x0 = State::Zero();
      x0(plane.in_plane[0]) = amc::model::test::uniform(rng, -0.5, 0.5);
      x0(plane.in_plane[1]) = amc::model::test::uniform(rng, -2, 2);
      x0(plane.in_plane[2]) = amc::model::test::uniform(rng, -5, 5);
      x0(plane.in_plane[3]) = amc::model::test::uniform(rng, -2, 2);
      const double gain = amc::model::test::uniform(rng, 0.5, 2.0);
      for (bool with_torque : {false, true}) {
        State x = x0;
        for (int k = 0; k < 2000 && max_tilt(x) < 1.2; ++k) {
          // A time-varying in-plane torque, a crude tilt feedback.
          const Input u = with_torque ? Input(gain * x(plane.in_plane[0]) * plane.in_plane_torque) : Input::Zero();
          integrator.step(x, u, 1e-3);
          REQUIRE(out_of_plane(x, plane) < 1e-12);
        }
      }
      // A torque on wheel 1 alone acts out of the plane (it yaws the body): the check can fail.
      State x = x0;
      for (int k = 0; k < 200; ++k) integrator.step(x, Input(1, 0, 0), 1e-3);
      REQUIRE(out_of_plane(x, plane) > 1e-4);
    }
  }
}

// Upright linearization. The planar model about one axis (coordinates phi, th),
//   M = [[(m_k + m_a) r_k^2 + I_k, m_a r_k l], [m_a r_k l, m_a l^2 + I_a]], gravity stiffness m_a g l on th,
// gives lambda^2 = m_a g l M_11 / det M; the 3D model must have +-lambda_x, +-lambda_y and
// six zero eigenvalues (ball position, yaw, and the double zero of each plane).
TEST_CASE("ballbot upright equilibrium: unstable real pair per tilt axis, controllable", "[model][ballbot]") {
  const BallbotParameters p;
  const BallbotModel model(p);
  State xdot;
  BallbotModel::StateMatrix A;
  BallbotModel::InputMatrix B;
  model.jacobians(State::Zero(), Input::Zero(), xdot, A, B);
  REQUIRE(xdot.cwiseAbs().maxCoeff() == 0.0);  // upright is an equilibrium

  auto planar_lambda = [&](double body_inertia) {
    const double r = p.ball_radius, l = p.body_com_height;
    const double m11 = (p.ball_mass + p.body_mass) * r * r + p.ball_inertia;
    const double m12 = p.body_mass * r * l;
    const double m22 = p.body_mass * l * l + body_inertia;
    return std::sqrt(p.body_mass * p.gravity * l * m11 / (m11 * m22 - m12 * m12));
  };
  const double lambda_x = planar_lambda(p.body_inertia_x), lambda_y = planar_lambda(p.body_inertia_y);

  amc::model::Eigenvalues<10> ev;
  REQUIRE(amc::model::eigenvalues<10>(A, ev));
  std::vector<double> unstable, stable;
  int zeros = 0;
  for (int i = 0; i < 10; ++i) {
    REQUIRE(std::abs(ev(i).imag()) < 1e-6);  // all real
    if (ev(i).real() > 1e-6) unstable.push_back(ev(i).real());
    else if (ev(i).real() < -1e-6) stable.push_back(ev(i).real());
    else ++zeros;
  }
  REQUIRE(unstable.size() == 2);
  REQUIRE(stable.size() == 2);
  REQUIRE(zeros == 6);
  std::sort(unstable.begin(), unstable.end());
  std::sort(stable.begin(), stable.end());
  const double lo = std::min(lambda_x, lambda_y), hi = std::max(lambda_x, lambda_y);
  REQUIRE(unstable[0] == Approx(lo).epsilon(1e-9));
  REQUIRE(unstable[1] == Approx(hi).epsilon(1e-9));
  REQUIRE(stable[0] == Approx(-hi).epsilon(1e-9));
  REQUIRE(stable[1] == Approx(-lo).epsilon(1e-9));
  WARN("upright eigenvalues +-" << lambda_x << " (about x), +-" << lambda_y << " (about y) 1/s");

  // Controllability: rank of [B AB ... A^9 B] (columns normalized), threshold
  // well above rounding (~1e-14) and well below the smallest true singular value.
  const auto C = amc::model::test::controllability_matrix<10, 3>(A, B);
  const auto sv = amc::model::singularValues<10, 30>(C);
  const double ratio = sv(9) / sv(0);
  WARN("controllability: smallest/largest singular value " << ratio);
  REQUIRE(ratio > 1e-8);
  // PBH test at the unstable eigenvalues: rank [A - lambda I, B] = 10.
  for (double lambda : unstable) {
    Eigen::Matrix<double, 10, 13> pbh;
    pbh << A - lambda * BallbotModel::StateMatrix::Identity(), B;
    REQUIRE(Eigen::FullPivLU<Eigen::Matrix<double, 10, 13>>(pbh).setThreshold(1e-10).rank() == 10);
  }
  // Sanity check that the rank test can fail: the yaw state cannot be reached
  // through tilt-plane torques only, B restricted to tau ~ (2, -1, -1) and (0, 1, -1).
  Eigen::Matrix<double, 3, 2> planar_torques;
  planar_torques << 2, 0, -1, 1, -1, -1;
  const Eigen::Matrix<double, 10, 2> B_planar = B * planar_torques;
  const auto C_planar = amc::model::test::controllability_matrix<10, 2>(A, B_planar);
  const auto sv_planar = amc::model::singularValues<10, 20>(C_planar);
  REQUIRE(sv_planar(9) / sv_planar(0) < 1e-12);
}
