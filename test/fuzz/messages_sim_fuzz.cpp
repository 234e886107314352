// What the simulated robot reads: pushes from an operator (amc-ctl push).
// Whatever arrives, a push is refused with a reason or applied, and the
// simulation stays finite while it runs on.
#include <algorithm>
#include <cmath>

#include "amc/robots/ballbot_robot.hpp"
#include "amc/robots/registry.hpp"
#include "amc/sim/sim_node.hpp"
#include "messages_fuzz.hpp"

namespace {
using namespace amc;
using R = robots::BallbotRobot;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const R robot = robots::load_robot<R>(std::string(AMC_SOURCE_DIR) + "/config/robots/rezero.toml");
  static const sim::SimConfig config = sim::load_sim_config(std::string(AMC_SOURCE_DIR) + "/config/sim.toml");
  sim::SimNode<R> node(robot, config, sim::Scenario{});
  std::string what;
  std::uint64_t last_ns = 0;
  fuzz::replay(data, size, dds::Identity::sim, [&]<class T>(const T& m, std::uint64_t now_ns) {
    if constexpr (std::is_same_v<T, msg::Push>) {
      // The time since the previous push passes first, up to 50 ms of it.
      const std::uint64_t dt_ns = last_ns == 0 || now_ns < last_ns ? 0 : now_ns - last_ns;
      last_ns = now_ns;
      const int steps = static_cast<int>(std::min(50.0, static_cast<double>(dt_ns) * 1e-9 / config.step_s));
      for (int i = 0; i < steps; ++i) node.sim().step();
      fuzz::require(node.sim().state().allFinite(), "the simulation left the finite numbers");
      const auto push = sim::from_message(m);
      if (!push) return;
      what.clear();
      node.apply(*push, what);
      fuzz::require(!what.empty(), "a push applied or refused without a word");
      for (int i = 0; i < 20; ++i) node.sim().step();
      fuzz::require(node.sim().state().allFinite(), "a push that took the simulation beyond the finite numbers");
    }
  });
  return 0;
}
