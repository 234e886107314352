// What the supervisor's process reads: measured states, the MPC's status,
// mode and task commands, the estimator's model. Whatever arrives, the
// settings it publishes are for the robot's dimensions with finite numbers
// and a horizon the MPC can solve, every command is answered, and the mode
// it asks for is one the RT loop knows.
#include <algorithm>
#include <cmath>

#include "amc/dds/convert.hpp"
#include "amc/robots/registry.hpp"
#include "amc/supervisor/supervisor_config.hpp"
#include "amc/supervisor/supervisor_node.hpp"
#include "amc/supervisor/task.hpp"
#include "messages_fuzz.hpp"

namespace {

using namespace amc;

bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double d) { return std::isfinite(d); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string config_dir = std::string(AMC_SOURCE_DIR) + "/config";
  static const auto robot = robots::load_description(config_dir + "/robots/rezero.toml");
  static const supervisor::MpcLimits limits{0.02, 5.0, robot->nx(), robot->nu(), robot->task_dim()};
  static const auto config = supervisor::load_supervisor_config(config_dir + "/supervisor.toml");
  static const auto task = supervisor::load_task(config_dir + "/tasks/station_keeping.toml", limits);
  supervisor::SupervisorNode node(*robot, limits, config, task, [](log::Level, const std::string&) {});
  msg::TaskResult answer;
  msg::ModeCommand out;
  std::string text;
  const auto check_settings = [&] {
    const msg::MpcSettings& s = node.settings_message();
    fuzz::require(s.goal_state().size() == static_cast<std::size_t>(robot->nx()) && all_finite(s.goal_state()),
                  "settings with a goal state the MPC refuses");
    fuzz::require(s.horizon_s() >= limits.step_s - 1e-12 && s.horizon_s() <= limits.max_horizon_s + 1e-12,
                  "settings with a horizon beyond the MPC's limits");
    fuzz::require(all_finite(s.state_weight_scales()) && all_finite(s.input_weight_scales()) &&
                      all_finite(s.terminal_weight_scales()) && std::isfinite(s.terminal_cost_to_go()),
                  "settings with non-finite weights");
  };
  fuzz::replay(data, size, dds::Identity::supervisor, [&]<class T>(const T& m, std::uint64_t now_ns) {
    if constexpr (std::is_same_v<T, msg::State>) {
      if (node.on_state(m)) check_settings();
    } else if constexpr (std::is_same_v<T, msg::MpcStatus>) {
      node.on_mpc_status(now_ns, m);
    } else if constexpr (std::is_same_v<T, msg::ModeCommand>) {
      node.on_mode_command(m);
    } else if constexpr (std::is_same_v<T, msg::TaskCommand>) {
      answer = msg::TaskResult{};
      node.on_task_command(m, answer);
      fuzz::require(answer.request_id() == m.request_id(), "a task command answered for another request");
      fuzz::require(answer.accepted() || answer.message().size() > 0, "a task command refused without a reason");
    } else if constexpr (std::is_same_v<T, msg::ModelEstimate>) {
      node.on_model_estimate(m, text);
    }
    if (node.tick(now_ns, out)) {
      fuzz::require(dds::from_message(out.mode()).has_value(), "a mode command the RT loop does not know");
    }
    if (node.settings_version() > 0) {
      fuzz::require(node.horizon_s() > 0 && std::isfinite(node.horizon_s()), "a horizon that is not positive");
    }
  });
  return 0;
}
