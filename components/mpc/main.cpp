// amc-mpc: the MPC loop of the paper's Fig. 1 as a process, for the robot its
// robot file describes: MpcNode between DDS (state, settings and, for a robot
// with estimated parameters, model estimates in; status out) and the RT
// loop: on one host the gain-schedule segment (/amc_<robot>_gains, created
// here), beaten between solves so the RT loop sees the writer alive; with
// [gains] transport = "dds" the topic mpc/gain_schedule, whose receiver on
// the robot's host reports the link back (the communication part of the
// predicted delay). Between solves it polls every 0.2 ms; one log line a second. SIGINT/SIGTERM end it
// normally (exit 0, the segment removed). --inject makes it misbehave on
// purpose (components/mpc/README.md).
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <random>
#include <string>

#include "amc/common/log.hpp"
#include "amc/common/shutdown.hpp"
#include "amc/config/system_config.hpp"
#include "amc/dds/participant.hpp"
#include "amc/mpc/fault_injection.hpp"
#include "amc/mpc/mpc_node.hpp"
#include "amc/process/command_line.hpp"
#include "amc/process/node.hpp"
#include "amc/process/realtime.hpp"
#include "amc/process/service_notifier.hpp"
#include "amc/robots/registry.hpp"
#include "amc/schedule_link/schedule_message.hpp"
#include "amc/shm/gain_schedule.hpp"

