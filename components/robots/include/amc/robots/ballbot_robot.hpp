#pragma once

// The ballbot Rezero as a robot (robot.hpp): the task space is the plane of
// the ball's contact point, the goal is the robot upright and at rest with
// its ball there, and the dynamics do not depend on the ball angles
// (phi_x, phi_y), which hold the position.

#include <string_view>

#include "amc/model/ballbot.hpp"
#include "amc/model/robot_file.hpp"
#include "amc/robots/robot.hpp"

namespace amc::robots {

class BallbotRobot {
 public:
  using Model = model::BallbotModel;
  using Parameters = model::BallbotParameters;
  using State = Model::State;
  using Input = Model::Input;

  static constexpr std::string_view kind = "ballbot";
  static constexpr int task_dim = 2;
  static constexpr std::string_view task_axes[] = {"x", "y"};  // the ball's contact point in the world plane
  static constexpr std::string_view state_names[] = {"theta_x", "theta_x_rate", "theta_y", "theta_y_rate",
                                                     "theta_z", "theta_z_rate", "phi_x",   "phi_x_rate",
                                                     "phi_y",   "phi_y_rate"};
  static constexpr std::string_view input_names[] = {"tau_1", "tau_2", "tau_3"};
  static constexpr std::string_view state_units[] = {"rad", "rad/s", "rad", "rad/s", "rad",
                                                     "rad/s", "rad", "rad/s", "rad", "rad/s"};
  static constexpr std::string_view input_units[] = {"N m", "N m", "N m"};  // motor torques
  static constexpr std::string_view tilt_name = "tilt of the body from upright";
  // Beyond 0.8 rad (46 deg) no motor torque brings Rezero's body back.
  static constexpr double fall_tilt_rad = 0.8;

  BallbotRobot() : BallbotRobot(Parameters{}) {}
  explicit BallbotRobot(const Parameters& parameters) : model_(parameters) {}

  // The keys of its robot file's [ballbot] table (the registry's reader).
  static Parameters read_parameters(config::TableReader& table) { return model::read_ballbot_parameters(table); }

  const Model& model() const { return model_; }
  const Parameters& parameters() const { return model_.parameters(); }

  // Upright, at rest, ball centre at p = (X, Y).
  State goal_state(const TaskPoint& p) const {
    State x = State::Zero();
    model_.set_ball_position(x, Eigen::Vector2d(p[0], p[1]));
    return x;
  }
  Input equilibrium_input() const { return Input::Zero(); }
  TaskPoint task_position(const State& x) const {
    const Eigen::Vector2d b = model_.ball_position(x);
    TaskPoint p(2);
    p << b.x(), b.y();
    return p;
  }
  double tilt(const State& x) const { return Model::tilt(x); }
  bool fallen(const State& x) const { return !(tilt(x) <= fall_tilt_rad); }  // NaN: fallen
  // Ball position (r phi_y, -r phi_x).
  PositionCoordinates position() const {
    const double r = parameters().ball_radius;
    return {2, {Model::Index::phi_y, Model::Index::phi_x, -1}, {r, -r, 1.0}};
  }
  Input input_lower() const { return Input::Constant(-parameters().max_motor_torque); }
  Input input_upper() const { return Input::Constant(parameters().max_motor_torque); }

  // velocity: the body's world angular velocity changes by (x, y, 0) rad/s
  //   (euler_rate_change_for_world_rate); angles and ball rates are unchanged.
  // place: the ball moves to (x, y) m, the robot upright and at rest there, its yaw kept.
  // Throws std::domain_error for a velocity push at gimbal lock.
  void push(PushKind kind, double x, double y, State& state) const;
  // A horizontal world force (x, y) N on the body's centre of mass.
  void dynamics_with_force(const State& x, const Input& u, const Eigen::Vector2d& f, State& xdot) const {
    model_.dynamics_with_body_force(x, u, f, xdot);
  }

 private:
  Model model_;
};

// The change of the Z-Y-X Euler rates (th_x, th_y, th_z) that changes the
// body's world-frame angular velocity by (dw_x, dw_y, 0) at the attitude of x.
// With R = Rz Ry Rx the world angular velocity is
//   w = W(th) dth,  W = [Rz Ry e_x | Rz e_y | e_z] = [[cz cy, -sz, 0], [sz cy, cz, 0], [-sy, 0, 1]],
// so the inverse for a horizontal change is
//   dth_x = (cz dw_x + sz dw_y) / cy,  dth_y = -sz dw_x + cz dw_y,  dth_z = sy dth_x
// (the yaw rate takes up sy dth_x so that the world z component stays as it
// was). Throws std::domain_error at cy ~ 0 (th_y = +-90 deg, gimbal lock).
Eigen::Vector3d euler_rate_change_for_world_rate(const model::BallbotModel::State& x, const Eigen::Vector2d& dw_world);

static_assert(Robot<BallbotRobot>);

}  // namespace amc::robots
