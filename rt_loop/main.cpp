// amc-rt-loop: the feedback loop of the paper's Fig. 1 as a process.
//
// Two threads. The RT thread ticks on absolute CLOCK_MONOTONIC deadlines
// (SCHED_FIFO and locked memory where permitted) and does only
// FeedbackLoop::tick: hardware port in, schedule step from shared memory,
// control law, torques out; it hands each tick's record to the main thread
// through a lock-free ring. The main thread does everything that may block
// or allocate: DDS (State, AppliedInput, RtLoopStatus, ComponentStatus out;
// ModeCommand in), opening the MPC's schedule segment (again when the MPC
// restarts), logging mode changes.
#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "amc/common/latest_value.hpp"
#include "amc/common/log.hpp"
#include "amc/common/shutdown.hpp"
#include "amc/common/spsc_ring.hpp"
#include "amc/config/system_config.hpp"
#include "amc/model/ballbot.hpp"
#include "amc/model/robot_file.hpp"
#include "amc/optcon/mpc_config.hpp"
#include "amc/process/command_line.hpp"
#include "amc/process/node.hpp"
#include "amc/process/service_notifier.hpp"
#include "amc/process/realtime.hpp"
#include "amc/rt_loop/ballbot_fallback.hpp"
#include "amc/rt_loop/feedback_loop.hpp"
#include "amc/rt_loop/period_statistics.hpp"
#include "amc/rt_loop/rt_loop_config.hpp"

