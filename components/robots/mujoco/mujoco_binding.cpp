#include "amc/robots/mujoco_binding.hpp"

#include <cmath>

#include <Eigen/Geometry>

namespace amc::robots {

namespace mujoco_detail {

int id_of(const mjModel* m, mjtObj type, const char* what, const char* name) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) throw std::invalid_argument(std::string("the MuJoCo model has no ") + what + " '" + name + "'");
  return id;
}

int joint_of(const mjModel* m, const char* name, mjtJoint type) {
  static constexpr const char* kNames[] = {"free", "ball", "slide", "hinge"};
  const int j = id_of(m, mjOBJ_JOINT, "joint", name);
  if (m->jnt_type[j] != type) {
    throw std::invalid_argument(std::string("the MuJoCo model's joint '") + name + "' is a " +
                                kNames[m->jnt_type[j]] + " joint, not a " + kNames[type] + " joint");
  }
  return j;
}

int actuator_of(const mjModel* m, const char* name, mjtTrn target_type, int target) {
  const int a = id_of(m, mjOBJ_ACTUATOR, "actuator", name);
  if (m->actuator_trntype[a] != target_type || m->actuator_trnid[2 * a] != target) {
    throw std::invalid_argument(std::string("the MuJoCo model's actuator '") + name + "' drives another " +
                                (target_type == mjTRN_SITE ? "site" : "joint") + " than this robot's");
  }
  if (m->actuator_dyntype[a] != mjDYN_NONE || m->actuator_gaintype[a] != mjGAIN_FIXED ||
      m->actuator_biastype[a] != mjBIAS_NONE || m->actuator_gainprm[a * mjNGAIN] != 1.0) {
    throw std::invalid_argument(std::string("the MuJoCo model's actuator '") + name +
                                "' is not a motor (its force must be the control times its gear)");
  }
  return a;
}

}  // namespace mujoco_detail

namespace {

using mujoco_detail::actuator_of;
using mujoco_detail::id_of;
using mujoco_detail::joint_of;

using Quaternion = Eigen::Quaterniond;
using Matrix3 = Eigen::Matrix3d;
using Vector3 = Eigen::Vector3d;

// MuJoCo stores quaternions (w, x, y, z).
Quaternion quaternion_at(const mjtNum* q) { return Quaternion(q[0], q[1], q[2], q[3]); }
void store(const Quaternion& q, mjtNum* out) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

// R = Rz(z) Ry(y) Rx(x), the model's body orientation.
Matrix3 rotation_zyx(double x, double y, double z) {
  return (Eigen::AngleAxisd(z, Vector3::UnitZ()) * Eigen::AngleAxisd(y, Vector3::UnitY()) *
          Eigen::AngleAxisd(x, Vector3::UnitX()))
      .toRotationMatrix();
}

// E(th): the world angular velocity is E (dth_x, dth_y, dth_z):
// omega = dth_z e_z + dth_y Rz e_y + dth_x Rz Ry e_x.
Matrix3 euler_rate_map(double y, double z) {
  Matrix3 E;
  E.col(0) << std::cos(z) * std::cos(y), std::sin(z) * std::cos(y), -std::sin(y);
  E.col(1) << -std::sin(z), std::cos(z), 0.0;
  E.col(2) << 0.0, 0.0, 1.0;
  return E;
}

}  // namespace

// --- ballbot -----------------------------------------------------------------

MujocoBinding<BallbotRobot>::MujocoBinding(const BallbotRobot& robot, const mjModel* m)
    : ball_radius_(robot.parameters().ball_radius) {
  ball_body_ = id_of(m, mjOBJ_BODY, "body", "ball");
  body_body_ = id_of(m, mjOBJ_BODY, "body", "body");
  const int ball = joint_of(m, "ball", mjJNT_FREE), body = joint_of(m, "body", mjJNT_BALL);
  if (m->jnt_bodyid[ball] != ball_body_ || m->jnt_bodyid[body] != body_body_ || m->body_parentid[body_body_] != ball_body_) {
    throw std::invalid_argument(
        "the MuJoCo model's ballbot must be the free body 'ball' (joint 'ball') carrying the body 'body' on the ball "
        "joint 'body'");
  }
  ball_qpos_ = m->jnt_qposadr[ball];
  ball_dof_ = m->jnt_dofadr[ball];
  body_qpos_ = m->jnt_qposadr[body];
  body_dof_ = m->jnt_dofadr[body];
  const char* names[] = {"motor_1", "motor_2", "motor_3"};
  for (int i = 0; i < 3; ++i) motor_[i] = actuator_of(m, names[i], mjTRN_JOINT, body);
}

