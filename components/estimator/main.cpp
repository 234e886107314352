// amc-estimator: EstimatorNode as a process, for a robot whose robot file
// describes a robot with estimated parameters (robots::EstimableRobot: the
// ballbot's body CoM offset and mass); for another it exits with status 2.
//
// It takes every State and AppliedInput the RT loop publishes (200 Hz
// each), fits its window every update_period_s of CLOCK_MONOTONIC and
// publishes a proposal as ModelEstimate (transient local: an MPC or RT loop
// that starts later gets the newest), which the MPC and the RT loop apply.
// The fit holds this loop for 15 to 100 ms; the readers keep every sample
// meanwhile (ReaderHistory::keep_all: 2 s of them; the topics' profiles keep
// 1 state and 16 inputs), and the loop takes what has arrived every 5 ms
// and once more right before each fit. Logged: each proposal, and an update
// whose reason is not the last one's; the heartbeat (once a second) carries
// every update's figures. --corrupt corrupts the states it receives, on
// purpose (estimator::InputCorruption), to show that bad data change nothing.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "amc/common/log.hpp"
#include "amc/common/shutdown.hpp"
#include "amc/config/system_config.hpp"
#include "amc/dds/participant.hpp"
#include "amc/estimator/estimator_node.hpp"
#include "amc/estimator/input_corruption.hpp"
#include "amc/estimator/reason_log.hpp"
#include "amc/process/command_line.hpp"
#include "amc/process/node.hpp"
#include "amc/process/realtime.hpp"
#include "amc/process/service_notifier.hpp"
#include "amc/robots/registry.hpp"

namespace {

using namespace amc;
constexpr auto kPoll = std::chrono::milliseconds(5);

// Every sample that has arrived, a state and an input in turn: the node
// pairs them in a ring of the last 32 of each, which a backlog of one topic
// taken whole before the other could overrun. The states pass `corruption`
// first (T from the first state's stamp).
template <class Node>
void take_all(amc::dds::SampleReader<msg::State>& states, amc::dds::SampleReader<msg::AppliedInput>& inputs, Node& node,
              msg::State& state, msg::AppliedInput& input, estimator::InputCorruption& corruption,
              std::uint64_t& first_state_ns) {
  for (bool more = true; more;) {
    more = false;
    if (states.take(state)) {
      more = true;
      if (!corruption.empty()) {
        if (first_state_ns == 0) first_state_ns = state.stamp_ns();
        corruption.apply(static_cast<double>(state.stamp_ns() - first_state_ns) * 1e-9, state.x());
      }
      if (!node.on_state(state) && node.bad_messages() == 1) {
        log::warn("state with ", state.x().size(), " values: ignored");
      }
    }
    if (inputs.take(input)) {
      more = true;
      if (!node.on_applied_input(input) && node.bad_messages() == 1) {
        log::warn("applied input with ", input.u().size(), " values: ignored");
      }
    }
  }
}

template <robots::EstimableRobot R>
int estimate(const R& robot, const process::CommandLine& cl, const config::SystemConfig& system) {
  const estimator::EstimatorSettings settings = estimator::load_estimator_settings(cl.get("--config"));
  estimator::EstimatorNode<R> node(robot, settings);
  estimator::InputCorruption corruption(estimator::parse_corruptions(cl.values("--corrupt")));
  std::uint64_t first_state_ns = 0;
  const auto period_ns = static_cast<std::uint64_t>(std::llround(settings.update_period_s * 1e9));

  amc::dds::Participant participant(process::dds_settings(system), "amc-estimator");
  auto states = participant.sample_reader(amc::dds::topics::state, amc::dds::ReaderHistory::keep_all);
  auto inputs = participant.sample_reader(amc::dds::topics::applied_input, amc::dds::ReaderHistory::keep_all);
  auto estimate_writer = participant.writer(amc::dds::topics::model_estimate);
  process::StatusPublisher heartbeat(participant, "estimator", 1.0);
  heartbeat.set(node.health());
  process::ServiceNotifier service;  // READY=1 at the first paired sample, WATCHDOG=1 from this loop
  std::string names;
  for (const auto& name : R::estimated_parameter_names) names += (names.empty() ? "" : ", ") + std::string(name);
  log::info(R::kind, " estimator: ", names, " from the last ", settings.window_s,
            " s of states and applied inputs, a fit every ", settings.update_period_s, " s; estimates to ",
            participant.topic_name(amc::dds::topics::model_estimate.name));
  for (const estimator::Corruption& c : corruption.corruptions()) {
    log::warn("corrupting the states this estimator receives, on purpose: ", estimator::describe(c));
  }

  msg::State state;
  msg::AppliedInput input;
  msg::ModelEstimate out;
  estimator::ReasonLog reasons;
  std::uint64_t updates = 0;
  std::uint64_t next_update_ns = process::now_ns() + period_ns;
  while (!ShutdownSignal::wait_for(kPoll)) {
    take_all(states, inputs, node, state, input, corruption, first_state_ns);
    std::uint64_t now = process::now_ns();
    if (!service.is_ready() && node.paired() > 0) service.ready("estimating");
    if (now >= next_update_ns) {
      take_all(states, inputs, node, state, input, corruption, first_state_ns);  // up to this moment
      const bool proposed = node.update(out);
      ++updates;
      if (proposed) {
        out.stamp_ns(0);  // the writer's: now
        estimate_writer.write(out);
      }
      if (reasons.should_log(node.result().reason.view(), proposed)) log::info(node.describe());
      heartbeat.set(node.health());
      now = process::now_ns();
      // The next on the schedule; after a fit longer than the period, a period from now.
      next_update_ns += period_ns;
      if (next_update_ns <= now) next_update_ns = now + period_ns;
    }
    heartbeat.maybe_publish(now);
    service.watchdog(now);
  }
  service.stopping();
  log::info("stopping after ", updates, " updates: version ", node.estimator().version(), " in force, ",
            node.paired(), " samples paired, ", node.unpaired(), " unpaired",
            corruption.empty() ? std::string() : log::text(", ", corruption.corrupted(), " states corrupted on purpose"));
  heartbeat.publish_stopped(process::now_ns());
  return 0;
}

template <robots::Robot R>
int run(const R& robot, const process::CommandLine& cl, const config::SystemConfig& system,
        const std::filesystem::path& robot_file) {
  if constexpr (robots::EstimableRobot<R>) {
    return estimate(robot, cl, system);
  } else {
    throw std::invalid_argument(robot_file.string() + ": a " + std::string(R::kind) +
                                " has no estimated parameters (of the shipped robots only the ballbot has): "
                                "amc-estimator has nothing to estimate");
  }
}

}  // namespace

