#pragma once

// The ballbot Rezero as a robot (robot.hpp): the task space is the plane of
// the ball's contact point, the goal is the robot balanced and at rest with
// its ball there, and the dynamics do not depend on the ball angles
// (phi_x, phi_y), which hold the position.
//
// Balanced means the body CoM straight above the ball centre: upright for
// the CoM on the body axis, and for a CoM offset (o_x, o_y) in the body's
// x-y plane (BallbotParameters::body_com_offset_x/y) the lean
// model::BallbotModel::equilibrium_lean(), in closed form
//   th_x = atan2(o_y, l),  th_y = -atan2(o_x, sqrt(o_y^2 + l^2))
// (the horizontal part of R (o_x, o_y, l) vanishes; yaw only turns it), at
// which f(x, 0) = 0 for any yaw and ball position. The goal state, the
// equilibrium the LQR and the initial policy linearize about, is that lean:
// a description made with an offset (an estimated one) gives the MPC and the
// LQR an equilibrium to work about.

#include <array>
#include <string_view>

#include "amc/model/ballbot.hpp"
#include "amc/model/robot_file.hpp"
#include "amc/robots/robot.hpp"
#include "amc/robots/scene.hpp"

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

  // Estimation (EstimableRobot): the body CoM offset and the body mass, what
  // a real Rezero has other than its robot file says (a CoM never on the
  // axis, a payload). Its other parameters are measured once and stay.
  static constexpr std::array<std::string_view, 3> estimated_parameter_names = {
      "body_com_offset_x", "body_com_offset_y", "body_mass"};
  static constexpr std::array<std::string_view, 3> estimated_parameter_units = {"m", "m", "kg"};
  // The five rates: the parameters show in the accelerations; one step moves
  // the angles by dt^2/2 times them, which the rates already say.
  static constexpr std::array<double, 10> estimation_state_weights = {0, 1, 0, 1, 0, 1, 0, 1, 0, 1};
  // Offsets beyond 3 cm lean Rezero by more than 0.15 rad at rest: a
  // mounting error that large is seen, not estimated. The body mass within
  // half and twice the robot file's (a payload, not a different robot).
  static constexpr double kMaxEstimatedComOffset_m = 0.03;
  static constexpr double kBodyMassLowerFactor = 0.5, kBodyMassUpperFactor = 2.0;

  BallbotRobot() : BallbotRobot(Parameters{}) {}
  explicit BallbotRobot(const Parameters& parameters) : model_(parameters), nominal_body_mass_(parameters.body_mass) {}

  // The keys of its robot file's [ballbot] table (the registry's reader).
  static Parameters read_parameters(config::TableReader& table) { return model::read_ballbot_parameters(table); }

  const Model& model() const { return model_; }
  const Parameters& parameters() const { return model_.parameters(); }

  // Balanced (the equilibrium lean, upright for a zero offset), at rest, yaw 0,
  // ball centre at p = (X, Y).
  State goal_state(const TaskPoint& p) const {
    State x = State::Zero();
    set_lean(x);
    model_.set_ball_position(x, Eigen::Vector2d(p[0], p[1]));
    return x;
  }
  // Zero at every balanced posture: gravity has no moment there.
  Input equilibrium_input() const { return Input::Zero(); }
  TaskPoint task_position(const State& x) const {
    const Eigen::Vector2d b = model_.ball_position(x);
    TaskPoint p(2);
    p << b.x(), b.y();
    return p;
  }
  double tilt(const State& x) const { return Model::tilt(x); }
  // The ball on the floor at its position; the body a cylinder of length 2 l
  // from the ball centre along its axis (its centre the CoM at l, as a
  // uniform body's), oriented R = Rz(th_z) Ry(th_y) Rx(th_x).
  SceneShapes shapes(const State& x) const {
    const Parameters& p = parameters();
    const Eigen::Vector2d b = model_.ball_position(x);
    const Eigen::Vector3d centre(b.x(), b.y(), p.ball_radius);
    const Eigen::Quaterniond r = Eigen::AngleAxisd(x(Model::Index::theta_z), Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(x(Model::Index::theta_y), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(x(Model::Index::theta_x), Eigen::Vector3d::UnitX());
    SceneShapes out(2);
    out[0].kind = SceneShape::Kind::sphere;
    out[0].name = "ball";
    out[0].position = centre;
    out[0].size = Eigen::Vector3d::Constant(2.0 * p.ball_radius);
    out[0].rgba = {0.85, 0.35, 0.15, 1.0};
    out[1].kind = SceneShape::Kind::cylinder;
    out[1].name = "body";
    out[1].position = centre + r * Eigen::Vector3d(0.0, 0.0, p.body_com_height);
    out[1].orientation = r;
    out[1].size = Eigen::Vector3d(3.0 * p.ball_radius, 3.0 * p.ball_radius, 2.0 * p.body_com_height);
    out[1].rgba = {0.25, 0.45, 0.8, 0.9};
    return out;
  }
  // A point of the floor.
  Eigen::Vector3d world_point(const TaskPoint& p) const { return Eigen::Vector3d(p[0], p[1], 0.0); }
  bool fallen(const State& x) const { return !(tilt(x) <= fall_tilt_rad); }  // NaN: fallen
  // Ball position (r phi_y, -r phi_x).
  PositionCoordinates position() const {
    const double r = parameters().ball_radius;
    return {2, {Model::Index::phi_y, Model::Index::phi_x, -1}, {r, -r, 1.0}};
  }
  Input input_lower() const { return Input::Constant(-parameters().max_motor_torque); }
  Input input_upper() const { return Input::Constant(parameters().max_motor_torque); }

  std::array<double, 3> estimated_parameters() const {
    const Parameters& p = parameters();
    return {p.body_com_offset_x, p.body_com_offset_y, p.body_mass};
  }
  // Around the robot file's values: the body mass bounds are factors of the
  // mass this description was made with, kept by with_estimated_parameters.
  std::array<double, 3> estimated_parameter_lower() const {
    return {-kMaxEstimatedComOffset_m, -kMaxEstimatedComOffset_m, kBodyMassLowerFactor * nominal_body_mass_};
  }
  std::array<double, 3> estimated_parameter_upper() const {
    return {kMaxEstimatedComOffset_m, kMaxEstimatedComOffset_m, kBodyMassUpperFactor * nominal_body_mass_};
  }
  // The same robot with (o_x, o_y, m_a), its model (and so its goal lean) rebuilt.
  BallbotRobot with_estimated_parameters(const std::array<double, 3>& values) const {
    Parameters p = parameters();
    p.body_com_offset_x = values[0];
    p.body_com_offset_y = values[1];
    p.body_mass = values[2];
    BallbotRobot r = *this;
    r.model_ = Model(p);
    return r;
  }

  // velocity: the body's world angular velocity changes by (x, y, 0) rad/s
  //   (euler_rate_change_for_world_rate); angles and ball rates are unchanged.
  // place: the ball moves to (x, y) m, the robot balanced (as goal_state) and at rest there, its yaw kept.
  // Throws std::domain_error for a velocity push at gimbal lock.
  void push(PushKind kind, double x, double y, State& state) const;
  // A horizontal world force (x, y) N on the body's centre of mass.
  void dynamics_with_force(const State& x, const Input& u, const Eigen::Vector2d& f, State& xdot) const {
    model_.dynamics_with_body_force(x, u, f, xdot);
  }

 private:
  // th_x, th_y of x to the equilibrium lean (exactly 0 without an offset).
  void set_lean(State& x) const {
    const Eigen::Vector2d lean = model_.equilibrium_lean();
    x(Model::Index::theta_x) = lean.x();
    x(Model::Index::theta_y) = lean.y();
  }

  Model model_;
  double nominal_body_mass_;  // of the robot file: the centre of the body mass bounds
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
static_assert(EstimableRobot<BallbotRobot>);

}  // namespace amc::robots
