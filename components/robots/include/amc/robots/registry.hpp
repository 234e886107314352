#pragma once

// The registered robots, and the one place that turns a robot file into one
// of them. A robot file (config/robots/*.toml) holds exactly one top-level
// table, named after the robot's kind ([ballbot], [cartpole], ...): which one
// decides the robot, its keys are the robot's parameters.
//
//   return robots::with_robot(file, [&]<robots::Robot R>(const R& robot) { ... });
//
// calls the generic lambda with the robot the file describes; every process
// that is templated on the robot starts this way.

#include <array>
#include <memory>
#include <stdexcept>
#include <type_traits>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <utility>

#include "amc/config/reader.hpp"
#include "amc/robots/ballbot_robot.hpp"
#include "amc/robots/cartpole_robot.hpp"
#include "amc/robots/quadrotor_robot.hpp"
#include "amc/robots/robot.hpp"

namespace amc::robots {

template <Robot... Rs>
struct RobotList {
  static constexpr std::array<std::string_view, sizeof...(Rs)> kinds{Rs::kind...};
};

// The registration: a new robot adds its description here (README "Adding a robot").
using RegisteredRobots = RobotList<BallbotRobot, CartPoleRobot, QuadrotorRobot>;

namespace detail {

// The kind of root's one table among `kinds`; throws config::ConfigError for none or several.
std::string robot_kind(config::TableReader& root, std::span<const std::string_view> kinds);

template <Robot R, Robot... Rest, class F>
decltype(auto) dispatch(const std::string& kind, const std::filesystem::path& file, F&& f) {
  if constexpr (sizeof...(Rest) > 0) {
    if (kind != R::kind) return dispatch<Rest...>(kind, file, std::forward<F>(f));
  }
  const R robot(config::load_file(file, [](config::TableReader& root) {
    model::leave_plant_tables(root);
    config::TableReader table = root.table(R::kind);
    return R::read_parameters(table);
  }));
  return std::forward<F>(f)(robot);
}

template <Robot... Rs, class F>
decltype(auto) dispatch_list(const std::string& kind, const std::filesystem::path& file, F&& f, RobotList<Rs...>) {
  return dispatch<Rs...>(kind, file, std::forward<F>(f));
}

}  // namespace detail

// The kind of robot a robot file describes. Throws config::ConfigError.
inline std::string robot_kind(const std::filesystem::path& file) {
  return config::load_file(file, [](config::TableReader& root) {
    model::leave_plant_tables(root);
    std::string kind = detail::robot_kind(root, RegisteredRobots::kinds);
    root.leave_to_others(kind);  // its keys are read by the robot, not here
    return kind;
  });
}

// Loads the robot a robot file describes and calls f(robot) with it (every
// branch of f must return the same type). Throws config::ConfigError for a
// file that names no registered robot or has a bad parameter.
template <class F>
decltype(auto) with_robot(const std::filesystem::path& file, F&& f) {
  const std::string kind = robot_kind(file);
  return detail::dispatch_list(kind, file, std::forward<F>(f), RegisteredRobots{});
}

// One robot of a known type from its file (its table must be the robot's own).
template <Robot R>
R load_robot(const std::filesystem::path& file) {
  return R(config::load_file(file, [](config::TableReader& root) {
    model::leave_plant_tables(root);
    config::TableReader table = root.table(R::kind);
    return R::read_parameters(table);
  }));
}

}  // namespace amc::robots