void MujocoBinding<BallbotRobot>::set_state(const State& x, const mjModel* /*m*/, mjData* d) const {
  using I = BallbotRobot::Model::Index;
  const double r = ball_radius_;
  mjtNum* ball_q = d->qpos + ball_qpos_;
  mjtNum* ball_v = d->qvel + ball_dof_;
  // The ball: centre and velocity from the ball angles; its height, orientation and spin stay.
  ball_q[0] = r * x[I::phi_y];
  ball_q[1] = -r * x[I::phi_x];
  const Quaternion ball_orientation = quaternion_at(ball_q + 3).normalized();
  const Matrix3 ball_rotation = ball_orientation.toRotationMatrix();
  Vector3 ball_omega = ball_rotation * Vector3(ball_v[3], ball_v[4], ball_v[5]);  // world
  ball_omega.x() = x[I::phi_x_rate];
  ball_omega.y() = x[I::phi_y_rate];
  ball_v[0] = r * x[I::phi_y_rate];
  ball_v[1] = -r * x[I::phi_x_rate];
  const Vector3 ball_omega_local = ball_rotation.transpose() * ball_omega;
  for (int k = 0; k < 3; ++k) ball_v[3 + k] = ball_omega_local[k];
  // The body: the joint's rotation and rate relative to the ball, in body axes.
  const Matrix3 body_rotation = rotation_zyx(x[I::theta_x], x[I::theta_y], x[I::theta_z]);
  store(ball_orientation.conjugate() * Quaternion(body_rotation), d->qpos + body_qpos_);
  const Vector3 body_omega =
      euler_rate_map(x[I::theta_y], x[I::theta_z]) * Vector3(x[I::theta_x_rate], x[I::theta_y_rate], x[I::theta_z_rate]);
  const Vector3 relative = body_rotation.transpose() * (body_omega - ball_omega);
  for (int k = 0; k < 3; ++k) d->qvel[body_dof_ + k] = relative[k];
}

void MujocoBinding<BallbotRobot>::get_state(const mjModel* /*m*/, const mjData* d, State& x) const {
  using I = BallbotRobot::Model::Index;
  const double r = ball_radius_;
  const mjtNum* ball_q = d->qpos + ball_qpos_;
  const mjtNum* ball_v = d->qvel + ball_dof_;
  x[I::phi_y] = ball_q[0] / r;
  x[I::phi_x] = -ball_q[1] / r;
  x[I::phi_y_rate] = ball_v[0] / r;
  x[I::phi_x_rate] = -ball_v[1] / r;
  // From qpos and qvel, not from d's kinematics (xmat), which mj_step leaves at the step's start.
  const Quaternion ball_orientation = quaternion_at(ball_q + 3).normalized();
  const Quaternion body_orientation = ball_orientation * quaternion_at(d->qpos + body_qpos_).normalized();
  const Matrix3 R = body_orientation.toRotationMatrix();
  const double th_y = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  const double th_x = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double th_z = x[I::theta_z] + wrap_angle(yaw - x[I::theta_z]);
  const Vector3 ball_omega = ball_orientation * Vector3(ball_v[3], ball_v[4], ball_v[5]);
  const Vector3 body_omega = ball_omega + R * Vector3(d->qvel[body_dof_], d->qvel[body_dof_ + 1], d->qvel[body_dof_ + 2]);
  const Vector3 rates = euler_rate_map(th_y, th_z).partialPivLu().solve(body_omega);
  x[I::theta_x] = th_x;
  x[I::theta_y] = th_y;
  x[I::theta_z] = th_z;
  x[I::theta_x_rate] = rates[0];
  x[I::theta_y_rate] = rates[1];
  x[I::theta_z_rate] = rates[2];
}

void MujocoBinding<BallbotRobot>::set_input(const Input& u, mjData* d) const {
  for (int i = 0; i < 3; ++i) d->ctrl[motor_[i]] = u[i];
}

void MujocoBinding<BallbotRobot>::set_force(const Eigen::Vector2d& f, const mjModel* /*m*/, mjData* d) const {
  mjtNum* w = d->xfrc_applied + 6 * body_body_;  // force, then torque; at the body's centre of mass
  w[0] = f.x();
  w[1] = f.y();
  w[2] = w[3] = w[4] = w[5] = 0.0;
}

Eigen::Vector3d MujocoBinding<BallbotRobot>::contact_point(const mjData* d) const {
  const mjtNum* ball_q = d->qpos + ball_qpos_;
  return Vector3(ball_q[0], ball_q[1], ball_q[2] - ball_radius_);
}

// --- cart-pole ---------------------------------------------------------------

