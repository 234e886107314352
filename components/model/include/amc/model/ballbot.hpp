#pragma once

// Full nonlinear 3D model of the ballbot Rezero (Neunert et al., Sec. IV-A):
// two rigid bodies (ball, upper body), rolling without slip, no friction,
// wheel and motor inertia neglected, motor torques as inputs.
//
// Conventions (fixed, so that results are comparable):
//   state  x = [th_x dth_x th_y dth_y th_z dth_z phi_x dphi_x phi_y dphi_y]  (rad, rad/s)
//   input  u = [tau_1 tau_2 tau_3]  motor torques (N m)
//   body orientation R = Rz(th_z) Ry(th_y) Rx(th_x)
//   ball centre (r_k phi_y, -r_k phi_x, r_k), ball angular velocity (dphi_x, dphi_y, 0) in world axes
//   body CoM at R (o_x, o_y, l) from the ball centre (o: the CoM offset in the body's x-y plane, default 0)
//   wheel i at azimuth beta_i = 0, 120, 240 deg about body z, zenith angle alpha:
//     omega_i = (r_k / r_w) d_i^T (R^T omega_ball - omega_body),
//     d_i = (-cos(alpha) cos(beta_i), -cos(alpha) sin(beta_i), sin(alpha))
//   motor torques enter by virtual power, Q = (d omega / d dq)^T tau.
// The equations M(q) ddq = Q - h with q = (phi_x, phi_y, th_x, th_y, th_z) are
// derived by Lagrange in tools/model_gen/ballbot_gen.py (SymPy) and generated
// into straight-line C++; A and B are exact:
//   d ddq/dq = M^-1 (dQ/dq - dh/dq - dM/dq ddq), d ddq/d dq = M^-1 d(Q-h)/d dq, d ddq/d tau = M^-1 J_w^T.
// The generated code has two sets of functions: the model with the CoM on the
// body axis (o = 0) and the one with an offset. The model picks one at
// construction, the first for a zero offset, so that a zero offset computes
// exactly (to the last bit) what the model did before it had an offset.

#include <array>

#include "amc/model/generated/ballbot_constants.hpp"
#include "amc/model/model.hpp"
#include "amc/model/operation_count.hpp"

namespace amc::model {

// Default values: Rezero (the paper's robot). Field names equal the keys of
// the [ballbot] table in config/robots/rezero.toml.
struct BallbotParameters {
  double ball_radius = 0.125;            // r_k (m)
  double ball_mass = 2.65;               // m_k (kg)
  double ball_inertia = 0.0166;          // I_k, isotropic (kg m^2)
  double body_mass = 18.66;              // m_a (kg)
  double body_com_height = 0.1956;       // l, ball centre to body CoM along the body axis (m)
  double body_com_offset_x = 0.0;        // o_x, body CoM off the body axis along body x (m)
  double body_com_offset_y = 0.0;        // o_y, likewise along body y (m): the CoM at R (o_x, o_y, l)
  double body_inertia_x = 1.80;          // I_ax about the CoM, body x (kg m^2)
  double body_inertia_y = 1.8037;        // I_ay about the CoM, body y (kg m^2)
  double body_inertia_z = 0.166703;      // I_az about the CoM, body z (kg m^2)
  double wheel_radius = 0.064;           // r_w omniwheel radius (m)
  double wheel_zenith_angle_deg = 45.0;  // alpha (degrees)
  double gravity = 9.81;                 // g (m/s^2)
  double max_motor_torque = 10.0;        // |tau_i| limit, symmetric (N m); not used by f
};

class BallbotModel : public ModelTypes<10, 3> {
 public:
  // Named state indices (paper order).
  struct Index {
    static constexpr int theta_x = 0, theta_x_rate = 1;
    static constexpr int theta_y = 2, theta_y_rate = 3;
    static constexpr int theta_z = 4, theta_z_rate = 5;
    static constexpr int phi_x = 6, phi_x_rate = 7;
    static constexpr int phi_y = 8, phi_y_rate = 9;
  };

  // Second-order form (SecondOrderModel), in the order of the generated
  // equations q = (phi_x, phi_y, th_x, th_y, th_z).
  static constexpr int nq = 5;
  static constexpr std::array<int, 5> position_index{Index::phi_x, Index::phi_y, Index::theta_x, Index::theta_y,
                                                     Index::theta_z};
  static constexpr std::array<int, 5> rate_index{Index::phi_x_rate, Index::phi_y_rate, Index::theta_x_rate,
                                                 Index::theta_y_rate, Index::theta_z_rate};
  using AccelerationStateMatrix = Eigen::Matrix<double, 5, 10>;
  using AccelerationInputMatrix = Eigen::Matrix<double, 5, 3>;

