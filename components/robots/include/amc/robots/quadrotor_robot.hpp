#pragma once

// The planar quadrotor as a robot (robot.hpp): the task space is the x-z
// plane (horizontal position, height), the goal is hovering level and at
// rest at a point, held by the hover thrust m g / 2 on each rotor; the
// dynamics do not depend on x or z.
//
// "Fallen" is only what the Robot concept can say: the pitch beyond
// fall_tilt_rad, or on the ground (z <= 0): fallen().

#include <cmath>
#include <stdexcept>
#include <string_view>

#include "amc/model/quadrotor.hpp"
#include "amc/robots/robot.hpp"
#include "amc/robots/scene.hpp"

namespace amc::robots {

class QuadrotorRobot {
 public:
  using Model = model::QuadrotorModel;
  using Parameters = model::QuadrotorParameters;
  using State = Model::State;
  using Input = Model::Input;
  using I = Model::Index;

  static constexpr std::string_view kind = "quadrotor";
  static constexpr int task_dim = 2;
  static constexpr std::string_view task_axes[] = {"x", "z"};  // horizontal position, height (up)
  static constexpr std::string_view state_names[] = {"x", "z", "pitch", "x_rate", "z_rate", "pitch_rate"};
  static constexpr std::string_view input_names[] = {"thrust_1", "thrust_2"};
  static constexpr std::string_view state_units[] = {"m", "m", "rad", "m/s", "m/s", "rad/s"};
  static constexpr std::string_view input_units[] = {"N", "N"};
  static constexpr std::string_view tilt_name = "pitch";
  // 1 rad (57 deg) of pitch: the vertical thrust is down to cos(1) = 54 % of
  // the total, and at the 5 N limit little is left to right it and hold height.
  static constexpr double fall_tilt_rad = 1.0;

  QuadrotorRobot() : QuadrotorRobot(Parameters{}) {}
  explicit QuadrotorRobot(const Parameters& parameters) : model_(parameters) {}

  // The keys of its robot file's [quadrotor] table (the registry's reader).
  static Parameters read_parameters(config::TableReader& table) { return model::read_quadrotor_parameters(table); }

  const Model& model() const { return model_; }
  const Parameters& parameters() const { return model_.parameters(); }

  // Hovering level at (x, z), at rest.
  State goal_state(const TaskPoint& p) const {
    State g = State::Zero();
    g[I::x] = p[0];
    g[I::z] = p[1];
    return g;
  }
  // Each rotor carries half the weight.
  Input equilibrium_input() const { return Input::Constant(model_.hover_thrust()); }
  TaskPoint task_position(const State& x) const {
    TaskPoint p(2);
    p << x[I::x], x[I::z];
    return p;
  }
  // |th| wrapped: 0 level, pi upside down.
  double tilt(const State& x) const { return std::abs(wrap_angle(x[I::pitch])); }
  // Pitched beyond fall_tilt_rad, or on the ground (NaN: fallen).
  bool fallen(const State& x) const { return !(tilt(x) <= fall_tilt_rad) || !(x[I::z] > 0.0); }
  // The frame a flat box across both rotors, each rotor a disc at its end.
  SceneShapes shapes(const State& x) const {
    const double l = parameters().arm_length;
    const Eigen::Vector3d centre(x[I::x], 0.0, x[I::z]);
    const Eigen::Quaterniond r = planar_rotation(x[I::pitch]);
    SceneShapes out(3);
    out[0].kind = SceneShape::Kind::cube;
    out[0].name = "frame";
    out[0].position = centre;
    out[0].orientation = r;
    out[0].size = Eigen::Vector3d(2.0 * l, 0.06, 0.03);
    out[0].rgba = {0.3, 0.3, 0.35, 1.0};
    for (int i = 1; i <= 2; ++i) {
      out[i].kind = SceneShape::Kind::cylinder;
      out[i].name = i == 1 ? "rotor_1" : "rotor_2";
      out[i].position = centre + r * Eigen::Vector3d(i == 1 ? l : -l, 0.0, 0.025);
      out[i].orientation = r;
      out[i].size = Eigen::Vector3d(0.12, 0.12, 0.01);
      out[i].rgba = {0.85, 0.35, 0.15, 0.8};
    }
    return out;
  }
  // (x, z) in the x-z plane.
  Eigen::Vector3d world_point(const TaskPoint& p) const { return Eigen::Vector3d(p[0], 0.0, p[1]); }
  PositionCoordinates position() const { return {2, {I::x, I::z, -1}, {1.0, 1.0, 1.0}}; }
  Input input_lower() const { return Input::Zero(); }  // rotors push, never pull
  Input input_upper() const { return Input::Constant(parameters().max_thrust); }

  // velocity: the horizontal velocity changes by x m/s and the pitch rate by y rad/s.
  // place: hovering level at (x, z = y), at rest.
  void push(PushKind kind, double x, double y, State& state) const {
    if (!std::isfinite(x) || !std::isfinite(y)) throw std::invalid_argument("push: x and y must be finite");
    if (kind == PushKind::velocity) {
      state[I::x_rate] += x;
      state[I::pitch_rate] += y;
    } else if (kind == PushKind::place) {
      TaskPoint p(2);
      p << x, y;
      state = goal_state(p);
    } else {
      throw std::invalid_argument("push: a force push acts through dynamics_with_force");
    }
  }
  // A world force (f.x(), f.y()) = (F_x, F_z) N on the centre of mass: F / m adds to (ddx, ddz).
  void dynamics_with_force(const State& x, const Input& u, const Eigen::Vector2d& f, State& xdot) const {
    model_.dynamics(x, u, xdot);
    xdot[I::x_rate] += f.x() / parameters().mass;
    xdot[I::z_rate] += f.y() / parameters().mass;
  }

 private:
  Model model_;
};

static_assert(Robot<QuadrotorRobot>);

}  // namespace amc::robots
