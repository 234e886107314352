// The simulated robot as a node: the Simulator with its scenario (the
// initial state, the pushes due as sim time passes), the pushes that arrive
// as messages (sim/push), and the ground truth as a State message. No
// transport, no clock: amc-sim paces it in real time behind the hardware
// port; amc-experiment steps it on a simulated clock.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "amc/dds/convert.hpp"
#include "amc/dds/types.hpp"
#include "amc/robots/robot.hpp"
#include "amc/sim/scenario.hpp"
#include "amc/sim/simulator.hpp"

namespace amc::sim {

// "body_rate (0.1, 0)", "force (0, 30) for 0.2 s", "place at (1, 0)": for log lines.
std::string describe(const PushEvent& p);
// A Push message as a PushEvent; nothing for a kind this build does not know.
std::optional<PushEvent> from_message(const msg::Push& m);

template <robots::Robot R>
class SimNode {
 public:
  using Sim = Simulator<R>;
  using State = typename Sim::State;

  // The scenario's initial state, or the robot's goal state at the task
  // space's origin (a scenario whose goal is elsewhere starts away from it).
  SimNode(const R& robot, const SimConfig& config, const Scenario& scenario)
      : scenario_(scenario), sim_(robot, config, initial_state(robot, scenario)) {}

  Sim& sim() { return sim_; }
  const Sim& sim() const { return sim_; }
  const Scenario& scenario() const { return scenario_; }

  // Applies a push now; what happened (or why it was refused: a bad sample
  // must not end the process) comes back in `what`.
  bool apply(const PushEvent& p, std::string& what) {
    try {
      sim_.push(p);
    } catch (const std::exception& e) {
      what = "refused at t = " + std::to_string(sim_.time_s()) + " s: " + describe(p) + ": " + e.what();
      return false;
    }
    what = "at t = " + std::to_string(sim_.time_s()) + " s: " + describe(p) + ", tilt " +
           std::to_string(sim_.tilt_rad()) + " rad";
    ++pushes_;
    return true;
  }
  // The scenario's next push when it is due at the current sim time (the
  // caller applies it), else nothing. Call until nothing comes.
  const PushEvent* next_due_push() {
    if (next_push_ < scenario_.pushes.size() && scenario_.pushes[next_push_].time_s <= sim_.time_s() + 1e-9) {
      return &scenario_.pushes[next_push_++];
    }
    return nullptr;
  }
  std::size_t pushes() const { return pushes_; }

  // The true state as a State message stamped stamp_ns.
  void true_state(std::uint64_t stamp_ns, msg::State& m) const { dds::to_message(sim_.state(), stamp_ns, m); }

 private:
  static State initial_state(const R& robot, const Scenario& scenario) {
    if (scenario.initial_state.empty()) return robot.goal_state(robots::TaskPoint::Zero(R::task_dim));
    if (scenario.initial_state.size() != static_cast<std::size_t>(R::Model::nx)) {
      throw std::invalid_argument("scenario: initial_state has the wrong dimension for this robot");
    }
    return Eigen::Map<const State>(scenario.initial_state.data());
  }

  Scenario scenario_;
  Sim sim_;
  std::size_t next_push_ = 0;
  std::size_t pushes_ = 0;
};

}  // namespace amc::sim
