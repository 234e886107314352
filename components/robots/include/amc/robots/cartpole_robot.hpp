#pragma once

// The cart-pole as a robot (robot.hpp): the task space is the rail, the goal
// is the pole upright (th = pi) and at rest over the cart at a position, and
// the dynamics do not depend on the cart's position. It starts hanging down
// (th = 0): swinging it up is the MPC's job.

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string_view>

#include "amc/model/cartpole.hpp"
#include "amc/model/robot_file.hpp"
#include "amc/robots/robot.hpp"
#include "amc/robots/scene.hpp"

namespace amc::robots {

class CartPoleRobot {
 public:
  using Model = model::CartPoleModel;
  using Parameters = model::CartPoleParameters;
  using State = Model::State;
  using Input = Model::Input;
  using I = Model::Index;

  static constexpr std::string_view kind = "cartpole";
  static constexpr int task_dim = 1;
  static constexpr std::string_view task_axes[] = {"x"};  // the cart on its rail
  static constexpr std::string_view state_names[] = {"cart_x", "cart_x_rate", "pole_angle", "pole_angle_rate"};
  static constexpr std::string_view input_names[] = {"force"};
  static constexpr std::string_view state_units[] = {"m", "m/s", "rad", "rad/s"};
  static constexpr std::string_view input_units[] = {"N"};  // on the cart
  static constexpr std::string_view tilt_name = "pole angle from upright";
  // Once up, a pole beyond 0.6 rad from upright has fallen (the task's bound).
  static constexpr double fall_tilt_rad = 0.6;

  CartPoleRobot() : CartPoleRobot(Parameters{}) {}
  explicit CartPoleRobot(const Parameters& parameters) : model_(parameters) {}

  // The keys of its robot file's [cartpole] table (the registry's reader).
  static Parameters read_parameters(config::TableReader& table) { return model::read_cartpole_parameters(table); }

  const Model& model() const { return model_; }
  const Parameters& parameters() const { return model_.parameters(); }

  // Cart at p, pole upright, at rest.
  State goal_state(const TaskPoint& p) const { return State(p[0], 0.0, std::numbers::pi, 0.0); }
  Input equilibrium_input() const { return Input::Zero(); }
  TaskPoint task_position(const State& x) const {
    TaskPoint p(1);
    p << x[I::position];
    return p;
  }
  // |th - pi| wrapped: 0 upright, pi hanging down.
  double tilt(const State& x) const { return std::abs(wrap_angle(x[I::angle] - std::numbers::pi)); }
  bool fallen(const State& x) const { return !(tilt(x) <= fall_tilt_rad); }  // NaN: fallen
  // The cart on a rail along world x, high enough (l + 0.1 m) for the pole to
  // hang; the pole a thin cylinder from the pivot at the cart's centre.
  SceneShapes shapes(const State& x) const {
    const double l = parameters().pole_length;
    const Eigen::Vector3d pivot(x[I::position], 0.0, l + 0.1);
    const Eigen::Quaterniond pole = planar_rotation(x[I::angle] + std::numbers::pi);  // local z: pivot to tip
    SceneShapes out(2);
    out[0].kind = SceneShape::Kind::cube;
    out[0].name = "cart";
    out[0].position = pivot;
    out[0].size = Eigen::Vector3d(0.3, 0.2, 0.12);
    out[0].rgba = {0.3, 0.3, 0.35, 1.0};
    out[1].kind = SceneShape::Kind::cylinder;
    out[1].name = "pole";
    out[1].position = pivot + pole * Eigen::Vector3d(0.0, 0.0, 0.5 * l);
    out[1].orientation = pole;
    out[1].size = Eigen::Vector3d(0.03, 0.03, l);
    out[1].rgba = {0.85, 0.35, 0.15, 1.0};
    return out;
  }
  // A point of the floor below the rail.
  Eigen::Vector3d world_point(const TaskPoint& p) const { return Eigen::Vector3d(p[0], 0.0, 0.0); }
  PositionCoordinates position() const { return {1, {I::position, -1, -1}, {1.0, 1.0, 1.0}}; }
  Input input_lower() const { return Input::Constant(-parameters().max_force); }
  Input input_upper() const { return Input::Constant(parameters().max_force); }

  // velocity: the cart's velocity changes by x m/s and the pole's rate by y rad/s.
  // place: the cart at x m, the pole upright, at rest.
  void push(PushKind kind, double x, double y, State& state) const {
    if (!std::isfinite(x) || !std::isfinite(y)) throw std::invalid_argument("push: x and y must be finite");
    if (kind == PushKind::velocity) {
      state[I::velocity] += x;
      state[I::angle_rate] += y;
    } else if (kind == PushKind::place) {
      TaskPoint p(1);
      p << x;
      state = goal_state(p);
    } else {
      throw std::invalid_argument("push: a force push acts through dynamics_with_force");
    }
  }
  // A horizontal force of f.x() N on the cart (f.y() is not used): it adds to the input.
  void dynamics_with_force(const State& x, const Input& u, const Eigen::Vector2d& f, State& xdot) const {
    model_.dynamics(x, u + Input::Constant(f.x()), xdot);
  }

 private:
  Model model_;
};

static_assert(Robot<CartPoleRobot>);

}  // namespace amc::robots
