// amc-mpc: the MPC loop of the paper's Fig. 1 as a process.
//
// Takes the RT loop's measured state from DDS (topics::state, newest only),
// and for each state newer than the last one solved: predicts it forward by
// delta = fixed delay + the last solve's duration (paper Sec. III-C), solves
// with iLQG, publishes the gain schedule into shared memory
// (/amc_<robot>_gains, created here) and an MpcStatus on DDS. Between solves
// it polls every 0.2 ms and beats the segment's heartbeat, so the RT loop sees
// the writer alive. Every state it takes also goes to the prediction-error
// tracker, whose results ride on the MpcStatus messages. The newest
// MpcSettings (topics::mpc_settings) is applied before the next solve by
// MpcSolver::apply, which checks it and refuses it whole when anything is
// wrong; MpcStatus.settings_version says which settings are in force. One log
// line a second. SIGINT/SIGTERM end it normally (exit 0; the segment and the
// DDS shared-memory files are removed). --inject makes it misbehave on
// purpose (components/mpc/README.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "amc/common/log.hpp"
#include "amc/common/shutdown.hpp"
#include "amc/config/system_config.hpp"
#include "amc/dds/participant.hpp"
#include "amc/model/ballbot.hpp"
#include "amc/model/robot_file.hpp"
#include "amc/mpc/fault_injection.hpp"
#include "amc/mpc/mpc_solver.hpp"
#include "amc/optcon/mpc_config.hpp"
#include "amc/process/command_line.hpp"
#include "amc/process/node.hpp"
#include "amc/process/service_notifier.hpp"
#include "amc/process/realtime.hpp"
#include "amc/shm/gain_schedule.hpp"

