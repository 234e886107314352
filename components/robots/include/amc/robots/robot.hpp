#pragma once

// A robot description: everything the framework needs to know about a robot
// beyond its dynamics, so that the sim, the RT loop, the MPC, the supervisor,
// the monitor and the experiments never name a particular robot.
//
// A description is a small value type around its model (Crocoddyl-style:
// stateless, its parameters by value). The hot paths (sim, RT loop, MPC) use
// it through the static `Robot` concept with fixed-size Eigen types; the
// components that are not hot (supervisor, monitor, amc-ctl) through the
// type-erased `RobotDescription` of registry.hpp.
//
// The task space is where users speak: a goal is a TaskPoint (ballbot: the
// ball's world (X, Y); cart-pole: the cart's position; planar quadrotor:
// (x, z)). The state coordinates that hold the task position must be ones
// the dynamics do not depend on (the robot is translation invariant there):
// then one LQR gain serves every goal, and moving the goal re-targets the
// LQR and the MPC's initial policy without a new Riccati solve.

#include <array>
#include <cmath>
#include <concepts>
#include <numbers>
#include <string>
#include <string_view>
#include <type_traits>

#include <Eigen/Core>

#include "amc/model/model.hpp"
#include "amc/robots/scene.hpp"

namespace amc::robots {

inline constexpr int kMaxTaskDim = 3;

// A task-space point with at most kMaxTaskDim coordinates, on the stack.
using TaskPoint = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxTaskDim, 1>;

// Where the task position sits in the state: coordinate index[k] times
// metres_per_unit[k] is task coordinate k (the ballbot's ball angles times
// the ball radius, with a sign).
struct PositionCoordinates {
  int count = 0;
  std::array<int, kMaxTaskDim> index{-1, -1, -1};
  std::array<double, kMaxTaskDim> metres_per_unit{1.0, 1.0, 1.0};
};

// How a scenario's push acts on this robot; x, y are the push's two numbers.
enum class PushKind {
  velocity,  // an instantaneous change of the robot's rates (what "body_rate" means for it)
  force,     // a force on the robot over a duration (what it acts on is the robot's)
  place,     // carried to task point (x[, y]) and set down at rest in its goal posture
};

// An angle wrapped into (-pi, pi].
inline double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

// What every robot description provides (see README "Adding a robot"):
//   Model, Parameters         the DynamicsModel and its parameter struct
//   kind                      the table of its robot file ("ballbot"), also its name in the registry
//   task_dim, task_axes       the task space's dimension and the names of its axes ("x", "y")
//   state_names, input_names  for CSV columns and JSON (one per coordinate)
//   state_units, input_units  the SI unit of each coordinate ("rad", "m/s", "N m"), for reports
//   tilt_name                 what the "tilt" figure is on this robot ("tilt", "pole angle from upright")
//   model()                   the model
//   goal_state(p)             the state the goal p means (at rest, balanced): the terminal cost's
//                             x_d, the LQR fallback's and the initial policy's linearization point
//   equilibrium_input()       the input that holds goal_state (zero for the balancing robots)
//   task_position(x)          where the robot is in the task space
//   tilt(x)                   angle from upright (rad, >= 0): max tilt, the status lines
//   fall_tilt_rad             up is a tilt below half of it (a robot that starts down has not fallen)
//   fallen(x)                 beyond recovery (its tilt beyond fall_tilt_rad, the ground hit, ...):
//                             a fall once the robot has been up
//   shapes(x), world_point(p) how it looks at x in a 3D viewer, and where task point p is in its
//                             world (scene.hpp)
//   position()                the task position's state coordinates (for the LQR's clipped position error)
//   input_lower(), input_upper()  the actuators' limits
//   push(kind, x, y, state)   a velocity push or a placement applied to a state
//   dynamics_with_force(x, u, f, xdot)  f(x, u) under a force push (f: the push's two numbers)
template <class R>
concept Robot =
    model::DynamicsModel<typename R::Model> &&
    requires(const R& r, const typename R::Model::State& x, typename R::Model::State& x_mut,
             const typename R::Model::Input& u, typename R::Model::State& xdot, const TaskPoint& p,
             const Eigen::Vector2d& f) {
      typename R::Parameters;
      { R::kind } -> std::convertible_to<std::string_view>;
      { R::task_dim } -> std::convertible_to<int>;
      { R::fall_tilt_rad } -> std::convertible_to<double>;
      { R::tilt_name } -> std::convertible_to<std::string_view>;
      { R::task_axes[0] } -> std::convertible_to<std::string_view>;
      { R::state_names[0] } -> std::convertible_to<std::string_view>;
      { R::input_names[0] } -> std::convertible_to<std::string_view>;
      { R::state_units[0] } -> std::convertible_to<std::string_view>;
      { R::input_units[0] } -> std::convertible_to<std::string_view>;
      { r.model() } -> std::same_as<const typename R::Model&>;
      { r.parameters() } -> std::same_as<const typename R::Parameters&>;
      { r.goal_state(p) } -> std::same_as<typename R::Model::State>;
      { r.equilibrium_input() } -> std::same_as<typename R::Model::Input>;
      { r.task_position(x) } -> std::same_as<TaskPoint>;
      { r.tilt(x) } -> std::convertible_to<double>;
      { r.fallen(x) } -> std::same_as<bool>;
      { r.shapes(x) } -> std::same_as<SceneShapes>;
      { r.world_point(p) } -> std::same_as<Eigen::Vector3d>;
      { r.position() } -> std::same_as<PositionCoordinates>;
      { r.input_lower() } -> std::same_as<typename R::Model::Input>;
      { r.input_upper() } -> std::same_as<typename R::Model::Input>;
      r.push(PushKind::velocity, 0.0, 0.0, x_mut);
      r.dynamics_with_force(x, u, f, xdot);
    } &&
    (R::task_dim >= 1 && R::task_dim <= kMaxTaskDim) &&
    (std::size(R::state_names) == static_cast<std::size_t>(R::Model::nx)) &&
    (std::size(R::input_names) == static_cast<std::size_t>(R::Model::nu)) &&
    (std::size(R::state_units) == static_cast<std::size_t>(R::Model::nx)) &&
    (std::size(R::input_units) == static_cast<std::size_t>(R::Model::nu)) &&
    (std::size(R::task_axes) == static_cast<std::size_t>(R::task_dim));

namespace detail {
template <class T>
struct ParameterNames : std::false_type {};
template <std::size_t K>
struct ParameterNames<std::array<std::string_view, K>> : std::true_type {
  static constexpr std::size_t count = K;
};
template <class R>
concept HasParameterNames =
    requires { R::estimated_parameter_names; } &&
    ParameterNames<std::remove_cv_t<decltype(R::estimated_parameter_names)>>::value;
}  // namespace detail

// The number K of a robot's estimated parameters (EstimableRobot).
template <detail::HasParameterNames R>
inline constexpr std::size_t estimated_parameter_count =
    detail::ParameterNames<std::remove_cv_t<decltype(R::estimated_parameter_names)>>::count;

// A robot whose model has parameters that a running system can estimate from
// its measured states and applied inputs (components/estimator), optional on
// top of Robot; robots that do not model such parameters simply do not
// satisfy it:
//   estimated_parameter_names    std::array<std::string_view, K>, e.g. "body_mass" (the robot file's keys)
//   estimated_parameter_units    their SI units ("m", "kg"), for reports
//   estimation_state_weights     the weight of each state coordinate in the one-step residual
//                                (which coordinates show the parameters: the rates, where accelerations are)
//   estimated_parameters()       their values in this description's model
//   estimated_parameter_lower(), estimated_parameter_upper()
//                                what is physically plausible for this robot (around the values of
//                                its robot file, which a description keeps through the next call)
//   with_estimated_parameters(p) the same robot with those values, its model rebuilt; any finite
//                                values (an estimator's iterates may leave the bounds; it checks them)
template <class R>
concept EstimableRobot =
    Robot<R> && detail::HasParameterNames<R> && (estimated_parameter_count<R> >= 1) &&
    requires(const R& r, const std::array<double, estimated_parameter_count<R>>& p) {
      { R::estimated_parameter_units[0] } -> std::convertible_to<std::string_view>;
      { R::estimation_state_weights[0] } -> std::convertible_to<double>;
      { r.estimated_parameters() } -> std::same_as<std::array<double, estimated_parameter_count<R>>>;
      { r.estimated_parameter_lower() } -> std::same_as<std::array<double, estimated_parameter_count<R>>>;
      { r.estimated_parameter_upper() } -> std::same_as<std::array<double, estimated_parameter_count<R>>>;
      { r.with_estimated_parameters(p) } -> std::same_as<R>;
    } &&
    (std::size(R::estimated_parameter_units) == estimated_parameter_count<R>) &&
    (std::size(R::estimation_state_weights) == static_cast<std::size_t>(R::Model::nx));

// The Euclidean distance between two task points of one dimension. A plain
// loop: Eigen's vectorized reductions over these at most 3-element vectors
// make GCC 12 see out-of-bounds packet loads it cannot rule out
// (-Warray-bounds), though they never happen.
inline double distance(const TaskPoint& a, const TaskPoint& b) {
  double s = 0.0;
  for (Eigen::Index i = 0; i < a.size() && i < b.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

// A state `x` meant for robot `from` as the same thing for `to`, the same
// kind of robot with other parameters (e.g. the estimate of a body CoM off
// the axis): x moves by what the goal state at x's task point moved (the
// leaning equilibrium), any other part of it stays. For `to` with `from`'s
// parameters the result is x to the last bit (the difference is exactly 0).
template <Robot R>
typename R::Model::State goal_state_as(const R& from, const R& to, const typename R::Model::State& x) {
  const TaskPoint p = from.task_position(x);
  return x + (to.goal_state(p) - from.goal_state(p));
}

// A task point of the robot's dimension from the first task_dim of (x, y, z).
template <Robot R>
TaskPoint task_point(double x, double y = 0.0, double z = 0.0) {
  TaskPoint p(R::task_dim);
  const double v[kMaxTaskDim] = {x, y, z};
  for (int i = 0; i < R::task_dim; ++i) p[i] = v[i];
  return p;
}

}  // namespace amc::robots

namespace amc::robots {

// "X", "X,Y" or "X,Y,Z" (dim numbers, finite) as a task point; "" is the
// origin. Throws std::invalid_argument saying what is wrong.
TaskPoint parse_task_point(std::string_view text, int dim);
// "(0.5, -1)": for log lines.
std::string to_string(const TaskPoint& p);

}  // namespace amc::robots
