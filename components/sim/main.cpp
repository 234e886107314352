// amc-sim: the simulated Rezero behind the hardware port, in real time.
//
// One thread, paced on CLOCK_MONOTONIC with absolute deadlines every step_s.
// Each step: the latest torque command from the port (held; zero before the
// first), the scenario's pushes that are due (sim time 0 = process start) and
// those arriving on the DDS topic sim/push, one BallbotSimulator step, the new
// state to the port stamped with the monotonic time it is valid for. The
// ground truth also goes to sim/true_state at true_state_rate_hz. A loop that
// fell behind makes up the missed steps at once (counted); after more than
// kMaxCatchUp_s it gives up on them and shifts its time base instead (also
// counted), so a stopped process (SIGSTOP, a debugger) does not come back
// with a burst of seconds of simulation.
#include <cmath>
#include <cstdint>
#include <exception>
#include <optional>
#include <sstream>
#include <string>

#include "amc/common/log.hpp"
#include "amc/common/shutdown.hpp"
#include "amc/config/system_config.hpp"
#include "amc/dds/participant.hpp"
#include "amc/model/ballbot.hpp"
#include "amc/model/robot_file.hpp"
#include "amc/process/command_line.hpp"
#include "amc/process/node.hpp"
#include "amc/process/service_notifier.hpp"
#include "amc/process/realtime.hpp"
#include "amc/shm/hardware_port.hpp"
#include "amc/sim/scenario.hpp"
#include "amc/sim/simulator.hpp"

namespace {

using namespace amc;
using Model = model::BallbotModel;
constexpr int NX = Model::nx, NU = Model::nu;

// Behind by more than this, the missed steps are dropped rather than made up.
constexpr double kMaxCatchUp_s = 0.1;

std::string describe(const sim::PushEvent& p) {
  std::ostringstream out;
  if (p.kind == sim::PushEvent::Kind::body_rate) {
    out << "body_rate (" << p.x << ", " << p.y << ") rad/s";
  } else if (p.kind == sim::PushEvent::Kind::place) {
    out << "place at (" << p.x << ", " << p.y << ") m";
  } else {
    out << "force (" << p.x << ", " << p.y << ") N for " << p.duration_s << " s";
  }
  return out.str();
}

std::optional<sim::PushEvent> from_msg(const msg::Push& m) {
  sim::PushEvent p;
  switch (m.kind()) {
    case msg::PUSH_BODY_RATE: p.kind = sim::PushEvent::Kind::body_rate; break;
    case msg::PUSH_FORCE: p.kind = sim::PushEvent::Kind::force; break;
    default: return std::nullopt;
  }
  p.x = m.x();
  p.y = m.y();
  p.duration_s = p.kind == sim::PushEvent::Kind::force ? m.duration_s() : 0.0;
  return p;
}

// Applies a push, logging it (or why it was refused: a bad DDS sample must not end the process).
bool apply_push(sim::BallbotSimulator& sim, const sim::PushEvent& p, const char* source) {
  try {
    sim.push(p);
  } catch (const std::exception& e) {
    log::warn("push from ", source, " refused at t = ", sim.time_s(), " s: ", describe(p), ": ", e.what());
    return false;
  }
  log::info("push from ", source, " at t = ", sim.time_s(), " s: ", describe(p), ", tilt ", sim.tilt_rad(), " rad");
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  log::set_component("amc-sim");
  ShutdownSignal::install();
  process::CommandLine cl("amc-sim",
                          "The simulated ballbot: the full nonlinear model in real time behind the hardware port\n"
                          "/amc_<robot>_port, with input noise and scripted (--scenario) or DDS (sim/push) pushes.");
  cl.option("--system", "FILE", "system configuration (robot, DDS)", "config/system.toml")
      .option("--config", "FILE", "simulator settings ([sim]: step, noise, seed, rates)", "config/sim.toml")
      .option("--robot", "FILE", "robot parameters ([ballbot])", "config/robots/rezero.toml")
      .option("--scenario", "FILE", "initial state and timed pushes (none: upright at rest, no pushes)", "")
      .epilog("exit status: 0 after SIGINT/SIGTERM, 1 when the port or DDS cannot be set up or the state\n"
              "diverges, 2 for bad arguments or a refused configuration.");
  cl.parse(argc, argv);

  config::SystemConfig system;
  sim::SimConfig config;
  model::BallbotParameters parameters;
  sim::Scenario scenario;
  try {
    system = config::load_system_config(cl.get("--system"));
    config = sim::load_sim_config(cl.get("--config"));
    parameters = model::load_ballbot_parameters(cl.get("--robot"));
    if (!cl.get("--scenario").empty()) scenario = sim::load_scenario(cl.get("--scenario"));
  } catch (const std::exception& e) {
    log::error(e.what());
    return process::exit_usage;
  }
  log::set_level(system.log.level);

  try {
    const Model model(parameters);
    Model::State x0 = Model::State::Zero();
    for (std::size_t i = 0; i < scenario.initial_state.size(); ++i) x0(static_cast<Eigen::Index>(i)) = scenario.initial_state[i];
    sim::BallbotSimulator sim(model, config, x0);

    const std::string port_name = process::segment_name(system, "port");
    shm::HardwarePort<NX, NU> port(port_name, shm::HardwarePortBase::Side::robot);
    amc::dds::Participant participant(process::dds_settings(system), "amc-sim");
    auto true_state_writer = participant.writer(amc::dds::topics::true_state);
    auto push_reader = participant.sample_reader(amc::dds::topics::push);
    process::StatusPublisher heartbeat(participant, "sim");

    const std::uint64_t step_ns = static_cast<std::uint64_t>(std::llround(config.step_s * 1e9));
    const std::uint64_t true_state_every =
        std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(1.0 / (config.true_state_rate_hz * config.step_s))));
    const std::uint64_t max_catch_up_ns = static_cast<std::uint64_t>(kMaxCatchUp_s * 1e9);