namespace {

using namespace amc;
using Model = model::BallbotModel;
constexpr int NX = Model::nx, NU = Model::nu;
using Controller = rt_loop::RtController<NX, NU>;
using Loop = rt_loop::FeedbackLoop<NX, NU>;
using Record = rt_loop::TickRecord<NX, NU>;
using Reader = shm::GainScheduleReader<NX, NU>;

msg::ControlMode to_msg(rt_loop::Mode m) {
  switch (m) {
    case rt_loop::Mode::mpc: return msg::MODE_MPC;
    case rt_loop::Mode::lqr: return msg::MODE_LQR;
    case rt_loop::Mode::hold: return msg::MODE_HOLD;
  }
  return msg::MODE_HOLD;
}

rt_loop::Mode from_msg(msg::ControlMode m) {
  switch (m) {
    case msg::MODE_MPC: return rt_loop::Mode::mpc;
    case msg::MODE_LQR: return rt_loop::Mode::lqr;
    default: return rt_loop::Mode::hold;
  }
}

// Opens the MPC's schedule segment when none is in use, or when the writer
// of the one in use is gone and a live writer's segment is there (the MPC
// restarted). Returns a line to log when something changed.
std::string manage_schedule_reader(rt_loop::ReaderHandover<Reader>& handover, const std::string& name,
                                   shm::Interpolation interpolation) {
  handover.collect();
  Reader* current = handover.newest();
  if (current && current->writer_alive()) return {};
  try {
    auto fresh = std::make_unique<Reader>(name, interpolation);
    const shm::ProcessId w = fresh->view().writer();
    if (!w.alive()) return {};  // what a dead writer left: nothing to follow
    if (current) {
      const shm::ProcessId old = current->view().writer();
      if (old.pid == w.pid && old.start_ticks == w.start_ticks) return {};
    }
    handover.offer(std::move(fresh));
    return "following the gain schedule " + name + " of pid " + std::to_string(w.pid);
  } catch (const shm::ShmError&) {
    return {};  // not there (yet): the MPC has not started
  }
}

struct Shared {
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> dropped{0};  // records the main thread did not take in time
  LatestValue<rt_loop::PeriodStatistics> statistics{rt_loop::PeriodStatistics(20.0)};
};

void rt_thread(const rt_loop::RtLoopConfig& config, Loop& loop, SpscRing<Record>& ring, Shared& shared) {
  const process::RealtimeReport rt = process::enter_realtime(config.realtime);
  log::info(rt.summary);
  rt_loop::PeriodStatistics stats(20.0);
  const std::uint64_t period = static_cast<std::uint64_t>(std::llround(config.period_s() * 1e9));
  std::uint64_t deadline = process::now_ns() + period;
  while (!shared.stop.load(std::memory_order_relaxed)) {
    process::sleep_until(deadline);
    const std::uint64_t now = process::now_ns();
    const std::int64_t error = static_cast<std::int64_t>(now - deadline);
    const bool overrun = error >= static_cast<std::int64_t>(period);
    Record r = loop.tick(now);
    r.period_error_ns = error;
    r.overrun = overrun;
    stats.record(error, overrun);
    if (!ring.push(r)) shared.dropped.fetch_add(1, std::memory_order_relaxed);
    if (loop.ticks() % 16 == 0) shared.statistics.publish(stats);
    // After an overrun the missed deadlines are skipped, not made up in a burst.
    deadline = overrun ? now + period : deadline + period;
  }
  shared.statistics.publish(stats);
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
      .option("--robot", "FILE", "robot parameters (model of the LQR fallback, torque limits)",
              "config/robots/rezero.toml")
      .option("--mpc-config", "FILE", "MPC settings: the cost the LQR weights come from", "config/mpc.toml")
      .option_n("--goal", 2, "X Y", "ball position the LQR fallback holds (m, world)", {"0", "0"})
      .option("--mode", "MODE", "mode at start: mpc, lqr or hold", "mpc")
      .epilog("exit status: 0 after SIGINT/SIGTERM, 1 when the port or the LQR cannot be set up, 2 for bad\n"
              "arguments or a refused configuration.");
  cl.parse(argc, argv);

  config::SystemConfig system;
  rt_loop::RtLoopConfig config;
  model::BallbotParameters parameters;
  optcon::MpcConfig mpc;
  Eigen::Vector2d goal;
  rt_loop::Mode initial_mode = rt_loop::Mode::mpc;
  try {
    system = config::load_system_config(cl.get("--system"));
    config = rt_loop::load_rt_loop_config(cl.get("--config"));
    parameters = model::load_ballbot_parameters(cl.get("--robot"));
    mpc = optcon::load_mpc_config(cl.get("--mpc-config"), NX, NU);
    goal = {cl.number("--goal", 0), cl.number("--goal", 1)};
    const std::string& m = cl.get("--mode");
    if (m == "lqr") initial_mode = rt_loop::Mode::lqr;
    else if (m == "hold") initial_mode = rt_loop::Mode::hold;
    else if (m != "mpc") throw std::invalid_argument("--mode: '" + m + "' is not mpc, lqr or hold");
  } catch (const std::exception& e) {
    log::error(e.what());
    return process::exit_usage;
  }
  log::set_level(system.log.level);

  try {
    const Model model(parameters);
    // The LQR about the goal at the tick period with the MPC cost's weights
    // (paper Sec. III-E), its ball-position error clipped ([fallback]).
    const rt_loop::BallbotFallback fallback = rt_loop::ballbot_lqr_fallback(
        model, mpc, goal, config.period_s(), config.fallback_max_position_error_m);
    const Model::Input limit = Model::Input::Constant(parameters.max_motor_torque);
    Controller controller(config.controller, fallback, -limit, limit);
    controller.request_mode(initial_mode);

    // The robot side (amc-sim or a driver) creates the port; give it a moment.
    const std::string port_name = process::segment_name(system, "port");
    std::unique_ptr<shm::HardwarePort<NX, NU>> port;
    for (int attempt = 0;; ++attempt) {
      try {
        port = std::make_unique<shm::HardwarePort<NX, NU>>(port_name, shm::HardwarePortBase::Side::controller);
        break;
      } catch (const shm::ShmError& e) {
        if (attempt >= 100 || ShutdownSignal::wait_for(std::chrono::milliseconds(50))) {
          log::error("hardware port: ", e.what());
          return ShutdownSignal::requested() ? 0 : 1;
        }
      }
    }

    amc::dds::Participant participant(process::dds_settings(system), "amc-rt-loop");
    auto state_writer = participant.writer(amc::dds::topics::state);
    auto input_writer = participant.writer(amc::dds::topics::applied_input);
    auto status_writer = participant.writer(amc::dds::topics::rt_status);
    auto mode_reader = participant.sample_reader(amc::dds::topics::mode_command);
    // The supervisor's settings carry the goal the MPC steers to: the
    // fallback holds that goal, so a fault on the way to a new goal does not
    // pull the robot back to the old one.
    auto settings_reader = participant.sample_reader(amc::dds::topics::mpc_settings);
    process::StatusPublisher heartbeat(participant, "rt_loop");

    rt_loop::ReaderHandover<Reader> schedules;
    const std::string gains_name = process::segment_name(system, "gains");
    Loop loop(controller, *port, schedules, config.sensor_timeout_s);
    SpscRing<Record> ring(1024);
    Shared shared;
    log::info("ticking at ", config.rate_hz, " Hz on ", port_name, ", schedule from ", gains_name, ", mode ",
              rt_loop::to_string(initial_mode), ", LQR fallback about (", goal.x(), ", ", goal.y(),
              ") m, position error clipped at ", config.fallback_max_position_error_m, " m");
    std::thread rt([&] { rt_thread(config, loop, ring, shared); });

    msg::State state_msg;
    state_msg.x().resize(NX);
    msg::AppliedInput input_msg;
    input_msg.u().resize(NU);
    msg::RtLoopStatus status_msg;
    status_msg.period_error_histogram().resize(rt_loop::PeriodStatistics::kBins);
    msg::ModeCommand command;
    msg::MpcSettings settings_msg;
    Eigen::Vector2d fallback_goal = goal, logged_goal = goal;
    Record r;
    rt_loop::Mode last_mode = rt_loop::Mode::hold;
    rt_loop::Fallback last_fallback = rt_loop::Fallback::none;
    bool have_record = false;
    std::uint64_t fallbacks = 0, ticks_seen = 0;
    const double status_period_s = 1.0 / config.status_rate_hz;
    double next_status_s = 0, next_reader_s = 0;
    const std::uint64_t start_ns = process::now_ns();
    heartbeat.set_health(msg::HEALTH_OK, "ticking");
    // READY=1 once the RT thread's first tick with a state came through;
    // WATCHDOG=1 only while its ticks keep coming (a stalled RT thread, or
    // this thread stuck, lets the watchdog expire).
    process::ServiceNotifier service;
    const std::uint64_t tick_silence_ns =
        static_cast<std::uint64_t>(std::llround((4.0 / config.rate_hz + 0.02) * 1e9));
    std::uint64_t last_tick_seen_ns = 0;

    while (!ShutdownSignal::wait_for(std::chrono::milliseconds(2))) {
      const std::uint64_t ticks_before = ticks_seen;
      while (ring.pop(r)) {
        ++ticks_seen;
        if (r.state_stamp_ns != 0) {
          for (int i = 0; i < NX; ++i) state_msg.x()[i] = r.x[i];
          state_msg.stamp_ns(r.state_stamp_ns);
          state_writer.write(state_msg);
          if (!service.is_ready()) service.ready("ticking at " + std::to_string(std::lround(config.rate_hz)) + " Hz");
        }
        for (int i = 0; i < NU; ++i) input_msg.u()[i] = r.u[i];
        input_msg.stamp_ns(r.now_ns);
        input_msg.mode(to_msg(r.mode));
        input_msg.schedule_seq(r.schedule_id);
        input_msg.saturated(r.saturated);
        input_writer.write(input_msg);
        if (!have_record || r.mode != last_mode || r.fallback != last_fallback) {
          if (have_record && last_mode == rt_loop::Mode::mpc && r.mode != rt_loop::Mode::mpc &&
              r.fallback != rt_loop::Fallback::none) {
            ++fallbacks;
          }
          // When the tick made the switch: this thread may log it later (a
          // DDS write to a stopped peer can hold it up for a second).
          const std::string at = log::utc_stamp(
              std::chrono::system_clock::now() -
              std::chrono::nanoseconds(static_cast<std::int64_t>(process::now_ns() - r.now_ns)));
          if (r.fallback == rt_loop::Fallback::none) {
            log::info("mode ", rt_loop::to_string(r.mode), " (tick at ", at, ")");
          } else {
            log::warn("mode ", rt_loop::to_string(r.mode), ": ", rt_loop::to_string(r.fallback), " (tick at ", at, ")");
          }
          last_mode = r.mode;
          last_fallback = r.fallback;
          have_record = true;
        }
      }
      while (mode_reader.take(command)) {
        controller.request_mode(from_msg(command.mode()));
        log::info("mode ", rt_loop::to_string(from_msg(command.mode())), " requested by ", command.issuer().c_str(),
                  command.reason().size() == 0 ? "" : ": ", command.reason().c_str());
      }
      while (settings_reader.take(settings_msg)) {
        const auto& g = settings_msg.goal_state();
        if (g.size() != static_cast<std::size_t>(NX)) continue;  // the MPC refuses these too
        Model::State x_goal;
        for (int i = 0; i < NX; ++i) x_goal[i] = g[i];
        const Eigen::Vector2d p = model.ballPosition(x_goal);
        if (!p.allFinite() || (p - fallback_goal).norm() < 1e-4) continue;
        controller.set_fallback_goal(rt_loop::ballbot_goal_state(model, p));  // no allocation, no Riccati solve
        fallback_goal = p;
        // A ramp moves the goal every few ms: log the moves of 5 cm and more.
        if ((p - logged_goal).norm() >= 0.05) {
          log::info("LQR fallback about (", p.x(), ", ", p.y(), ") m (settings version ", settings_msg.version(), ")");
          logged_goal = p;
        }
      }
      const double t = static_cast<double>(process::now_ns() - start_ns) * 1e-9;
      if (t >= next_reader_s) {
        next_reader_s = t + 0.05;
        const std::string change = manage_schedule_reader(schedules, gains_name, config.interpolation);
        if (!change.empty()) log::info(change);
      }
      if (t >= next_status_s && shared.statistics.update()) {
        next_status_s = t + status_period_s;
        const rt_loop::PeriodStatistics& s = shared.statistics.front();
        status_msg.rate_hz(config.rate_hz);
        status_msg.ticks(s.ticks());
        status_msg.overruns(s.overruns());
        status_msg.period_error_us_p50(s.quantile_us(0.5));
        status_msg.period_error_us_p99(s.quantile_us(0.99));
        status_msg.period_error_us_max(s.max_us());
        status_msg.histogram_bin_us(s.bin_us());
        for (int b = 0; b < rt_loop::PeriodStatistics::kBins; ++b) {
          status_msg.period_error_histogram()[b] = s.histogram()[static_cast<std::size_t>(b)];
        }
        status_msg.mode(to_msg(last_mode));
        status_msg.schedule_age_s(r.schedule_age_s);
        status_msg.fallbacks(fallbacks);
        Reader* reader = schedules.newest();
        status_msg.writer_alive(reader != nullptr && reader->writer_alive());
        status_writer.write(status_msg);
        const std::uint64_t dropped = shared.dropped.load(std::memory_order_relaxed);
        heartbeat.set_health(dropped == 0 && s.overruns() == 0 ? msg::HEALTH_OK : msg::HEALTH_DEGRADED,
                             std::string("mode ") + rt_loop::to_string(last_mode) +
                                 (last_fallback == rt_loop::Fallback::none
                                      ? std::string()
                                      : std::string(" (") + rt_loop::to_string(last_fallback) + ")"));
        heartbeat.set_counter("ticks", static_cast<double>(s.ticks()));
        heartbeat.set_counter("overruns", static_cast<double>(s.overruns()));
        heartbeat.set_counter("fallbacks", static_cast<double>(fallbacks));
        heartbeat.set_counter("dropped_records", static_cast<double>(dropped));
      }
      const std::uint64_t pass_ns = process::now_ns();
      if (ticks_seen != ticks_before) last_tick_seen_ns = pass_ns;
      heartbeat.maybe_publish(pass_ns);
      if (pass_ns - last_tick_seen_ns < tick_silence_ns) service.watchdog(pass_ns);
    }
    service.stopping();
    shared.stop.store(true);
    rt.join();
    // Leave the motors off, not at the last torque.
    port->write_command(process::now_ns(), Model::Input::Zero());
    const rt_loop::PeriodStatistics& s = shared.statistics.update() ? shared.statistics.front()
                                                                    : shared.statistics.front();
    log::info("stopped after ", s.ticks(), " ticks: ", s.overruns(), " overruns, period error p50 ",
              s.quantile_us(0.5), " us, p99 ", s.quantile_us(0.99), " us, max ", s.max_us(), " us; ", fallbacks,
              " fallbacks");
    heartbeat.set_health(msg::HEALTH_STOPPING, "stopped");
    heartbeat.maybe_publish(process::now_ns(), true);
  } catch (const std::exception& e) {
    log::error(e.what());
    return 1;
  }
  return 0;
}
