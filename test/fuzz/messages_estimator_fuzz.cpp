// What the parameter estimator's process reads: measured states and the
// inputs the RT loop applied to them. Whatever arrives, a proposed estimate
// has finite values within the robot's parameter bounds.
#include <cmath>

#include "amc/estimator/estimator_node.hpp"
#include "amc/robots/ballbot_robot.hpp"
#include "amc/robots/registry.hpp"
#include "messages_fuzz.hpp"

namespace {
using namespace amc;
using R = robots::BallbotRobot;
using Node = estimator::EstimatorNode<R>;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const R robot = robots::load_robot<R>(std::string(AMC_SOURCE_DIR) + "/config/robots/rezero.toml");
  static const estimator::EstimatorSettings settings =
      estimator::load_estimator_settings(std::string(AMC_SOURCE_DIR) + "/config/estimator.toml");
  Node node(robot, settings);
  msg::ModelEstimate estimate;
  std::uint64_t last_update_ns = 0;
  const auto update = [&] {
    if (!node.update(estimate)) return;
    fuzz::require(estimate.values().size() == Node::K && estimate.names().size() == Node::K,
                  "an estimate of another robot's parameters");
    for (double v : estimate.values()) fuzz::require(std::isfinite(v), "an estimate that is not finite");
    std::string why;
    fuzz::require(estimator::robot_from_message(robot, estimate, why).has_value(),
                  "an estimate the MPC and the RT loop refuse");
  };
  fuzz::replay(data, size, dds::Identity::estimator, [&]<class T>(const T& m, std::uint64_t now_ns) {
    if constexpr (std::is_same_v<T, msg::State>) {
      node.on_state(m);
    } else if constexpr (std::is_same_v<T, msg::AppliedInput>) {
      node.on_applied_input(m);
    }
    // The estimator fits its window every update_period_s of the samples' time.
    if (now_ns >= last_update_ns + static_cast<std::uint64_t>(settings.update_period_s * 1e9)) {
      last_update_ns = now_ns;
      update();
    }
  });
  update();
  return 0;
}
