// amc-sim: the simulated robot behind the hardware port, in real time, for
// the robot its robot file describes; with --plant-robot, a plant of the
// same kind with the parameters of that file (the port, the messages and
// their units stay the robot file's robot's). With --engine mujoco, MuJoCo
// integrates the plant on the MJCF model the (plant's) robot file names:
// the same shell, port, scenarios, noise and pushes around another physics.
//
// One thread, paced on CLOCK_MONOTONIC with absolute deadlines every step_s.
// Each step: the latest input command from the port (held; the robot's
// equilibrium input before the first), the scenario's pushes that are due (sim time 0 = process start) and
// those arriving on the DDS topic sim/push, one simulator step, the new
// state to the port stamped with the monotonic time it is valid for
// (StepPacing: a loop that fell behind makes up the missed steps, beyond
// kMaxCatchUp_s it skips them). The ground truth also goes to
// sim/true_state at true_state_rate_hz. With --sensor-dropout-s, each SIGUSR1
// silences the port's state for that long while the plant runs on, as a
// sensor bus gone quiet would (for tests).
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>

#include "amc/common/log.hpp"
#include "amc/common/shutdown.hpp"
#include "amc/config/system_config.hpp"
#include "amc/dds/participant.hpp"
#include "amc/process/command_line.hpp"
#include "amc/process/node.hpp"
#include "amc/process/realtime.hpp"
#include "amc/process/service_notifier.hpp"
#include "amc/robots/registry.hpp"
#include "amc/shm/hardware_port.hpp"
#include "amc/sim/mujoco_plant.hpp"
#include "amc/sim/plant.hpp"
#include "amc/sim/sensor_dropout.hpp"
#include "amc/sim/sim_node.hpp"