    msg::State true_state;
    true_state.x().resize(NX);
    auto publish_true_state = [&](std::uint64_t stamp) {
      for (int i = 0; i < NX; ++i) true_state.x()[i] = sim.state()(i);
      true_state.stamp_ns(stamp);
      true_state_writer.write(true_state);
    };

    std::uint64_t base_ns = process::now_ns();  // monotonic time of sim time 0 (shifted after a skip)
    port.write_state(base_ns, sim.state());
    publish_true_state(base_ns);
    {
      std::ostringstream what;
      what << "simulating at " << 1.0 / config.step_s << " Hz on " << port_name << ", input noise sigma ("
           << config.input_noise_sigma.transpose() << ") N m, ";
      if (scenario.name.empty()) {
        what << "no scenario";
      } else {
        what << "scenario " << scenario.name << " (" << scenario.pushes.size() << " pushes over " << scenario.duration_s
             << " s, goal (" << scenario.goal_m.transpose() << ") m)";
      }
      log::info(what.str());
    }
    heartbeat.set_health(msg::HEALTH_OK, scenario.name.empty() ? "running" : "running " + scenario.name);
    // The port exists and holds the first state, the participant is up: the RT loop may start.
    process::ServiceNotifier service;
    service.ready(scenario.name.empty() ? "simulating" : "simulating " + scenario.name);

    std::size_t next_push = 0;
    std::uint64_t catch_up_steps = 0, skips = 0, skipped_steps = 0, pushes = 0;
    bool fall_logged = sim.fallen(), scenario_end_logged = scenario.name.empty();
    bool had_command = false;
    Model::Input u;
    std::uint64_t command_stamp = 0;
    msg::Push push_msg;

    while (!ShutdownSignal::requested()) {
      // Inputs for the step [t_k, t_k+1].
      if (port.read_command(u, command_stamp) != shm::PortRead::none) {
        sim.set_torque(u);
        if (!had_command) log::info("first torque command at t = ", sim.time_s(), " s");
        had_command = true;
      }
      while (next_push < scenario.pushes.size() && scenario.pushes[next_push].time_s <= sim.time_s() + 1e-9) {
        pushes += apply_push(sim, scenario.pushes[next_push++], "scenario");
      }
      while (push_reader.take(push_msg)) {
        if (const auto p = from_msg(push_msg)) {
          pushes += apply_push(sim, *p, "sim/push");
        } else {
          log::warn("sim/push sample of unknown kind ", static_cast<int>(push_msg.kind()), " ignored");
        }
      }

      sim.step();
      if (!sim.state().allFinite()) {
        log::error("the state diverged at t = ", sim.time_s(), " s (tilt ", sim.tilt_rad(), " rad)");
        return 1;
      }

      // The new state is valid at t_k+1: publish it then, not before.
      std::uint64_t valid_ns = base_ns + sim.steps() * step_ns;
      const std::uint64_t now = process::now_ns();
      if (now > valid_ns + max_catch_up_ns) {
        // Far behind: drop the missed time (sim time now lags the clock by more).
        const std::uint64_t lag_steps = (now - valid_ns) / step_ns;
        base_ns += lag_steps * step_ns;
        valid_ns += lag_steps * step_ns;
        ++skips;
        skipped_steps += lag_steps;
        log::warn("fell ", lag_steps * config.step_s, " s behind the clock at t = ", sim.time_s(),
                  " s: skipped instead of made up (", skips, " times so far)");
      } else if (now > valid_ns + step_ns) {
        // Computed more than a step after its state became valid: behind. No
        // sleep; the following steps run back to back until the loop is on time.
        ++catch_up_steps;
      } else {
        process::sleep_until(valid_ns);
      }
      port.write_state(valid_ns, sim.state());
      if (sim.steps() % true_state_every == 0) publish_true_state(valid_ns);

      if (sim.fallen() && !fall_logged) {
        fall_logged = true;
        log::warn("fallen: tilt ", sim.tilt_rad(), " rad > ", config.fall_tilt_rad, " rad at t = ", sim.time_s(), " s");
        heartbeat.set_health(msg::HEALTH_DEGRADED, "fallen");
      }
      if (!scenario_end_logged && sim.time_s() >= scenario.duration_s) {
        scenario_end_logged = true;
        log::info("scenario ", scenario.name, " over at t = ", sim.time_s(), " s; simulating on");
      }
      if (sim.steps() % 100 == 0) {
        heartbeat.set_counter("sim_time_s", sim.time_s());
        heartbeat.set_counter("steps", static_cast<double>(sim.steps()));
        heartbeat.set_counter("catch_up_steps", static_cast<double>(catch_up_steps));
        heartbeat.set_counter("skipped_steps", static_cast<double>(skipped_steps));
        heartbeat.set_counter("pushes", static_cast<double>(pushes));
        heartbeat.set_counter("tilt_rad", sim.tilt_rad());
        heartbeat.maybe_publish(valid_ns);
      }
      service.watchdog(now);
    }
    service.stopping();
    log::info("stopped at t = ", sim.time_s(), " s after ", sim.steps(), " steps: ", catch_up_steps,
              " made up late, ", skipped_steps, " skipped (", skips, " times), ", pushes, " pushes, ",
              sim.fallen() ? "fallen" : "upright", "; signal ", ShutdownSignal::signal_number());
    heartbeat.set_health(msg::HEALTH_STOPPING, "stopped");
    heartbeat.maybe_publish(process::now_ns(), true);
  } catch (const std::exception& e) {
    log::error(e.what());
    return 1;
  }
  return 0;
}