namespace {

using namespace amc;
constexpr std::uint64_t kPollNs = 200'000, kSecondNs = 1'000'000'000;

// SIGUSR1 / SIGUSR2 for the faults --inject arms by signal (handled only then).
std::atomic<int> g_usr1{0}, g_usr2{0};
void on_usr(int sig) { (sig == SIGUSR1 ? g_usr1 : g_usr2).fetch_add(1, std::memory_order_relaxed); }
void handle_signal_faults(const mpc::FaultInjector& faults) {
  struct sigaction sa {};
  sa.sa_handler = on_usr;
  sigemptyset(&sa.sa_mask);
  if (faults.uses(mpc::FaultTrigger::usr1)) sigaction(SIGUSR1, &sa, nullptr);
  if (faults.uses(mpc::FaultTrigger::usr2)) sigaction(SIGUSR2, &sa, nullptr);
}

template <robots::Robot R>
int run(const R& robot, const process::CommandLine& cl, const config::SystemConfig& system) {
  const optcon::MpcConfig config = optcon::load_mpc_config(cl.get("--config"), R::Model::nx, R::Model::nu);
  const robots::TaskPoint goal = robots::parse_task_point(cl.get("--goal"), R::task_dim);
  mpc::MpcNode<R> node(robot, config, goal);
  if (cl.given("--no-prediction")) node.solver().set_prediction_enabled(false);
  const auto capacity = static_cast<std::uint32_t>(node.schedule().capacity());
  mpc::FaultInjector faults(mpc::parse_faults(cl.values("--inject")), capacity * R::Model::nu * (R::Model::nx + 1));
  handle_signal_faults(faults);

  const bool over_dds = system.gains.transport == config::GainsTransport::dds;
  const std::string gains_name = process::segment_name(system, "gains");
  std::optional<shm::GainScheduleWriter> segment;
  if (!over_dds) segment.emplace(gains_name, shm::GainScheduleGeometry{R::Model::nx, R::Model::nu, capacity});
  amc::dds::Participant participant(process::dds_settings(system), "amc-mpc");
  // Over DDS: the schedules, and the receiver's report of the link. The run's epoch tells the receiver that a
  // restarted MPC's solve numbers start again.
  std::optional<amc::dds::Writer<msg::GainSchedule>> schedule_writer;
  std::optional<amc::dds::LatestReader<msg::ScheduleLinkStatus>> link_reader;
  schedule_link::SentSchedule sent;
  if (over_dds) {
    schedule_writer.emplace(participant, amc::dds::topics::gain_schedule);
    link_reader.emplace(participant, amc::dds::topics::schedule_link_status);
    std::random_device entropy;
    while (sent.epoch == 0) sent.epoch = (static_cast<std::uint64_t>(entropy()) << 32) | entropy();
    sent.max_steps = schedule_link::steps_to_send(system.gains.send_s, node.solver().step_length());
  }
  auto state_reader = participant.latest_reader(amc::dds::topics::state);
  auto settings_reader = participant.latest_reader(amc::dds::topics::mpc_settings);
  // The estimator's newest estimate of the robot's parameters (transient local: also one published before this
  // MPC started); only for a robot that has estimated parameters.
  std::optional<amc::dds::LatestReader<msg::ModelEstimate>> estimate_reader;
  if constexpr (robots::EstimableRobot<R>) estimate_reader.emplace(participant, amc::dds::topics::model_estimate);
  auto status_writer = participant.writer(amc::dds::topics::mpc_status);
  process::StatusPublisher heartbeat(participant, "mpc");
  heartbeat.set(node.health({}));
  process::ServiceNotifier service;  // READY=1 at the first state, WATCHDOG=1 from this loop
  log::info(R::kind, " MPC: goal ", robots::to_string(goal), ", horizon ", node.solver().horizon(), " s in ",
            node.solver().steps(), " steps, prediction ", node.solver().prediction_enabled() ? "on" : "off",
            over_dds ? log::text("; schedules on ", participant.topic_name(amc::dds::topics::gain_schedule.name),
                                 ", their first ", sent.max_steps, " steps")
                     : log::text("; schedule to ", gains_name, segment->took_over() ? " (taken over from a dead writer)" : ""));
  for (const std::string& line : faults.armed()) log::warn(line);
  msg::MpcSettings settings_msg;
  msg::ModelEstimate estimate_msg;
  msg::State state;
  msg::MpcStatus status;
  msg::GainSchedule schedule_msg;
  msg::ScheduleLinkStatus link_msg;
  const std::uint64_t start_ns = process::now_ns();
  std::uint64_t next_report_ns = start_ns + kSecondNs;
  while (!ShutdownSignal::requested()) {
    std::uint64_t now = process::now_ns();
    const double t_s = static_cast<double>(now - start_ns) * 1e-9;
    if (g_usr1.exchange(0, std::memory_order_relaxed) > 0) faults.trigger(mpc::FaultTrigger::usr1, t_s);
    if (g_usr2.exchange(0, std::memory_order_relaxed) > 0) faults.trigger(mpc::FaultTrigger::usr2, t_s);
    for (const std::string& line : faults.announce(t_s)) log::error(line);
    if (faults.crash(t_s)) std::abort();
    if (const double stall_s = faults.take_stall(t_s); stall_s >= 0.0) {
      // As if hung: no solve, no heartbeat of the segment, no status, no log; a signal still ends it.
      ShutdownSignal::wait_for(std::chrono::nanoseconds(std::llround(stall_s * 1e9)));
      log::error(mpc::FaultInjector::kStallOver);
      continue;
    }
    if (settings_reader.take_new(settings_msg)) {
      const mpc::SettingsResult r = node.on_settings(settings_msg);
      log::message(r.applied ? log::Level::info : log::Level::warn, node.describe(r));
    }
    if constexpr (robots::EstimableRobot<R>) {
      // Between solves: the next solve is the first with the estimated model (one Riccati solve here).
      if (estimate_reader->take_new(estimate_msg)) {
        const auto r = node.on_model_estimate(estimate_msg);
        log::message(r.applied ? log::Level::info : log::Level::warn, r.text);
      }
    }
    if (link_reader && link_reader->take_new(link_msg)) node.on_link_status(link_msg);
    if (state_reader.take_new(state)) {
      if (!node.on_state(state) && node.bad_states() == 1) log::warn("state with ", state.x().size(), " values: ignored");
      service.ready("solving");  // participant up, segment mapped, a state to solve from
    }
    const bool solving = node.ready();
    if (solving) {
      const std::uint64_t t0 = process::now_ns();
      const auto& o = node.solve();
      std::uint64_t t1 = process::now_ns();
      if (const std::uint64_t extra_ns = faults.extra_solve_ns(t_s, t1 - t0)) process::sleep_until(t1 + extra_ns);
      if (o.success) {
        const auto& schedule = node.schedule();  // the one this solve made: the solver's slots rotate
        const double* gains = faults.gains(t_s, schedule.gains());
        if (over_dds) {
          sent.measured_ns = o.measured_ns;
          sent.compute_s = static_cast<double>(process::now_ns() - t0) * 1e-9;
          schedule_link::to_message(schedule.meta(), gains, schedule.states(), R::Model::nx, R::Model::nu, sent,
                                    schedule_msg);
          schedule_writer->write(schedule_msg);
        } else {
          segment->publish(schedule.meta(), gains, schedule.states(), process::now_ns());
        }
      } else {
        log::warn("solve ", o.seq, " failed: ", o.message);
      }
      t1 = process::now_ns();
      // When the schedule took over (on the robot's clock: over DDS its start, which the delay aims at) and the
      // computation the next prediction assumes.
      node.finish(over_dds ? o.start_ns : t1, static_cast<double>(t1 - t0) * 1e-9, status);
      if (o.success && faults.nan_gains(t_s)) status.message(mpc::FaultInjector::kNanGainsMessage);
      status_writer.write(status);
      now = t1;
    } else if (segment) {
      segment->beat(now);
    }
    if (now >= next_report_ns) {
      const auto r = node.report(static_cast<double>(now - next_report_ns + kSecondNs) * 1e-9);
      if (r.solving) log::info(node.describe(r));
      heartbeat.set(node.health(r));
      next_report_ns = now + kSecondNs;
    }
    heartbeat.maybe_publish(now);
    service.watchdog(now);  // a stall (or a hang in a solve) stops it
    if (!solving) process::sleep_until(now + kPollNs);  // after a solve, look again at once
  }
  service.stopping();
  log::info("stopping after ", node.solves(), " solves (", node.failures(), " failed)");
  heartbeat.publish_stopped(process::now_ns());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  log::set_component("amc-mpc");
  ShutdownSignal::install();
  process::CommandLine cl("amc-mpc",
                          "The MPC loop: predicts the RT loop's measured state over the expected delay, solves the\n"
                          "finite-horizon problem with iLQG and hands the gain schedule to the RT loop through\n"
                          "shared memory, or over DDS to an RT loop on another host ([gains] in the system file); status and\n"
                          "predicted trajectory on DDS.");
  cl.option("--system", "FILE", "system configuration (robot, DDS)", "config/system.toml")
      .option("--config", "FILE", "MPC settings: horizon, iLQG, cost, prediction", "config/mpc.toml")
      .option("--robot", "FILE", "robot file: which robot, its parameters; default: the system file's robot_file", "")
      .option("--goal", "X[,Y]", "task-space goal until the supervisor sets one (the robot's own units; default: origin)", "")
      .flag("--no-prediction", "solve from the measured state itself (delta = 0), for comparisons")
      .option_repeated("--inject", "SPEC", "inject a fault, for tests (see below); repeatable or comma-separated")
      .epilog(std::string(mpc::fault_injection_help()) +
              "\n\n"
              "exit status: 0 after SIGINT/SIGTERM, 1 when the solver, the segment or DDS cannot be set up,\n"
              "2 for bad arguments or a refused configuration; 134 (SIGABRT) after crash@T.");
  process::declare_clock_offset(cl);
  cl.parse(argc, argv);
  process::apply_clock_offset(cl);
  return process::run_component([&] {
    const config::SystemConfig system = config::load_system_config(cl.get("--system"));
    log::set_level(system.log.level);
    return robots::with_robot(process::robot_file(system, cl.get("--robot")), [&](const auto& robot) { return run(robot, cl, system); });
  });
}
