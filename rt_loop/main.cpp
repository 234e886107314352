// amc-rt-loop: the feedback loop of the paper's Fig. 1 as a process, for the
// robot its robot file describes. Two threads: the RT thread ticks the node
// (rt_thread.hpp); this one does what may block or allocate: DDS (State,
// AppliedInput, RtLoopStatus, ComponentStatus out; ModeCommand, MpcSettings
// and, for a robot with estimated parameters, ModelEstimate in: the LQR
// fallback designed again for the estimated robot), opening the MPC's
// schedule segment (again when the MPC restarts), logging mode changes.
// With [gains] transport = "dds" (the MPC on another host) a third thread
// receives the schedules and writes them into this host's segment, which
// it creates; the RT thread reads it as it reads the MPC's on one host.
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "amc/common/log.hpp"
#include "amc/common/shutdown.hpp"
#include "amc/config/system_config.hpp"
#include "amc/dds/participant.hpp"
#include "amc/process/command_line.hpp"
#include "amc/process/node.hpp"
#include "amc/process/service_notifier.hpp"
#include "amc/robots/registry.hpp"
#include "amc/rt_loop/rt_loop_node.hpp"
#include "amc/rt_loop/rt_thread.hpp"
#include "amc/schedule_link/schedule_link_thread.hpp"

