#pragma once

// How a robot's state, inputs and force pushes sit in a MuJoCo model of it
// (the MJCF file its robot file names in [mujoco]): the robot side of the
// MuJoCo plant (components/sim/.../mujoco_plant.hpp). One specialization of
// MujocoBinding per robot that has an MJCF model; a robot without one simply
// has none (HasMujocoBinding is false).
//
// A binding finds its bodies, joints and actuators by name when made and
// refuses a model that lacks one or has it of another kind, so a wrong MJCF
// file is refused at start with what is missing. Its methods do not
// allocate:
//   set_state(x, m, d)   MuJoCo's qpos, qvel for the robot's state x (what x
//                        does not hold -- the ballbot's ball orientation,
//                        spin and height -- stays as it is in d)
//   get_state(m, d, x)   x from qpos, qvel; x holds the previous state on entry
//                        (angles that wrap are unwrapped from it)
//   set_input(u, d)      the actuators' controls for the input u
//   set_force(f, m, d)   the robot's force push f (its dynamics_with_force) as
//                        an applied force (xfrc_applied)

#include <stdexcept>
#include <string>

#include <Eigen/Core>
#include <mujoco/mujoco.h>

#include "amc/robots/ballbot_robot.hpp"
#include "amc/robots/cartpole_robot.hpp"
#include "amc/robots/quadrotor_robot.hpp"

namespace amc::robots {

template <class R>
class MujocoBinding;

template <class R>
concept HasMujocoBinding = requires(const R& robot, const mjModel* m) { MujocoBinding<R>(robot, m); };

namespace mujoco_detail {
// The id of the named object of type `type` ("body", "joint", ... in `what`);
// throws std::invalid_argument "the MuJoCo model has no joint 'ball'" when absent.
int id_of(const mjModel* m, mjtObj type, const char* what, const char* name);
// The joint's id, checked to be of type `type` (mjJNT_FREE, ...).
int joint_of(const mjModel* m, const char* name, mjtJoint type);
// The actuator's id, checked to drive joint (or site) `target` of type `target_type`.
int actuator_of(const mjModel* m, const char* name, mjtTrn target_type, int target);
}  // namespace mujoco_detail

// The ballbot: the ball a free body ("ball", free joint "ball"), the upper
// body on a ball joint at its centre ("body", joint "body"), motors
// "motor_1".."motor_3" on that joint (rezero.xml says how their gears follow
// from the omniwheels).
//   body angles:  the body's world orientation R = Rz(th_z) Ry(th_y) Rx(th_x)
//                 (the ball's orientation times the joint's); th_z unwrapped
//   body rates:   from its world angular velocity, omega = E(th) dth
//   ball angles:  the ball centre's travel over r_k, as rolling without slip
//                 makes them: (X, Y) = r_k (phi_y, -phi_x); their rates from
//                 its velocity. Slip therefore shows as the ball turning
//                 other than it travels, not as a state that drifts off
//                 where the robot is.
//   force push:   a world force (F_x, F_y, 0) at the body's centre of mass.
template <>
class MujocoBinding<BallbotRobot> {
 public:
  using State = BallbotRobot::State;
  using Input = BallbotRobot::Input;

  MujocoBinding(const BallbotRobot& robot, const mjModel* m);

  void set_state(const State& x, const mjModel* m, mjData* d) const;
  void get_state(const mjModel* m, const mjData* d, State& x) const;
  void set_input(const Input& u, mjData* d) const;
  void set_force(const Eigen::Vector2d& f, const mjModel* m, mjData* d) const;

  // The ball's contact point (bottom, world) and its body id: for the consistency test's constraint.
  Eigen::Vector3d contact_point(const mjData* d) const;
  int ball_body() const { return ball_body_; }

 private:
  double ball_radius_;
  int ball_body_, body_body_;
  int ball_qpos_, ball_dof_, body_qpos_, body_dof_;
  int motor_[3];
};

// The cart-pole: the cart on slide joint "cart" (along world x), the pole on
// hinge "pole" (th = 0 hanging, counter-clockwise seen from -y), motor
// "force" on the cart's joint. A force push (F_x) acts on the cart, as the
// model's: it adds to the input.
template <>
class MujocoBinding<CartPoleRobot> {
 public:
  using State = CartPoleRobot::State;
  using Input = CartPoleRobot::Input;

  MujocoBinding(const CartPoleRobot& robot, const mjModel* m);

  void set_state(const State& x, const mjModel* m, mjData* d) const;
  void get_state(const mjModel* m, const mjData* d, State& x) const;
  void set_input(const Input& u, mjData* d) const;
  void set_force(const Eigen::Vector2d& f, const mjModel* m, mjData* d) const;

 private:
  int cart_body_, cart_qpos_, cart_dof_, pole_qpos_, pole_dof_;
  int motor_;
};

// The planar quadrotor: one body "body" on slide joints "x", "z" and hinge
// "pitch" (axis -y), thrusters "thrust_1", "thrust_2" on sites at +-l along
// the body x axis. A force push (F_x, F_z) acts at the centre of mass.
template <>
class MujocoBinding<QuadrotorRobot> {
 public:
  using State = QuadrotorRobot::State;
  using Input = QuadrotorRobot::Input;

  MujocoBinding(const QuadrotorRobot& robot, const mjModel* m);

  void set_state(const State& x, const mjModel* m, mjData* d) const;
  void get_state(const mjModel* m, const mjData* d, State& x) const;
  void set_input(const Input& u, mjData* d) const;
  void set_force(const Eigen::Vector2d& f, const mjModel* m, mjData* d) const;

 private:
  int body_, x_qpos_, x_dof_, z_qpos_, z_dof_, pitch_qpos_, pitch_dof_;
  int thrust_[2];
};

}  // namespace amc::robots