namespace {

using namespace amc;
constexpr double kMaxCatchUp_s = 0.1;  // behind by more, the missed steps are dropped rather than made up

std::atomic<int> g_dropouts{0};
void on_usr1(int) { g_dropouts.fetch_add(1, std::memory_order_relaxed); }

// plant: what is simulated; plant_note: the start-up line's word on it;
// plant_robot_file: the plant's robot file (its [mujoco] names the MJCF model).
template <robots::Robot R>
int run(const R& plant, const std::string& plant_note, const std::filesystem::path& plant_robot_file,
        const process::CommandLine& cl, const config::SystemConfig& system) {
  constexpr int nx = R::Model::nx, nu = R::Model::nu;
  const sim::SimConfig config = sim::load_sim_config(cl.get("--config"));
  const sim::Scenario scenario =
      cl.get("--scenario").empty() ? sim::Scenario{} : sim::load_scenario(cl.get("--scenario"), nx, R::task_dim);
  sim::SimNode<R> node(plant, config, scenario,
                       sim::make_plant_engine(sim::plant_engine_from_string(cl.get("--engine")), plant,
                                              plant_robot_file, config.step_s));
  auto& sim = node.sim();
  const std::string port_name = process::segment_name(system, "port");
  shm::HardwarePort<nx, nu> port(port_name, shm::HardwarePortBase::Side::robot);
  amc::dds::Participant participant(process::dds_settings(system), "amc-sim");
  auto true_state_writer = participant.writer(amc::dds::topics::true_state);
  auto push_reader = participant.sample_reader(amc::dds::topics::push);
  process::StatusPublisher heartbeat(participant, "sim");

  const std::uint64_t true_state_every =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(1.0 / (config.true_state_rate_hz * config.step_s))));
  msg::State true_state;
  sim::StepPacing pacing(process::now_ns(), config.step_s, kMaxCatchUp_s);
  port.write_state(pacing.valid_ns(0), sim.state());
  node.true_state(pacing.valid_ns(0), true_state);
  true_state_writer.write(true_state);
  log::info("simulating the ", R::kind, " at ", 1.0 / config.step_s, " Hz on ", port_name, ", ",
            sim::describe(scenario), plant_note, "; integrated by ", sim.describe_plant());
  heartbeat.set(node.health(pacing));
  // The port exists and holds the first state, the participant is up: the RT loop may start.
  process::ServiceNotifier service;
  service.ready(scenario.name.empty() ? "simulating" : "simulating " + scenario.name);

  const auto dropout_ns =
      cl.given("--sensor-dropout-s") ? static_cast<std::uint64_t>(std::llround(cl.number("--sensor-dropout-s") * 1e9)) : 0;
  if (dropout_ns > 0) {
    struct sigaction sa {};
    sa.sa_handler = on_usr1;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGUSR1, &sa, nullptr);
    log::warn("fault injection armed: each SIGUSR1 silences the port's state for ", cl.get("--sensor-dropout-s"), " s");
  }
  sim::SensorDropout dropout(dropout_ns);

  log::info(process::enter_realtime(config.realtime).summary);

  bool had_command = false;
  typename R::Model::Input u;
  std::uint64_t command_stamp = 0;
  msg::Push push_msg;
  std::string what;
  while (!ShutdownSignal::requested()) {
    // Inputs for the step [t_k, t_k+1].
    if (port.read_command(u, command_stamp) != shm::PortRead::none) {
      sim.set_torque(u);
      if (!had_command) log::info("first input command at t = ", sim.time_s(), " s");
      had_command = true;
    }
    while (const sim::PushEvent* p = node.next_due_push()) {
      if (node.apply(*p, what)) log::info("push from scenario ", what);
      else log::warn("push from scenario ", what);
    }
    while (push_reader.take(push_msg)) {
      const auto p = sim::from_message(push_msg);
      if (!p) log::warn("sim/push sample of unknown kind ", static_cast<int>(push_msg.kind()), " ignored");
      else if (node.apply(*p, what)) log::info("push from sim/push ", what);
      else log::warn("push from sim/push ", what);
    }
    sim.step();
    if (!sim.state().allFinite()) {
      log::error("the state diverged at t = ", sim.time_s(), " s");
      return 1;
    }
    // The new state is valid at t_k+1: publish it then, not before.
    const std::uint64_t now = process::now_ns();
    const sim::StepPacing::Step paced = pacing.after_step(sim.steps(), now);
    if (paced.skipped_steps > 0) log::warn(pacing.describe(paced, sim.time_s()));
    if (paced.sleep) process::sleep_until(paced.valid_ns);
    if (g_dropouts.exchange(0, std::memory_order_relaxed) > 0) {
      dropout.start(paced.valid_ns);
      log::error("*** FAULT INJECTED: sensor dropout for ", cl.get("--sensor-dropout-s"), " s at t = ", sim.time_s(), " s ***");
    }
    const sim::SensorDropout::Gate gate = dropout.at(paced.valid_ns);
    if (gate != sim::SensorDropout::Gate::drop) port.write_state(paced.valid_ns, sim.state());
    if (gate == sim::SensorDropout::Gate::over) {
      log::error("*** FAULT INJECTED: sensor dropout over at t = ", sim.time_s(), " s ***");
    }
    if (sim.steps() % true_state_every == 0) {
      node.true_state(paced.valid_ns, true_state);
      true_state_writer.write(true_state);
    }
    if (const auto line = node.take_fall()) log::warn(*line);
    if (const auto line = node.take_scenario_end()) log::info(*line);
    if (sim.steps() % 100 == 0) {
      heartbeat.set(node.health(pacing));
      heartbeat.maybe_publish(paced.valid_ns);
    }
    service.watchdog(now);
  }
  service.stopping();
  log::info("stopped at t = ", sim.time_s(), " s after ", sim.steps(), " steps: ", pacing.catch_up_steps(),
            " made up late, ", pacing.skipped_steps(), " skipped (", pacing.skips(), " times), ", node.pushes(),
            " pushes, ", sim.fallen() ? "fallen" : "up", "; signal ", ShutdownSignal::signal_number());
  heartbeat.publish_stopped(process::now_ns());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  log::set_component("amc-sim");
  ShutdownSignal::install();
  process::CommandLine cl("amc-sim",
                          "The simulated robot: its full nonlinear model in real time behind the hardware port\n"
                          "/amc_<robot>_port, with input noise and scripted (--scenario) or DDS (sim/push) pushes.");
  cl.option("--system", "FILE", "system configuration (robot, DDS)", "config/system.toml")
      .option("--config", "FILE", "simulator settings ([sim]: step, noise, seed, rates)", "config/sim.toml")
      .option("--robot", "FILE", "robot file: which robot, its parameters; default: the system file's robot_file", "")
      .option("--plant-robot", "FILE",
              "the simulated plant's robot file: --robot's kind of robot, parameters of its own; default: the robot file",
              "")
      .option("--engine", "NAME",
              "what integrates the plant: model (the robot's own equations, RK4) or mujoco (MuJoCo on the MJCF model\n"
              "the plant's robot file names in [mujoco])",
              "model")
      .option("--scenario", "FILE", "initial state and timed pushes (none: the goal state at the origin, no pushes)", "")
      .option("--sensor-dropout-s", "S",
              "fault injection, for tests: at each SIGUSR1 the port gets no new state for S s (the plant runs on)", "")
      .numeric_above(0.0, 10.0)
      .epilog("exit status: 0 after SIGINT/SIGTERM, 1 when the port or DDS cannot be set up or the state\n"
              "diverges, 2 for bad arguments or a refused configuration.");
  cl.parse(argc, argv);
  try {
    sim::plant_engine_from_string(cl.get("--engine"));
  } catch (const std::invalid_argument& e) {
    cl.fail(std::string("--engine: ") + e.what());
  }
  return process::run_component([&] {
    const config::SystemConfig system = config::load_system_config(cl.get("--system"));
    log::set_level(system.log.level);
    const std::filesystem::path robot_file = process::robot_file(system, cl.get("--robot"));
    const std::filesystem::path plant_file = cl.get("--plant-robot");
    return robots::with_robot(robot_file, [&](const auto& robot) {
      return run(sim::load_plant(robot, plant_file), sim::describe_plant(robot_file, plant_file),
                 plant_file.empty() ? robot_file : plant_file, cl, system);
    });
  });
}