namespace {

using namespace amc;

template <robots::Robot R>
int run(const R& robot, const process::CommandLine& cl, const config::SystemConfig& system) {
  using Node = rt_loop::RtLoopNode<R>;
  const rt_loop::RtLoopConfig config = rt_loop::load_rt_loop_config(cl.get("--config"));
  const optcon::MpcConfig mpc = optcon::load_mpc_config(cl.get("--mpc-config"), R::Model::nx, R::Model::nu);
  const robots::TaskPoint goal = robots::parse_task_point(cl.get("--goal"), R::task_dim);
  const std::optional<ControlMode> initial_mode = parse_control_mode(cl.get("--mode"));
  if (!initial_mode) throw std::invalid_argument("--mode: '" + cl.get("--mode") + "' is not mpc, lqr or hold");

  // The robot side (amc-sim or a driver) creates the port; give it 5 s.
  const std::string port_name = process::segment_name(system, "port");
  const auto port = process::retry<shm::ShmError>(100, std::chrono::milliseconds(50), [&] {
    return std::make_unique<typename Node::Port>(port_name, shm::HardwarePortBase::Side::controller);
  });
  if (!port) return 0;  // stopped while waiting
  rt_loop::ReaderHandover<typename Node::Reader> schedules;
  Node node(robot, config, mpc, goal, *port, schedules);
  node.request_mode(*initial_mode);

  amc::dds::Participant participant(process::dds_settings(system), "amc-rt-loop");
  auto state_writer = participant.writer(amc::dds::topics::state);
  auto input_writer = participant.writer(amc::dds::topics::applied_input);
  auto status_writer = participant.writer(amc::dds::topics::rt_status);
  auto mode_reader = participant.sample_reader(amc::dds::topics::mode_command);
  auto settings_reader = participant.sample_reader(amc::dds::topics::mpc_settings);
  // The estimator's newest estimate (transient local: also one published before this loop started).
  std::optional<amc::dds::LatestReader<msg::ModelEstimate>> estimate_reader;
  if constexpr (robots::EstimableRobot<R>) estimate_reader.emplace(participant, amc::dds::topics::model_estimate);
  process::StatusPublisher heartbeat(participant, "rt_loop");
  const std::string gains_name = process::segment_name(system, "gains");
  // The MPC on another host: this process owns the segment and a thread fills it from DDS.
  std::unique_ptr<schedule_link::ScheduleLinkThread> link;
  if (system.gains.transport == config::GainsTransport::dds) {
    schedule_link::ReceiverConfig rc;
    rc.nx = R::Model::nx;
    rc.nu = R::Model::nu;
    rc.capacity = static_cast<std::uint32_t>(mpc.capacity());
    rc.max_age_s = config.controller.max_schedule_age_s;
    rc.origin_ns = process::now_ns();
    rc.faults = schedule_link::parse_link_faults(cl.values("--inject-link"));
    link = std::make_unique<schedule_link::ScheduleLinkThread>(participant, rc, gains_name, 1.0 / config.status_rate_hz);
    log::info("schedules from ", participant.topic_name(amc::dds::topics::gain_schedule.name), " into ", gains_name,
              rc.faults.any() ? "; injected: " + schedule_link::describe(rc.faults) : std::string());
  } else if (!cl.values("--inject-link").empty()) {
    throw std::invalid_argument("--inject-link: schedules come over shared memory here ([gains] transport = \"shm\")");
  }
  log::info(R::kind, " RT loop at ", config.rate_hz, " Hz on ", port_name, ", schedule from ", gains_name, ", mode ",
            to_string(*initial_mode), ", LQR fallback about ", robots::to_string(goal), ", position error clipped at ",
            config.fallback_max_position_error_m, " m");
  rt_loop::RtThread<Node> rt(node, config.period_s(), config.realtime);

  msg::State state_msg;
  msg::AppliedInput input_msg;
  msg::RtLoopStatus status_msg;
  msg::ModeCommand command;
  msg::MpcSettings settings_msg;
  msg::ModelEstimate estimate_msg;
  typename Node::Record r;
  std::optional<typename Node::ModeChange> change;
  const std::uint64_t start_ns = process::now_ns();
  std::uint64_t next_status_ns = start_ns, next_reader_ns = start_ns, last_tick_seen_ns = 0;
  const auto status_period_ns = static_cast<std::uint64_t>(1e9 / config.status_rate_hz);
  // WATCHDOG=1 only while the RT thread's records keep coming: READY=1 at its first tick with a state.
  process::ServiceNotifier service;
  const auto tick_silence_ns = static_cast<std::uint64_t>(std::llround((4.0 / config.rate_hz + 0.02) * 1e9));
  heartbeat.set_health(msg::HEALTH_OK, "ticking");
  while (!ShutdownSignal::wait_for(std::chrono::milliseconds(2))) {
    bool ticked = false;
    while (rt.pop(r)) {
      ticked = true;
      if (node.on_record(r, state_msg, input_msg, change)) {
        state_writer.write(state_msg);
        if (!service.is_ready()) service.ready("ticking at " + std::to_string(std::lround(config.rate_hz)) + " Hz");
      }
      input_writer.write(input_msg);
      if (change) {
        log::message(change->level(), change->describe(process::now_ns(), std::chrono::system_clock::now()));
      }
    }
    while (mode_reader.take(command)) {
      const auto mode = node.on_mode_command(command);
      log::info(rt_loop::describe(command, mode));
    }
    while (settings_reader.take(settings_msg)) {
      if (const auto p = node.on_settings(settings_msg)) {
        log::info("LQR fallback about ", robots::to_string(*p), " (settings version ", settings_msg.version(), ")");
      }
    }
    if constexpr (robots::EstimableRobot<R>) {
      // One Riccati solve here, off the RT thread; the tick takes the new fallback without a lock.
      if (estimate_reader->take_new(estimate_msg)) {
        const auto result = node.on_model_estimate(estimate_msg);
        log::message(result.applied ? log::Level::info : log::Level::warn, result.text);
      }
    }
    const std::uint64_t now = process::now_ns();
    if (now >= next_reader_ns) {
      next_reader_ns = now + 50'000'000;
      const std::string followed = rt_loop::follow_schedule_writer(schedules, gains_name, config.interpolation);
      if (!followed.empty()) log::info(followed);
    }
    if (now >= next_status_ns && rt.update_statistics()) {
      next_status_ns = now + status_period_ns;
      node.fill_status(rt.statistics(), status_msg);
      status_writer.write(status_msg);
      heartbeat.set(node.health(rt.statistics(), rt.dropped()));
    }
    if (ticked) last_tick_seen_ns = now;
    heartbeat.maybe_publish(now);
    if (now - last_tick_seen_ns < tick_silence_ns) service.watchdog(now);
  }
  service.stopping();
  link.reset();
  rt.stop();
  port->write_command(process::now_ns(), R::Model::Input::Zero());  // the motors off, not at the last torque
  log::info("stopped after ", rt_loop::describe(rt.statistics()), "; ", node.fallbacks(), " fallbacks");
  heartbeat.publish_stopped(process::now_ns());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  log::set_component("amc-rt-loop");
  ShutdownSignal::install();
  process::CommandLine cl("amc-rt-loop",
                          "The real-time feedback loop: applies the MPC's gain schedule u = K_k [1; x] from shared\n"
                          "memory to the robot behind the hardware port, with a local LQR fallback.");
  cl.option("--system", "FILE", "system configuration (robot, DDS)", "config/system.toml")
      .option("--config", "FILE", "loop settings", "config/rt_loop.toml")
      .option("--robot", "FILE", "robot file: which robot, its parameters; default: the system file's robot_file", "")
      .option("--mpc-config", "FILE", "MPC settings: the cost the LQR weights come from", "config/mpc.toml")
      .option("--goal", "X[,Y]", "task-space goal the LQR fallback holds until the supervisor sets one (default: origin)", "")
      .option("--mode", "MODE", "mode at start: mpc, lqr or hold", "mpc")
      .option_repeated("--inject-link", "SPEC",
                       std::string("tests, schedules over DDS: link faults on the receiving side: ") +
                           schedule_link::link_fault_help())
      .epilog("exit status: 0 after SIGINT/SIGTERM, 1 when the port or the LQR cannot be set up, 2 for bad\n"
              "arguments or a refused configuration.");
  cl.parse(argc, argv);
  return process::run_component([&] {
    const config::SystemConfig system = config::load_system_config(cl.get("--system"));
    log::set_level(system.log.level);
    return robots::with_robot(process::robot_file(system, cl.get("--robot")), [&](const auto& robot) { return run(robot, cl, system); });
  });
}
