// amc-supervisor: the adaptation layer and the watchdog as a process.
//
// On each new state (topic state): the task's goal, the horizon from the
// ball's distance to it, published as versioned MpcSettings (transient
// local, so an MPC that starts later gets the newest). On each MpcStatus
// and every few ms: the watchdog; its mode changes go to the RT loop as
// ModeCommands with their reasons. Tasks switch by TaskCommand (amc-ctl
// task FILE / goal X Y), answered with a TaskResult, or by SIGHUP, which
// re-reads the running task's file. A refused file leaves the task running.
// Operators' ModeCommands (any issuer but this one) are seen and respected.
#include <signal.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <exception>
#include <string>

#include "amc/common/log.hpp"
#include "amc/common/shutdown.hpp"
#include "amc/config/system_config.hpp"
#include "amc/dds/participant.hpp"
#include "amc/model/ballbot.hpp"
#include "amc/model/robot_file.hpp"
#include "amc/optcon/mpc_config.hpp"
#include "amc/process/command_line.hpp"
#include "amc/process/node.hpp"
#include "amc/process/service_notifier.hpp"
#include "amc/process/realtime.hpp"
#include "amc/supervisor/adaptation.hpp"
#include "amc/supervisor/supervisor_config.hpp"
#include "amc/supervisor/task.hpp"
#include "amc/supervisor/watchdog.hpp"