MujocoBinding<CartPoleRobot>::MujocoBinding(const CartPoleRobot& /*robot*/, const mjModel* m) {
  cart_body_ = id_of(m, mjOBJ_BODY, "body", "cart");
  const int cart = joint_of(m, "cart", mjJNT_SLIDE), pole = joint_of(m, "pole", mjJNT_HINGE);
  cart_qpos_ = m->jnt_qposadr[cart];
  cart_dof_ = m->jnt_dofadr[cart];
  pole_qpos_ = m->jnt_qposadr[pole];
  pole_dof_ = m->jnt_dofadr[pole];
  motor_ = actuator_of(m, "force", mjTRN_JOINT, cart);
}

void MujocoBinding<CartPoleRobot>::set_state(const State& x, const mjModel* /*m*/, mjData* d) const {
  using I = CartPoleRobot::Model::Index;
  d->qpos[cart_qpos_] = x[I::position];
  d->qvel[cart_dof_] = x[I::velocity];
  d->qpos[pole_qpos_] = x[I::angle];
  d->qvel[pole_dof_] = x[I::angle_rate];
}

void MujocoBinding<CartPoleRobot>::get_state(const mjModel* /*m*/, const mjData* d, State& x) const {
  using I = CartPoleRobot::Model::Index;
  x[I::position] = d->qpos[cart_qpos_];
  x[I::velocity] = d->qvel[cart_dof_];
  x[I::angle] = d->qpos[pole_qpos_];  // a hinge's angle does not wrap
  x[I::angle_rate] = d->qvel[pole_dof_];
}

void MujocoBinding<CartPoleRobot>::set_input(const Input& u, mjData* d) const { d->ctrl[motor_] = u[0]; }

void MujocoBinding<CartPoleRobot>::set_force(const Eigen::Vector2d& f, const mjModel* /*m*/, mjData* d) const {
  mjtNum* w = d->xfrc_applied + 6 * cart_body_;
  w[0] = f.x();
  w[1] = w[2] = w[3] = w[4] = w[5] = 0.0;
}

// --- planar quadrotor --------------------------------------------------------

MujocoBinding<QuadrotorRobot>::MujocoBinding(const QuadrotorRobot& /*robot*/, const mjModel* m) {
  body_ = id_of(m, mjOBJ_BODY, "body", "body");
  const int x = joint_of(m, "x", mjJNT_SLIDE), z = joint_of(m, "z", mjJNT_SLIDE), pitch = joint_of(m, "pitch", mjJNT_HINGE);
  x_qpos_ = m->jnt_qposadr[x];
  x_dof_ = m->jnt_dofadr[x];
  z_qpos_ = m->jnt_qposadr[z];
  z_dof_ = m->jnt_dofadr[z];
  pitch_qpos_ = m->jnt_qposadr[pitch];
  pitch_dof_ = m->jnt_dofadr[pitch];
  thrust_[0] = actuator_of(m, "thrust_1", mjTRN_SITE, id_of(m, mjOBJ_SITE, "site", "rotor_1"));
  thrust_[1] = actuator_of(m, "thrust_2", mjTRN_SITE, id_of(m, mjOBJ_SITE, "site", "rotor_2"));
}

void MujocoBinding<QuadrotorRobot>::set_state(const State& s, const mjModel* /*m*/, mjData* d) const {
  using I = QuadrotorRobot::Model::Index;
  d->qpos[x_qpos_] = s[I::x];
  d->qpos[z_qpos_] = s[I::z];
  d->qpos[pitch_qpos_] = s[I::pitch];
  d->qvel[x_dof_] = s[I::x_rate];
  d->qvel[z_dof_] = s[I::z_rate];
  d->qvel[pitch_dof_] = s[I::pitch_rate];
}

void MujocoBinding<QuadrotorRobot>::get_state(const mjModel* /*m*/, const mjData* d, State& s) const {
  using I = QuadrotorRobot::Model::Index;
  s[I::x] = d->qpos[x_qpos_];
  s[I::z] = d->qpos[z_qpos_];
  s[I::pitch] = d->qpos[pitch_qpos_];
  s[I::x_rate] = d->qvel[x_dof_];
  s[I::z_rate] = d->qvel[z_dof_];
  s[I::pitch_rate] = d->qvel[pitch_dof_];
}

void MujocoBinding<QuadrotorRobot>::set_input(const Input& u, mjData* d) const {
  d->ctrl[thrust_[0]] = u[0];
  d->ctrl[thrust_[1]] = u[1];
}

void MujocoBinding<QuadrotorRobot>::set_force(const Eigen::Vector2d& f, const mjModel* /*m*/, mjData* d) const {
  mjtNum* w = d->xfrc_applied + 6 * body_;
  w[0] = f.x();
  w[2] = f.y();  // the push's second number is F_z
  w[1] = w[3] = w[4] = w[5] = 0.0;
}

}  // namespace amc::robots
