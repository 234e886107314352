// config/robots/*.toml: which robot, its parameters. What the loader takes
// must be a robot the framework can use: a goal state whose dynamics are
// finite and at rest there, input limits in order.
#include <cmath>

#include "amc/robots/registry.hpp"
#include "config_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace amc;
  return fuzz::fuzz_config_file(
      "robots", data, size,
      [](const auto& path, const auto&) {
        return robots::with_robot(path, []<robots::Robot R>(const R& robot) {
          using State = typename R::Model::State;
          const State x = robot.goal_state(robots::TaskPoint::Zero(R::task_dim));
          State xdot;
          robot.dynamics_with_force(x, robot.equilibrium_input(), Eigen::Vector2d::Zero(), xdot);
          fuzz::require(x.allFinite() && xdot.allFinite(), "non-finite dynamics at the goal");
          fuzz::require(xdot.template lpNorm<Eigen::Infinity>() < 1e-6, "the goal is not an equilibrium");
          fuzz::require(((robot.input_lower().array() <= robot.input_upper().array())).all(),
                        "input limits out of order");
          return 0;
        });
      },
      [](int) {});
}