  BallbotModel() : BallbotModel(BallbotParameters{}) {}
  // Derives the generated code's constants once (including cos/sin of alpha).
  explicit BallbotModel(const BallbotParameters& parameters);

  const BallbotParameters& parameters() const { return parameters_; }

  void dynamics(const State& x, const Input& u, State& xdot) const;
  void jacobians(const State& x, const Input& u, State& xdot, StateMatrix& A, InputMatrix& B) const;
  // The rate rows of A and B alone: Ax = d qdd / dx, Au = d qdd / du, rows in q order.
  void acceleration_jacobians(const State& x, const Input& u, State& xdot, AccelerationStateMatrix& Ax,
                              AccelerationInputMatrix& Au) const;
  // The same at four points at once, one per lane (LaneSecondOrderModel).
  void acceleration_jacobians(const LaneMatrix<10, 1>& x, const LaneMatrix<3, 1>& u, LaneMatrix<10, 1>& xdot,
                              LaneMatrix<5, 10>& Ax, LaneMatrix<5, 3>& Au) const;

  // Floating-point operations of one evaluation of f and of the acceleration
  // Jacobians, counted by running their code on CountedDouble (only a few
  // operations on constants alone, done in doubles, go uncounted).
  OperationCount dynamics_operations() const;
  OperationCount acceleration_jacobians_operations() const;

  // Kinetic plus potential energy (J); potential zero with both centres at
  // ground level, so it is positive near upright.
  double energy(const State& x) const;

  // Omniwheel speeds omega_1..3 (rad/s), relative to the body; the motor power
  // is tau^T omega, which is also dE/dt along f (tested).
  Eigen::Vector3d wheel_speeds(const State& x) const;

  // f with a horizontal world force F = (F_x, F_y, 0) (N) on the body's centre
  // of mass (a push): M(q) ddq = Q - h + J_com(q)^T F, where
  //   p_com(q) = (r_k phi_y, -r_k phi_x, r_k) + R(theta) (o_x, o_y, l),
  //   J_com = d p_com / dq, q = (phi_x, phi_y, th_x, th_y, th_z),
  // written out in ballbot.cpp. By virtual power the push adds F . v_com to
  // dE/dt (tested). A zero force gives exactly dynamics(). Allocation-free.
  void dynamics_with_body_force(const State& x, const Input& u, const Eigen::Vector2d& force_world, State& xdot) const;

  // Generalized force J_com(q)^T (F_x, F_y, 0) of a horizontal force on the
  // body CoM, in q order (phi_x, phi_y, th_x, th_y, th_z).
  Eigen::Matrix<double, 5, 1> body_force_generalized(const State& x, const Eigen::Vector2d& force_world) const;

  // World position of the body CoM, p_com above, and its velocity J_com dq.
  Eigen::Vector3d com_position(const State& x) const;
  Eigen::Vector3d com_velocity(const State& x) const;

  // World (X, Y) of the ball centre (= its ground contact point): (r_k phi_y, -r_k phi_x).
  Eigen::Vector2d ball_position(const State& x) const;
  // The inverse: sets phi_x, phi_y of x so that ball_position(x) == p; nothing else changes.
  void set_ball_position(State& x, const Eigen::Vector2d& p) const;

  // Angle between the body z axis and the world z axis (rad, in [0, pi]):
  // acos((R e_z)_z) = acos(cos th_x cos th_y), computed without acos's loss near 0.
  static double tilt(const State& x);

  // The body lean (th_x, th_y) at which the CoM is straight above the ball
  // centre: with the robot at rest there, gravity has no moment about the
  // ball and f(x, 0) = 0 for any yaw and ball position. In closed form: the
  // horizontal part of R (o_x, o_y, l) vanishes (Rz only turns it) for
  //   th_x = atan2(o_y, l),  th_y = -atan2(o_x, sqrt(o_y^2 + l^2)).
  // (0, 0) exactly for a zero offset.
  Eigen::Vector2d equilibrium_lean() const;

  // Whether the CoM is off the body axis (the model runs the generated
  // offset functions).
  bool has_com_offset() const { return com_offset_; }

 private:
  BallbotParameters parameters_;
  generated::ballbot::Constants constants_;  // raw + parameter-only subexpressions
  bool com_offset_;
};

}  // namespace amc::model
