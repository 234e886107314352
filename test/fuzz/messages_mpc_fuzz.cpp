// What the MPC's process reads: measured states, the supervisor's settings,
// the estimator's model, the schedule link's figures. Whatever arrives, a
// solve either fails, saying why, or makes a schedule of finite gains and
// states inside the solver's capacity: what the RT loop would then apply.
#include <cmath>

#include "amc/mpc/mpc_node.hpp"
#include "amc/robots/ballbot_robot.hpp"
#include "amc/robots/registry.hpp"
#include "messages_fuzz.hpp"

namespace {

using namespace amc;
using R = robots::BallbotRobot;
using Node = mpc::MpcNode<R>;

// The shipped settings with a short horizon and few iterations, so a run
// takes milliseconds; a settings message cannot ask for more.
optcon::MpcConfig fast_config() {
  optcon::MpcConfig c = optcon::load_mpc_config(std::string(AMC_SOURCE_DIR) + "/config/mpc.toml", 10, 3);
  c.horizon = 0.5;
  c.max_horizon = 1.0;
  c.ilqg.iterations = 2;
  c.ilqg.max_iterations = 4;
  return c;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const R robot = robots::load_robot<R>(std::string(AMC_SOURCE_DIR) + "/config/robots/rezero.toml");
  static const optcon::MpcConfig config = fast_config();
  Node node(robot, config, robots::task_point<R>(0.0, 0.0));
  msg::MpcStatus status;
  int solves = 0;
  fuzz::replay(data, size, dds::Identity::mpc, [&]<class T>(const T& m, std::uint64_t now_ns) {
    if constexpr (std::is_same_v<T, msg::MpcSettings>) {
      const auto r = node.on_settings(m);
      fuzz::require(r.applied || (r.error != nullptr && *r.error != '\0'), "settings refused without a reason");
    } else if constexpr (std::is_same_v<T, msg::ModelEstimate>) {
      const auto r = node.on_model_estimate(m);
      fuzz::require(!r.text.empty(), "a model estimate taken or refused without a word");
    } else if constexpr (std::is_same_v<T, msg::ScheduleLinkStatus>) {
      node.on_link_status(m);
    } else if constexpr (std::is_same_v<T, msg::State>) {
      node.on_state(m);
      if (!node.ready() || solves >= 3) return;
      ++solves;
      const auto& o = node.solve();
      if (o.success) {
        const auto& s = node.schedule();
        fuzz::require(s.steps() >= 1 && s.steps() <= s.capacity(), "a schedule beyond the capacity");
        fuzz::require(s.step_s() > 0 && std::isfinite(s.step_s()), "a step length that is not positive");
        for (int k = 0; k < s.steps(); ++k) {
          fuzz::require(s.gain(k).allFinite() && s.state(k).allFinite(), "a successful solve with a non-finite step");
        }
      } else {
        fuzz::require(o.message != nullptr && *o.message != '\0', "a failed solve that does not say why");
      }
      node.finish(now_ns, 0.001, status);
    }
  });
  return 0;
}