namespace amc::robots {

// The robot as the components off the hot paths see it (supervisor,
// monitor, amc-ctl, the experiments' records): sizes, names, the task
// space, goal states and the tilt, over plain spans of doubles. Made from
// the same description the templated components use (DescriptionOf), so the
// two cannot disagree.
class RobotDescription {
 public:
  virtual ~RobotDescription() = default;
  virtual std::string_view kind() const = 0;
  virtual int nx() const = 0;
  virtual int nu() const = 0;
  virtual int task_dim() const = 0;
  virtual std::string_view state_name(int i) const = 0;
  virtual std::string_view input_name(int i) const = 0;
  virtual std::string_view task_axis(int i) const = 0;  // "x": the name of task coordinate i (in m)
  virtual std::string_view tilt_name() const = 0;
  virtual double fall_tilt_rad() const = 0;
  // x: nx values. Throws std::invalid_argument for a point of another dimension.
  virtual void goal_state(const TaskPoint& p, std::span<double> x) const = 0;
  // x: nx values.
  virtual TaskPoint task_position(std::span<const double> x) const = 0;
  virtual double tilt(std::span<const double> x) const = 0;
  virtual bool fallen(std::span<const double> x) const = 0;
  // How it looks at x and where task point p is, in a 3D viewer's world (scene.hpp).
  virtual SceneShapes shapes(std::span<const double> x) const = 0;
  virtual Eigen::Vector3d world_point(const TaskPoint& p) const = 0;
  // The robot's estimated parameters (robots::EstimableRobot; none for the others).
  virtual std::size_t estimated_parameter_count() const = 0;
  virtual std::string_view estimated_parameter_name(std::size_t i) const = 0;
  // The same robot with those values, in that order (with_estimated_parameters);
  // nullptr for a robot without estimated parameters or another count of values.
  virtual std::unique_ptr<RobotDescription> with_estimated_parameters(std::span<const double> values) const = 0;
};

template <Robot R>
class DescriptionOf final : public RobotDescription {
 public:
  using State = typename R::Model::State;
  explicit DescriptionOf(const R& robot) : robot_(robot) {}
  const R& robot() const { return robot_; }

  std::string_view kind() const override { return R::kind; }
  int nx() const override { return R::Model::nx; }
  int nu() const override { return R::Model::nu; }
  int task_dim() const override { return R::task_dim; }
  std::string_view state_name(int i) const override { return R::state_names[i]; }
  std::string_view input_name(int i) const override { return R::input_names[i]; }
  std::string_view task_axis(int i) const override { return R::task_axes[i]; }
  std::string_view tilt_name() const override { return R::tilt_name; }
  double fall_tilt_rad() const override { return R::fall_tilt_rad; }
  void goal_state(const TaskPoint& p, std::span<double> x) const override {
    if (p.size() != R::task_dim) throw std::invalid_argument("goal: the task point has the wrong dimension");
    check(x.size());
    const State g = robot_.goal_state(p);
    for (int i = 0; i < R::Model::nx; ++i) x[static_cast<std::size_t>(i)] = g[i];
  }
  TaskPoint task_position(std::span<const double> x) const override { return robot_.task_position(state(x)); }
  double tilt(std::span<const double> x) const override { return robot_.tilt(state(x)); }
  bool fallen(std::span<const double> x) const override { return robot_.fallen(state(x)); }
  SceneShapes shapes(std::span<const double> x) const override { return robot_.shapes(state(x)); }
  Eigen::Vector3d world_point(const TaskPoint& p) const override {
    if (p.size() != R::task_dim) throw std::invalid_argument("world_point: the task point has the wrong dimension");
    return robot_.world_point(p);
  }
  std::size_t estimated_parameter_count() const override {
    if constexpr (EstimableRobot<R>) return estimated_parameter_count_v;
    return 0;
  }
  std::string_view estimated_parameter_name(std::size_t i) const override {
    if constexpr (EstimableRobot<R>) return R::estimated_parameter_names[i];
    (void)i;
    return {};
  }
  std::unique_ptr<RobotDescription> with_estimated_parameters(std::span<const double> values) const override {
    if constexpr (EstimableRobot<R>) {
      if (values.size() != estimated_parameter_count_v) return nullptr;
      std::array<double, estimated_parameter_count_v> p{};
      for (std::size_t i = 0; i < p.size(); ++i) p[i] = values[i];
      return std::make_unique<DescriptionOf<R>>(robot_.with_estimated_parameters(p));
    }
    (void)values;
    return nullptr;
  }

 private:
  static constexpr std::size_t estimated_parameter_count_v = [] {
    if constexpr (EstimableRobot<R>) return robots::estimated_parameter_count<R>;
    return std::size_t{0};
  }();
  static void check(std::size_t n) {
    if (n != static_cast<std::size_t>(R::Model::nx)) throw std::invalid_argument("state of the wrong dimension");
  }
  static State state(std::span<const double> x) {
    check(x.size());
    return Eigen::Map<const State>(x.data());
  }
  R robot_;
};

// The description of the robot a robot file describes. Throws config::ConfigError.
inline std::unique_ptr<RobotDescription> load_description(const std::filesystem::path& file) {
  return with_robot(file, [](const auto& robot) -> std::unique_ptr<RobotDescription> {
    return std::make_unique<DescriptionOf<std::decay_t<decltype(robot)>>>(robot);
  });
}

}  // namespace amc::robots