int main(int argc, char** argv) {
  log::set_component("amc-estimator");
  ShutdownSignal::install();
  process::CommandLine cl("amc-estimator",
                          "The parameter estimator: learns the robot's estimated parameters (the ballbot's body CoM\n"
                          "offset and body mass) from the RT loop's measured states and applied inputs and publishes\n"
                          "each new estimate that passes its guards as ModelEstimate, for the MPC and the RT loop.");
  cl.option("--system", "FILE", "system configuration (robot, DDS)", "config/system.toml")
      .option("--config", "FILE", "estimator settings: window, fit, guards, update period", "config/estimator.toml")
      .option("--robot", "FILE", "robot file: which robot, its parameters; default: the system file's robot_file", "")
      .option_repeated("--corrupt", "SPEC",
                       "corrupt the states this estimator receives, for tests (see below); repeatable or comma-separated")
      .epilog("--corrupt SPEC: " + std::string(estimator::corruption_help()) +
              "\n\n"
              "exit status: 0 after SIGINT/SIGTERM, 1 when DDS cannot be set up, 2 for bad arguments, a refused\n"
              "configuration or a robot without estimated parameters.");
  process::declare_clock_offset(cl);
  cl.parse(argc, argv);
  process::apply_clock_offset(cl);
  return process::run_component([&] {
    const config::SystemConfig system = config::load_system_config(cl.get("--system"));
    log::set_level(system.log.level);
    const std::filesystem::path robot_file = process::robot_file(system, cl.get("--robot"));
    return robots::with_robot(robot_file, [&](const auto& robot) { return run(robot, cl, system, robot_file); });
  });
}