namespace {

using namespace amc;
using Model = model::BallbotModel;
constexpr int NX = Model::nx, NU = Model::nu;
constexpr std::uint64_t kPollNs = 200'000;       // 0.2 ms between looks for a new state
constexpr std::uint64_t kLogPeriodNs = 1'000'000'000;

double median(std::vector<double>& v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// The status of one solve, in place (the vectors keep their capacity).
void fill_status(msg::MpcStatus& s, const mpc::MpcSolver& mpc, const mpc::SolveOutcome& o, double solve_ms) {
  s.stamp_ns(0);  // the writer stamps it now
  s.solve_seq(o.seq);
  s.settings_version(mpc.settingsVersion());  // 0: as configured
  s.success(o.success);
  s.message(o.message);
  s.solve_time_ms(solve_ms);
  s.iterations(static_cast<std::uint32_t>(o.result.iterations));
  s.cost(o.result.cost);
  s.horizon_s(mpc.horizon());
  s.step_s(mpc.stepLength());
  s.steps(static_cast<std::uint32_t>(mpc.steps()));
  s.measured_stamp_ns(o.measured_ns);
  s.predicted_delay_s(o.delta_s);
  for (int i = 0; i < NX; ++i) s.start_state()[static_cast<std::size_t>(i)] = o.x_predicted[i];
  auto& trajectory = s.predicted_trajectory();
  if (o.success) {
    const int states = mpc.nominalSteps() + 1;
    trajectory.resize(static_cast<std::size_t>(states * NX));
    for (int k = 0; k < states; ++k) {
      const Model::State& x = mpc.nominalState(k);
      for (int i = 0; i < NX; ++i) trajectory[static_cast<std::size_t>(k * NX + i)] = x[i];
    }
  } else {
    trajectory.clear();
  }
  s.prediction_for_seq(0);
  s.prediction_error(0.0);
  s.prediction_error_without(0.0);
}

// The DDS message as MpcSolver::apply takes it (fixed-size: no allocation).
void to_values(const msg::MpcSettings& m, mpc::MpcSettingsValues& v) {
  v.version = m.version();
  v.horizon_s = m.horizon_s();
  v.goal_state.assign(std::span<const double>(m.goal_state()));
  v.state_weight_scales.assign(std::span<const double>(m.state_weight_scales()));
  v.input_weight_scales.assign(std::span<const double>(m.input_weight_scales()));
  v.terminal_weight_scales.assign(std::span<const double>(m.terminal_weight_scales()));
  v.iterations = m.iterations();
}

const char* changes(const mpc::SettingsResult& r) {
  if (r.lqr_recomputed) return "; initial LQR recomputed (Riccati)";
  if (r.lqr_retargeted) return "; initial LQR re-targeted";
  return "";
}

// Sleeps until `until_ns` in short pieces, so SIGINT still ends the process.
void sleep_interruptible(std::uint64_t until_ns) {
  while (!ShutdownSignal::requested()) {
    const std::uint64_t now = process::now_ns();
    if (now >= until_ns) return;
    process::sleep_until(std::min(until_ns, now + 10'000'000));
  }
}

}  // namespace

int main(int argc, char** argv) {
  log::set_component("amc-mpc");
  ShutdownSignal::install();
  process::CommandLine cl("amc-mpc",
                          "The MPC loop: predicts the RT loop's measured state over the expected delay, solves the\n"
                          "finite-horizon problem with iLQG and hands the gain schedule to the RT loop through\n"
                          "shared memory; status and predicted trajectory on DDS.");
  cl.option("--system", "FILE", "system configuration (robot, DDS)", "config/system.toml")
      .option("--config", "FILE", "MPC settings: horizon, iLQG, cost, prediction", "config/mpc.toml")
      .option("--robot", "FILE", "robot parameters (the model the MPC plans with)", "config/robots/rezero.toml")
      .option_n("--goal", 2, "X Y", "ball position to go to (m, world)", {"0", "0"})
      .flag("--no-prediction", "solve from the measured state itself (delta = 0), for comparisons")
      .option_repeated("--inject", "SPEC", "inject a fault, for tests (see below); repeatable or comma-separated")
      .epilog("fault injection (off unless --inject is given; T in s after the loop starts):\n"
              "  nan-gains@T          from T on, every published schedule's gains are NaN (continuously)\n"
              "  stall@T:DURATION     at T, stop for DURATION s: no solve, no shared-memory heartbeat, no status\n"
              "  crash@T              at T, abort(): dies with SIGABRT, no cleanup (the segment stays)\n"
              "  slow-solve@T:FACTOR  from T on, each solve takes FACTOR times as long (sleeps the rest)\n"
              "\n"
              "exit status: 0 after SIGINT/SIGTERM, 1 when the solver, the segment or DDS cannot be set up,\n"
              "2 for bad arguments or a refused configuration; 134 (SIGABRT) after crash@T.");
  cl.parse(argc, argv);

  config::SystemConfig system;
  optcon::MpcConfig config;
  model::BallbotParameters parameters;
  double goal_x = 0, goal_y = 0;
  std::vector<mpc::Fault> faults;
  try {
    faults = mpc::parseFaults(cl.values("--inject"));
    system = config::load_system_config(cl.get("--system"));
    config = optcon::load_mpc_config(cl.get("--config"), NX, NU);
    parameters = model::load_ballbot_parameters(cl.get("--robot"));
    goal_x = cl.number("--goal", 0);
    goal_y = cl.number("--goal", 1);
    if (!std::isfinite(goal_x) || !std::isfinite(goal_y)) throw std::invalid_argument("--goal: not finite");
  } catch (const std::exception& e) {
    log::error(e.what());
    return process::exit_usage;
  }
  log::set_level(system.log.level);

  try {
    const Model model(parameters);
    mpc::MpcSolver mpc(model, config);
    mpc.setGoal(goal_x, goal_y);
    if (cl.given("--no-prediction")) mpc.setPredictionEnabled(false);

    const std::string gains_name = process::segment_name(system, "gains");
    shm::GainScheduleWriter writer(gains_name,
                                   {NX, NU, static_cast<std::uint32_t>(mpc.schedule().capacity())});
    amc::dds::Participant participant(process::dds_settings(system), "amc-mpc");
    auto state_reader = participant.latest_reader(amc::dds::topics::state);
    auto status_writer = participant.writer(amc::dds::topics::mpc_status);
    auto settings_reader = participant.latest_reader(amc::dds::topics::mpc_settings);
    process::StatusPublisher heartbeat(participant, "mpc");
    heartbeat.set_health(msg::HEALTH_STARTING, "waiting for the state");
    process::ServiceNotifier service;  // READY=1 at the first state, WATCHDOG=1 from this loop

    log::info("solving for ball at (", goal_x, ", ", goal_y, ") m: horizon ", mpc.horizon(), " s in ", mpc.steps(),
              " steps, ", config.ilqg.iterations, " iLQG iterations, prediction ",
              mpc.predictionEnabled() ? "on (fixed delay " + std::to_string(config.prediction.fixed_delay_s) +
                                            " s + the last solve)"
                                      : std::string("off"),
              mpc.warmStart() ? ", warm start" : "", "; schedule to ", gains_name,
              writer.took_over() ? " (taken over from a dead writer)" : "");

    mpc::FaultSchedule injected(faults);
    for (const mpc::Fault& f : injected.faults()) log::warn("fault injection armed: ", mpc::describe(f));
    std::vector<int> fired;
    fired.reserve(faults.size());
    // What nan-gains publishes in place of the gains (the nominal states stay).
    const std::vector<double> nan_gains(
        static_cast<std::size_t>(mpc.schedule().capacity()) * NU * (NX + 1),
        injected.empty() ? 0.0 : std::numeric_limits<double>::quiet_NaN());

    msg::MpcSettings settings_msg;
    mpc::MpcSettingsValues settings;
    msg::State state;
    msg::MpcStatus status;
    status.start_state().resize(NX);
    status.predicted_trajectory().reserve(static_cast<std::size_t>((mpc.schedule().capacity() + 1) * NX));
    Model::State x_new = Model::State::Zero();
    std::uint64_t new_stamp = 0, last_solved_stamp = 0;
    bool have_new = false;
    double last_solve_s = 0.0;
    std::uint64_t solves = 0, failures = 0, bad_states = 0;

    // Per-second statistics.
    std::vector<double> window_ms;
    window_ms.reserve(4096);
    std::uint64_t window_solves = 0, window_iterations = 0;
    std::uint64_t next_log_ns = process::now_ns() + kLogPeriodNs;
    double rate_hz = 0.0, median_ms = 0.0;

    const std::uint64_t loop_start_ns = process::now_ns();
    while (!ShutdownSignal::requested()) {
      std::uint64_t now = process::now_ns();
      const double t_s = static_cast<double>(now - loop_start_ns) * 1e-9;
      if (!injected.empty()) {
        injected.fired(t_s, fired);
        for (const int i : fired) {
          log::error("*** FAULT INJECTED: ", mpc::describe(injected.faults()[static_cast<std::size_t>(i)]), " at ",
                     t_s, " s ***");
        }
        if (injected.crash(t_s)) {
          log::error("*** FAULT INJECTED: crash: abort() now ***");
          std::abort();
        }
        if (const double end_s = injected.takeStall(t_s); end_s >= 0.0) {
          // As if hung: no solve, no heartbeat of the segment, no status, no log.
          sleep_interruptible(loop_start_ns + static_cast<std::uint64_t>(end_s * 1e9));
          log::error("*** FAULT INJECTED: stall over after ",
                     static_cast<double>(process::now_ns() - now) * 1e-9, " s ***");
          continue;
        }
      }

      // The newest settings, before the next solve.
      if (settings_reader.take_new(settings_msg)) {
        to_values(settings_msg, settings);
        const std::uint64_t a0 = process::now_ns();
        const mpc::SettingsResult r = mpc.apply(settings);
        const double apply_ms = static_cast<double>(process::now_ns() - a0) * 1e-6;
        if (r.applied) {
          log::info("settings version ", settings.version, " applied in ", apply_ms, " ms: horizon ",
                    mpc.horizon(), " s (", mpc.steps(), " steps), ",
                    settings.iterations == 0 ? std::string("iterations to convergence")
                                             : std::to_string(settings.iterations) + " iterations",
                    r.weights_changed ? ", new weights" : "", r.goal_changed ? ", new goal" : "", changes(r));
        } else {
          log::warn("settings version ", settings.version, " refused: ", r.error, "; keeping version ",
                    mpc.settingsVersion());
        }
        now = process::now_ns();
      }

      if (state_reader.take_new(state)) {
        if (state.x().size() != static_cast<std::size_t>(NX)) {
          if (bad_states++ == 0) log::warn("state with ", state.x().size(), " values, not ", NX, ": ignored");
        } else {
          Model::State x;
          for (int i = 0; i < NX; ++i) x[i] = state.x()[static_cast<std::size_t>(i)];
          mpc.feedState(state.stamp_ns(), x);
          // Participant up, segment mapped, a state to solve from: ready.
          service.ready("solving");
          if (state.stamp_ns() > last_solved_stamp) {
            x_new = x;
            new_stamp = state.stamp_ns();
            have_new = true;
          }
        }
      }

      const bool solving = have_new;
      if (solving) {
        have_new = false;
        last_solved_stamp = new_stamp;
        const double delta = mpc.predictionDelay(last_solve_s);
        const std::uint64_t t0 = process::now_ns();
        const mpc::SolveOutcome& o = mpc.solve(x_new, new_stamp, delta);
        std::uint64_t t1 = process::now_ns();
        const double slow = injected.slowFactor(t_s);
        if (slow > 1.0) {
          process::sleep_until(t1 + static_cast<std::uint64_t>((slow - 1.0) * static_cast<double>(t1 - t0)));
          t1 = process::now_ns();
        }
        const bool nan = o.success && injected.nanGains(t_s);
        if (o.success) {
          const mpc::BallbotSchedule& s = mpc.schedule();
          writer.publish(s.meta(), nan ? nan_gains.data() : s.gains(), s.states(), t1);
          t1 = process::now_ns();
          mpc.published(t1);
        } else {
          ++failures;
          log::warn("solve ", o.seq, " failed: ", o.message);
        }
        // The computation delay the next prediction assumes: solve and hand-over.
        last_solve_s = static_cast<double>(t1 - t0) * 1e-9;
        ++solves;
        fill_status(status, mpc, o, last_solve_s * 1e3);
        if (nan) status.message("fault injected: the published gains are NaN");
        mpc::PredictionError e;
        if (mpc.takePredictionError(e)) {
          status.prediction_for_seq(e.seq);
          status.prediction_error(e.error);
          status.prediction_error_without(e.error_without);
        }
        status_writer.write(status);
        if (window_ms.size() < window_ms.capacity()) window_ms.push_back(last_solve_s * 1e3);
        ++window_solves;
        window_iterations += static_cast<std::uint64_t>(o.result.iterations);
        now = process::now_ns();
      } else {
        writer.beat(now);
      }

      if (now >= next_log_ns) {
        const double window_s = static_cast<double>(now - next_log_ns + kLogPeriodNs) * 1e-9;
        rate_hz = static_cast<double>(window_solves) / window_s;
        median_ms = median(window_ms);
        if (window_solves > 0) {
          log::info(rate_hz, " solves/s, solve ", median_ms, " ms median, ",
                    static_cast<double>(window_iterations) / static_cast<double>(window_solves),
                    " iterations; delta ", mpc.outcome().delta_s * 1e3, " ms; ", solves, " solves, ", failures,
                    " failed");
          heartbeat.set_health(failures == 0 ? msg::HEALTH_OK : msg::HEALTH_DEGRADED, "solving");
        } else {
          heartbeat.set_health(solves == 0 ? msg::HEALTH_STARTING : msg::HEALTH_DEGRADED, "waiting for the state");
        }
        heartbeat.set_counter("solves", static_cast<double>(solves));
        heartbeat.set_counter("failures", static_cast<double>(failures));
        heartbeat.set_counter("rate_hz", rate_hz);
        heartbeat.set_counter("solve_ms_median", median_ms);
        window_ms.clear();
        window_solves = window_iterations = 0;
        next_log_ns = now + kLogPeriodNs;
      }
      heartbeat.maybe_publish(now);
      service.watchdog(now);  // a stall (or a hang in a solve) stops it
      if (!solving) process::sleep_until(now + kPollNs);  // after a solve, look again at once
    }
    service.stopping();
    log::info("stopping after ", solves, " solves (", failures, " failed)");
    heartbeat.set_health(msg::HEALTH_STOPPING, "stopped");
    heartbeat.maybe_publish(process::now_ns(), true);
  } catch (const std::exception& e) {
    log::error(e.what());
    return 1;
  }
  return 0;
}
