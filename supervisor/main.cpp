// amc-supervisor: SupervisorNode (adaptation, watchdog, task switching) as a
// process, for the robot its robot file describes.
//
// On each new state (topic state): versioned MpcSettings (transient local,
// so an MPC that starts later gets the newest). On each MpcStatus, the MPC's
// liveliness and deadline status, and every 2 ms: the watchdog; its mode
// changes go to the RT loop as ModeCommands with their reasons. Tasks switch
// by TaskCommand (amc-ctl task FILE / goal X [Y [Z]]), answered with a
// TaskResult, or by SIGHUP, which re-reads the running task's file. A refused
// file leaves the task running. Operators' ModeCommands are seen and respected.
#include <signal.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "amc/common/log.hpp"
#include "amc/common/shutdown.hpp"
#include "amc/config/system_config.hpp"
#include "amc/dds/participant.hpp"
#include "amc/optcon/mpc_config.hpp"
#include "amc/process/command_line.hpp"
#include "amc/process/node.hpp"
#include "amc/process/realtime.hpp"
#include "amc/process/service_notifier.hpp"
#include "amc/robots/registry.hpp"
#include "amc/supervisor/supervisor_node.hpp"

namespace {

using namespace amc;
constexpr std::uint64_t kLoopNs = 2'000'000;  // 2 ms between looks

std::atomic<bool> g_reload{false};
void on_sighup(int) { g_reload.store(true, std::memory_order_relaxed); }

int run(const process::CommandLine& cl) {
  const config::SystemConfig system = config::load_system_config(cl.get("--system"));
  log::set_level(system.log.level);
  const supervisor::SupervisorConfig config = supervisor::load_supervisor_config(cl.get("--config"));
  const std::unique_ptr<robots::RobotDescription> robot = robots::load_description(process::robot_file(system, cl.get("--robot")));
  const optcon::MpcConfig mpc = optcon::load_mpc_config(cl.get("--mpc-config"), robot->nx(), robot->nu());
  const supervisor::MpcLimits limits{mpc.step_length, mpc.max_horizon, robot->nx(), robot->nu(), robot->task_dim()};
  supervisor::SupervisorNode node(*robot, limits, config, supervisor::load_task(cl.get("--task"), limits));

  amc::dds::Participant participant(process::dds_settings(system), "amc-supervisor");
  auto state_reader = participant.latest_reader(amc::dds::topics::state);
  auto status_reader = participant.sample_reader(amc::dds::topics::mpc_status);
  auto task_reader = participant.sample_reader(amc::dds::topics::task_command);
  auto mode_reader = participant.sample_reader(amc::dds::topics::mode_command);
  // The estimator's newest estimate (transient local): the equilibrium the adaptation's tilt is measured from.
  auto estimate_reader = participant.latest_reader(amc::dds::topics::model_estimate);
  auto settings_writer = participant.writer(amc::dds::topics::mpc_settings);
  auto mode_writer = participant.writer(amc::dds::topics::mode_command);
  auto result_writer = participant.writer(amc::dds::topics::task_result);
  process::StatusPublisher heartbeat(participant, "supervisor", 1.0 / config.status_rate_hz);
  heartbeat.set_health(msg::HEALTH_STARTING, "waiting for the state");
  log::info(robot->kind(), " supervisor: task ", supervisor::describe(node.task()), " from ", node.task().file.string());

  msg::State state;
  msg::MpcStatus status;
  msg::TaskCommand command;
  msg::TaskResult result;
  msg::ModeCommand mode_in, mode_out;
  msg::ModelEstimate estimate;
  std::int32_t mpc_alive = 0;
  std::uint64_t deadlines_missed = 0;
  process::ServiceNotifier service;  // READY=1 at the first state, WATCHDOG=1 from this loop
  while (!ShutdownSignal::requested()) {
    const std::uint64_t now = process::now_ns();
    if (g_reload.exchange(false)) node.reload_task();
    while (task_reader.take(command)) {
      node.on_task_command(command, result);
      result_writer.write(result);
    }
    if (state_reader.take_new(state)) {
      if (node.on_state(state)) settings_writer.write(node.settings_message());
      if (node.has_state() && !service.is_ready()) service.ready("task " + node.task().name);
    }
    while (status_reader.take(status)) node.on_mpc_status(now, status);
    if (const std::int32_t alive = status_reader.liveliness_alive_count(); alive >= 0 && alive != mpc_alive) {
      node.on_mpc_liveliness(now, alive);
      mpc_alive = alive;
    }
    if (const std::uint64_t missed = status_reader.deadline_missed_total(); missed > deadlines_missed) {
      deadlines_missed = missed;
      node.on_mpc_deadline_missed(now);
    }
    while (mode_reader.take(mode_in)) node.on_mode_command(mode_in);
    if (estimate_reader.take_new(estimate)) {
      std::string text;
      const bool applied = node.on_model_estimate(estimate, text);
      log::message(applied ? log::Level::info : log::Level::warn, text);
    }
    if (node.tick(now, mode_out)) mode_writer.write(mode_out);

    heartbeat.set(node.health());
    heartbeat.maybe_publish(now);
    service.watchdog(now);
    process::sleep_until(now + kLoopNs);
  }
  service.stopping();
  log::info("stopping: ", node.settings_version(), " settings published, ", node.faults(), " MPC faults, ",
            node.mode_commands(), " mode commands");
  heartbeat.publish_stopped(process::now_ns());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  log::set_component("amc-supervisor");
  ShutdownSignal::install();
  {
    struct sigaction sa {};
    sa.sa_handler = on_sighup;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGHUP, &sa, nullptr);
  }
  process::CommandLine cl("amc-supervisor",
                          "The adaptation layer and the watchdog: adapts the MPC's horizon and goal to the task\n"
                          "(MpcSettings), switches the RT loop to LQR when the MPC fails and back when it is healthy.");
  cl.option("--system", "FILE", "system configuration (robot, DDS)", "config/system.toml")
      .option("--config", "FILE", "watchdog limits, adaptation resolution", "config/supervisor.toml")
      .option("--mpc-config", "FILE", "the MPC's settings: step and max_horizon bound what a task may ask", "config/mpc.toml")
      .option("--robot", "FILE",
              "robot file: which robot (its task space, its goal states); default: the system file's robot_file", "")
      .option("--task", "FILE", "the task to start with", "config/tasks/station_keeping.toml")
      .epilog("SIGHUP re-reads the running task's file. exit status: 0 after SIGINT/SIGTERM, 1 when DDS cannot be\n"
              "set up, 2 for bad arguments or a refused configuration or task.");
  process::declare_clock_offset(cl);
  cl.parse(argc, argv);
  process::apply_clock_offset(cl);
  return process::run_component([&] { return run(cl); });
}
