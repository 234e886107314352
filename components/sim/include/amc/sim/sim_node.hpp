// The simulated robot as a node: the Simulator with its scenario (the
// initial state, the pushes due as sim time passes), the pushes that arrive
// as messages (sim/push), and the ground truth as a State message. No
// transport, no clock: amc-sim paces it in real time behind the hardware
// port; amc-experiment steps it on a simulated clock.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "amc/common/log.hpp"
#include "amc/dds/component_health.hpp"
#include "amc/dds/convert.hpp"
#include "amc/dds/types.hpp"
#include "amc/robots/robot.hpp"
#include "amc/sim/scenario.hpp"
#include "amc/sim/simulator.hpp"
#include "amc/sim/step_pacing.hpp"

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
  // With an engine, it integrates the plant (Simulator).
  SimNode(const R& robot, const SimConfig& config, const Scenario& scenario,
          std::unique_ptr<PlantEngine<typename R::Model>> engine = nullptr)
      : scenario_(scenario),
        sim_(robot, config, initial_state(robot, scenario), std::move(engine)),
        fall_told_(sim_.fallen()),
        end_told_(scenario_.name.empty()) {}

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

  // After the step in which the robot fell, once: "fallen: tilt 0.61 rad >
  // 0.6 rad at t = 3.2 s", for the log (a warning); else nothing.
  std::optional<std::string> take_fall() {
    if (fall_told_ || !sim_.fallen()) return std::nullopt;
    fall_told_ = true;
    return log::text("fallen: ", R::tilt_name, " ", sim_.tilt_rad(), " rad > ", sim_.fall_tilt_rad(), " rad at t = ",
                     sim_.time_s(), " s");
  }
  // Once sim time has reached the end of a (named) scenario, once:
  // "scenario push_recovery over at t = 60 s; simulating on"; else nothing.
  std::optional<std::string> take_scenario_end() {
    if (end_told_ || sim_.time_s() < scenario_.duration_s) return std::nullopt;
    end_told_ = true;
    return log::text("scenario ", scenario_.name, " over at t = ", sim_.time_s(), " s; simulating on");
  }

  // The true state as a State message stamped stamp_ns.
  void true_state(std::uint64_t stamp_ns, msg::State& m) const { dds::to_message(sim_.state(), stamp_ns, m); }

  // The heartbeat: running (the scenario), degraded once the robot has
  // fallen; pacing: how the steps kept up with the clock.
  dds::ComponentHealth health(const StepPacing& pacing) const {
    dds::ComponentHealth h;
    if (sim_.fallen()) {
      h.health = msg::HEALTH_DEGRADED;
      h.detail = "fallen";
    } else {
      h.health = msg::HEALTH_OK;
      h.detail = scenario_.name.empty() ? "running" : "running " + scenario_.name;
    }
    h.counters = {{"sim_time_s", sim_.time_s()},
                  {"steps", static_cast<double>(sim_.steps())},
                  {"catch_up_steps", static_cast<double>(pacing.catch_up_steps())},
                  {"skipped_steps", static_cast<double>(pacing.skipped_steps())},
                  {"pushes", static_cast<double>(pushes_)},
                  {"tilt_rad", sim_.tilt_rad()}};
    return h;
  }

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
  bool fall_told_, end_told_;
};

}  // namespace amc::sim