namespace {

using namespace amc;
using Model = model::BallbotModel;
constexpr std::uint64_t kLoopNs = 2'000'000;  // 2 ms between looks
constexpr const char* kIssuer = "supervisor";

std::atomic<bool> g_reload{false};
void on_sighup(int) { g_reload.store(true, std::memory_order_relaxed); }

msg::ControlMode to_msg(supervisor::RequestedMode m) {
  switch (m) {
    case supervisor::RequestedMode::mpc: return msg::MODE_MPC;
    case supervisor::RequestedMode::lqr: return msg::MODE_LQR;
    case supervisor::RequestedMode::hold: return msg::MODE_HOLD;
  }
  return msg::MODE_LQR;
}

supervisor::RequestedMode from_msg(msg::ControlMode m) {
  switch (m) {
    case msg::MODE_MPC: return supervisor::RequestedMode::mpc;
    case msg::MODE_HOLD: return supervisor::RequestedMode::hold;
    default: return supervisor::RequestedMode::lqr;
  }
}

std::string describe(const supervisor::Task& t) {
  std::string s = t.name;
  s += " (";
  s += supervisor::to_string(t.goal_kind);
  s += " goal, T = clamp(";
  s += std::to_string(t.horizon.gain_s_per_m);
  s += " s/m * d, ";
  s += std::to_string(t.horizon.min_s);
  s += ", ";
  s += std::to_string(t.horizon.max_s);
  s += ") s)";
  return s;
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
      .option("--robot", "FILE", "robot parameters (ball radius: ball position and goal state)", "config/robots/rezero.toml")
      .option("--task", "FILE", "the task to start with", "config/tasks/station_keeping.toml")
      .epilog("SIGHUP re-reads the running task's file. exit status: 0 after SIGINT/SIGTERM, 1 when DDS cannot be\n"
              "set up, 2 for bad arguments or a refused configuration or task.");
  cl.parse(argc, argv);

  config::SystemConfig system;
  supervisor::SupervisorConfig config;
  optcon::MpcConfig mpc;
  model::BallbotParameters parameters;
  supervisor::MpcLimits limits;
  supervisor::Task task;
  try {
    system = config::load_system_config(cl.get("--system"));
    config = supervisor::load_supervisor_config(cl.get("--config"));
    mpc = optcon::load_mpc_config(cl.get("--mpc-config"), Model::nx, Model::nu);
    parameters = model::load_ballbot_parameters(cl.get("--robot"));
    limits = {mpc.step_length, mpc.max_horizon, Model::nx, Model::nu};
    task = supervisor::load_task(cl.get("--task"), limits);
  } catch (const std::exception& e) {
    log::error(e.what());
    return process::exit_usage;
  }
  log::set_level(system.log.level);

  try {
    const Model model(parameters);
    supervisor::Adaptation adaptation(task, limits, config.adaptation);
    supervisor::Watchdog watchdog(config.watchdog);

    amc::dds::Participant participant(process::dds_settings(system), "amc-supervisor");
    auto state_reader = participant.latest_reader(amc::dds::topics::state);
    auto status_reader = participant.sample_reader(amc::dds::topics::mpc_status);
    auto task_reader = participant.sample_reader(amc::dds::topics::task_command);
    auto mode_reader = participant.sample_reader(amc::dds::topics::mode_command);
    auto settings_writer = participant.writer(amc::dds::topics::mpc_settings);
    auto mode_writer = participant.writer(amc::dds::topics::mode_command);
    auto result_writer = participant.writer(amc::dds::topics::task_result);
    process::StatusPublisher heartbeat(participant, "supervisor", 1.0 / config.status_rate_hz);
    heartbeat.set_health(msg::HEALTH_STARTING, "waiting for the state");
    log::info("task ", describe(task), " from ", task.file.string());

    msg::State state;
    msg::MpcStatus status;
    msg::TaskCommand command;
    msg::ModeCommand mode_in;
    msg::MpcSettings settings_msg;
    msg::ModeCommand mode_out;
    msg::TaskResult result;
    std::uint64_t task_start_ns = 0;  // task time 0: the first state after the task was set
    std::int32_t mpc_alive = 0;
    std::uint64_t deadlines_missed = 0, settings_published = 0, mode_commands = 0;

    auto publish_settings = [&](const supervisor::MpcSettingsValues& v) {
      Model::State goal = Model::State::Zero();
      model.setBallPosition(goal, v.goal_m);
      settings_msg.version(v.version);
      settings_msg.horizon_s(v.horizon_s);
      settings_msg.goal_state().assign(goal.data(), goal.data() + Model::nx);
      settings_msg.state_weight_scales().assign(v.state_weight_scales.begin(), v.state_weight_scales.end());
      settings_msg.input_weight_scales().assign(v.input_weight_scales.begin(), v.input_weight_scales.end());
      settings_msg.terminal_weight_scales().assign(v.terminal_weight_scales.begin(), v.terminal_weight_scales.end());
      settings_msg.iterations(v.iterations);
      settings_writer.write(settings_msg);
      ++settings_published;
    };
    auto switch_task = [&](const supervisor::Task& t, const char* how) {
      task = t;
      adaptation.set_task(task);
      task_start_ns = 0;
      log::info("task ", describe(task), " (", how, ")");
    };
    auto answer = [&](std::uint64_t id, bool accepted, const std::string& message) {
      result.request_id(id);
      result.accepted(accepted);
      result.task_name(adaptation.task().name.substr(0, 127));
      result.message(message.substr(0, 1023));
      result_writer.write(result);
    };

    process::ServiceNotifier service;  // READY=1 at the first state, WATCHDOG=1 from this loop
    while (!ShutdownSignal::requested()) {
      const std::uint64_t now = process::now_ns();

      if (g_reload.exchange(false)) {
        try {
          switch_task(supervisor::load_task(task.file, limits), "SIGHUP: re-read");
        } catch (const std::exception& e) {
          log::warn("SIGHUP: ", e.what(), "; task ", task.name, " goes on");
        }
      }
      while (task_reader.take(command)) {
        if (command.kind() == msg::TASK_LOAD_FILE) {
          try {
            switch_task(supervisor::load_task(command.task_file().c_str(), limits), "TaskCommand");
            answer(command.request_id(), true, "");
          } catch (const std::exception& e) {
            log::warn("task file refused: ", e.what(), "; task ", task.name, " goes on");
            answer(command.request_id(), false, e.what());
          }
        } else if (command.kind() == msg::TASK_SET_GOAL) {
          const Eigen::Vector2d goal(command.goal_x(), command.goal_y());
          if (goal.allFinite() && goal.cwiseAbs().maxCoeff() < 1e6) {
            adaptation.set_goal(goal);
            log::info("goal (", goal.x(), ", ", goal.y(), ") m for task ", task.name);
            answer(command.request_id(), true, "");
          } else {
            answer(command.request_id(), false, "goal must be finite, |x|, |y| < 1e6 m");
          }
        } else {
          answer(command.request_id(), false, "unknown TaskCommand kind");
        }
      }

      if (state_reader.take_new(state) && state.x().size() == static_cast<std::size_t>(Model::nx)) {
        Model::State x;
        for (int i = 0; i < Model::nx; ++i) x[i] = state.x()[static_cast<std::size_t>(i)];
        if (x.allFinite()) {
          if (task_start_ns == 0) task_start_ns = state.stamp_ns();
          if (!service.is_ready()) service.ready("task " + task.name);
          const double t_task = static_cast<double>(static_cast<std::int64_t>(state.stamp_ns() - task_start_ns)) * 1e-9;
          if (adaptation.update(t_task, model.ballPosition(x))) publish_settings(adaptation.settings());
        }
      }

      while (status_reader.take(status)) {
        watchdog.on_mpc_status(now, {status.solve_seq(), status.success(), status.cost(), status.solve_time_ms(),
                                     status.message().c_str()});
      }
      {
        eprosima::fastdds::dds::LivelinessChangedStatus live;
        if (status_reader.native()->get_liveliness_changed_status(live) == ReturnCode_t::RETCODE_OK &&
            live.alive_count != mpc_alive) {
          if (live.alive_count < mpc_alive) watchdog.on_mpc_liveliness(now, false);
          mpc_alive = live.alive_count;
        }
        eprosima::fastdds::dds::RequestedDeadlineMissedStatus missed;
        if (status_reader.native()->get_requested_deadline_missed_status(missed) == ReturnCode_t::RETCODE_OK &&
            static_cast<std::uint64_t>(missed.total_count) > deadlines_missed) {
          deadlines_missed = static_cast<std::uint64_t>(missed.total_count);
          watchdog.on_mpc_deadline_missed(now);
        }
      }
      while (mode_reader.take(mode_in)) {
        if (std::string(mode_in.issuer().c_str()) == kIssuer) continue;  // our own
        watchdog.on_operator_mode(from_msg(mode_in.mode()), mode_in.issuer().c_str());
      }
      watchdog.tick(now);

      supervisor::RequestedMode mode;
      std::string reason;
      if (watchdog.take_change(mode, reason)) {
        mode_out.mode(to_msg(mode));
        mode_out.issuer(kIssuer);
        mode_out.reason(reason.substr(0, 255));
        mode_writer.write(mode_out);
        ++mode_commands;
        if (mode == supervisor::RequestedMode::mpc) {
          log::info("mode ", supervisor::to_string(mode), ": ", reason);
        } else {
          log::warn("mode ", supervisor::to_string(mode), ": ", reason);
        }
      }

      heartbeat.set_health(watchdog.fault().empty() ? msg::HEALTH_OK : msg::HEALTH_DEGRADED,
                           watchdog.fault().empty() ? task.name : watchdog.fault());
      heartbeat.set_counter("settings_version", static_cast<double>(adaptation.settings().version));
      heartbeat.set_counter("horizon_s", adaptation.settings().horizon_s);
      heartbeat.set_counter("goal_x_m", adaptation.settings().goal_m.x());
      heartbeat.set_counter("goal_y_m", adaptation.settings().goal_m.y());
      heartbeat.set_counter("faults", static_cast<double>(watchdog.faults()));
      heartbeat.set_counter("mode_commands", static_cast<double>(mode_commands));
      heartbeat.maybe_publish(now);
      service.watchdog(now);
      process::sleep_until(now + kLoopNs);
    }
    service.stopping();
    log::info("stopping: ", settings_published, " settings published, ", watchdog.faults(), " MPC faults, ",
              mode_commands, " mode commands");
    heartbeat.set_health(msg::HEALTH_STOPPING, "stopped");
    heartbeat.maybe_publish(process::now_ns(), true);
  } catch (const std::exception& e) {
    log::error(e.what());
    return 1;
  }
  return 0;
}
