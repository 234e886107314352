#include "amc/experiment/runner.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <stdexcept>

#include "amc/rt_loop/ballbot_fallback.hpp"
#include "amc/shm/gain_schedule.hpp"
#include "amc/shm/hardware_port.hpp"

namespace amc::experiment {

namespace {

constexpr int NX = Model::nx, NU = Model::nu;
using Reader = shm::GainScheduleReader<NX, NU>;
using Loop = rt_loop::FeedbackLoop<NX, NU>;
using RtController = control::RtController<NX, NU>;

// Simulated CLOCK_MONOTONIC at the scenario's start: stamps of 0 mean "none"
// to the port and the schedule, so the clock starts well after 0.
constexpr std::uint64_t kClockStartNs = 1'000'000'000;
constexpr std::uint64_t kSupervisorPeriodNs = 2'000'000;  // amc-supervisor's loop
constexpr std::uint64_t kProgressEveryNs = 100'000'000;

std::uint64_t to_ns(double s) { return static_cast<std::uint64_t>(std::llround(s * 1e9)); }

monitor::ControlMode to_monitor(control::Mode m) {
  switch (m) {
    case control::Mode::mpc: return monitor::ControlMode::mpc;
    case control::Mode::lqr: return monitor::ControlMode::lqr;
    case control::Mode::hold: return monitor::ControlMode::hold;
  }
  return monitor::ControlMode::unknown;
}

control::Mode to_rt(supervisor::RequestedMode m) {
  switch (m) {
    case supervisor::RequestedMode::mpc: return control::Mode::mpc;
    case supervisor::RequestedMode::lqr: return control::Mode::lqr;
    case supervisor::RequestedMode::hold: return control::Mode::hold;
  }
  return control::Mode::lqr;
}

// A state on its way from the RT loop to the MPC and the supervisor.
struct Delivery {
  std::uint64_t at_ns;     // when it arrives
  std::uint64_t stamp_ns;  // when it was measured
  Model::State x;
};

// Settings as the supervisor published them, for the MPC to take.
struct PublishedSettings {
  std::uint64_t at_ns;
  mpc::MpcSettingsValues values;
};

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

ExperimentRunner::ExperimentRunner(const RunSetup& setup, const RunOptions& options)
    : setup_(setup), options_(options) {
  if (!(options.fixed_delay_s > 0.0) || !(options.fixed_delay_s <= 1.0))
    throw std::invalid_argument("the fixed computation delay must be in (0, 1] s");
  if (!(options.state_latency_s >= 0.0) || !(options.state_latency_s <= 1.0))
    throw std::invalid_argument("the state latency must be in [0, 1] s");
  if (!(setup.scenario.duration_s > 0.0)) throw std::invalid_argument("the scenario has no duration");
}

RunResult ExperimentRunner::run(RunObserver& observer, const std::function<void(double)>& progress) {
  const auto wall_start = std::chrono::steady_clock::now();
  const Model model(setup_.robot);
  const sim::Scenario& scenario = setup_.scenario;
  const bool use_mpc = options_.controller == Controller::mpc;

  // --- the plant -----------------------------------------------------------
  Model::State x0 = Model::State::Zero();
  if (!scenario.initial_state.empty()) {
    for (int i = 0; i < NX; ++i) x0[i] = scenario.initial_state[static_cast<std::size_t>(i)];
  }
  sim::BallbotSimulator sim(model, setup_.sim, x0);

  // --- the supervisor: a fixed-goal task holds the scenario's goal ---------
  supervisor::Task task = setup_.task;
  if (task.goal_kind == supervisor::Task::GoalKind::fixed) task.start_goal_m = scenario.goal_m;
  const supervisor::MpcLimits limits{setup_.mpc.step_length, setup_.mpc.max_horizon, NX, NU};
  supervisor::Adaptation adaptation(task, limits, setup_.supervisor.adaptation);
  supervisor::Watchdog watchdog(setup_.supervisor.watchdog);
  const Eigen::Vector2d goal0 = task.start_goal_m;

  // --- the RT loop ---------------------------------------------------------
  const rt_loop::RtLoopConfig& rt = setup_.rt_loop;
  const double clip_m = options_.controller == Controller::plain_lqr ? std::numeric_limits<double>::infinity()
                                                                     : rt.fallback_max_position_error_m;
  const Model::Input limit = Model::Input::Constant(setup_.robot.max_motor_torque);
  RtController controller(rt.controller, rt_loop::ballbot_lqr_fallback(model, setup_.mpc, goal0, rt.period_s(), clip_m),
                        -limit, limit);
  controller.request_mode(use_mpc ? control::Mode::mpc : control::Mode::lqr);
  const std::string port_name = options_.segment_prefix + "_port";
  const std::string gains_name = options_.segment_prefix + "_gains";
  shm::HardwarePort<NX, NU> robot_port(port_name, shm::HardwarePortBase::Side::robot);
  shm::HardwarePort<NX, NU> controller_port(port_name, shm::HardwarePortBase::Side::controller);
  rt_loop::ReaderHandover<Reader> schedules;
  Loop loop(controller, controller_port, schedules, rt.sensor_timeout_s);

  // --- the MPC -------------------------------------------------------------
  std::unique_ptr<mpc::MpcSolver> solver;
  std::unique_ptr<shm::GainScheduleWriter> writer;
  if (use_mpc) {
    solver = std::make_unique<mpc::MpcSolver>(model, setup_.mpc);
    solver->setGoal(goal0.x(), goal0.y());
    writer = std::make_unique<shm::GainScheduleWriter>(
        gains_name, shm::GainScheduleGeometry{NX, NU, static_cast<std::uint32_t>(solver->schedule().capacity())});
    schedules.offer(std::make_unique<Reader>(gains_name, rt.interpolation));
  }

  monitor::RunSummary summary({goal0, setup_.robot.ball_radius, setup_.sim.fall_tilt_rad});
  RunResult result;

  const std::uint64_t step_ns = to_ns(setup_.sim.step_s);
  const std::uint64_t tick_ns = to_ns(rt.period_s());
  const std::uint64_t latency_ns = to_ns(options_.state_latency_s);
  const std::uint64_t fixed_ns = to_ns(options_.fixed_delay_s);
  const std::uint64_t steps = static_cast<std::uint64_t>(std::llround(scenario.duration_s / setup_.sim.step_s));
  const std::uint64_t t0 = kClockStartNs;
  auto rel = [&](std::uint64_t t) { return t - t0; };

  std::deque<Delivery> to_supervisor, to_mpc;
  std::deque<PublishedSettings> settings_queue;
  Eigen::Vector2d fallback_goal = goal0;
  std::uint64_t task_start_ns = 0;

  // The MPC's state between events.
  bool busy = false;
  std::uint64_t free_ns = t0, done_ns = 0, last_solved_stamp = 0;
  double last_compute_s = 0.0;
  SolveRecord record;
  std::vector<double> compute_s, wall_s;
  compute_s.reserve(static_cast<std::size_t>(scenario.duration_s * 400));
  wall_s.reserve(compute_s.capacity());

  auto publish_settings = [&](std::uint64_t at) {
    const supervisor::MpcSettingsValues& v = adaptation.settings();
    observer.on_settings(rel(at), v, adaptation.wanted_horizon_s());
    summary.set_goal(v.goal_m);
    // amc-rt-loop re-targets its LQR fallback to the settings' goal.
    if ((v.goal_m - fallback_goal).norm() >= 1e-4) {
      controller.set_fallback_goal(rt_loop::ballbot_goal_state(model, v.goal_m));
      fallback_goal = v.goal_m;
    }
    if (!use_mpc) return;
    PublishedSettings p;
    p.at_ns = at;
    Model::State goal = Model::State::Zero();
    model.setBallPosition(goal, v.goal_m);
    p.values.version = v.version;
    p.values.horizon_s = v.horizon_s;
    p.values.goal_state.assign(std::span<const double>(goal.data(), NX));
    p.values.state_weight_scales.assign(v.state_weight_scales);
    p.values.input_weight_scales.assign(v.input_weight_scales);
    p.values.terminal_weight_scales.assign(v.terminal_weight_scales);
    p.values.iterations = v.iterations;
    settings_queue.push_back(std::move(p));
  };

  // The supervisor's side of each state that has arrived by t.
  auto supervise = [&](std::uint64_t t) {
    while (!to_supervisor.empty() && to_supervisor.front().at_ns <= t) {
      const Delivery& d = to_supervisor.front();
      if (task_start_ns == 0) task_start_ns = d.stamp_ns;
      const double t_task = static_cast<double>(d.stamp_ns - task_start_ns) * 1e-9;
      if (adaptation.update(t_task, model.ballPosition(d.x))) publish_settings(d.at_ns);
      to_supervisor.pop_front();
    }
  };

  auto finish_solve = [&]() {
    mpc::MpcSolver& m = *solver;
    const mpc::SolveOutcome& o = m.outcome();
    if (o.success) {
      const mpc::BallbotSchedule& s = m.schedule();
      writer->publish(s.meta(), s.gains(), s.states(), done_ns);
      m.published(done_ns);
    }
    record.published_ns = rel(done_ns);
    mpc::PredictionError e;
    record.has_prediction_error = m.takePredictionError(e);
    if (record.has_prediction_error) {
      record.prediction_for_seq = e.seq;
      record.prediction_error = e.error;
      record.prediction_error_without = e.error_without;
    }
    watchdog.on_mpc_status(done_ns, {o.seq, o.success, o.result.cost, record.compute_s * 1e3, o.message});
    summary.on_mpc_status(done_ns, o.seq, o.success, record.compute_s * 1e3, m.horizon(),
                          record.has_prediction_error ? e.seq : 0, e.error, e.error_without);
    observer.on_solve(record, m);
    busy = false;
    free_ns = done_ns;
  };

  // The MPC up to time t: finish what is due, start what can start.
  auto run_mpc = [&](std::uint64_t t) {
    mpc::MpcSolver& m = *solver;
    for (;;) {
      if (busy) {
        if (done_ns > t) return;
        finish_solve();
      }
      if (to_mpc.empty() || std::max(free_ns, to_mpc.front().at_ns) > t) {
        writer->beat(t);  // idle: amc-mpc beats the segment between solves
        return;
      }
      const std::uint64_t begin = std::max(free_ns, to_mpc.front().at_ns);
      // The newest state there at `begin` (amc-mpc's reader keeps only the newest).
      while (to_mpc.size() > 1 && to_mpc[1].at_ns <= begin) to_mpc.pop_front();
      const Delivery d = to_mpc.front();
      to_mpc.pop_front();
      m.feedState(d.stamp_ns, d.x);
      if (d.stamp_ns <= last_solved_stamp) continue;
      last_solved_stamp = d.stamp_ns;
      // The newest settings published by then, before the solve.
      bool have_settings = false;
      PublishedSettings newest;
      while (!settings_queue.empty() && settings_queue.front().at_ns <= begin) {
        newest = std::move(settings_queue.front());
        settings_queue.pop_front();
        have_settings = true;
      }
      if (have_settings && !m.apply(newest.values).applied) ++result.settings_refused;

      const double delta = m.predictionDelay(last_compute_s);
      const auto w0 = std::chrono::steady_clock::now();
      const mpc::SolveOutcome& o = m.solve(d.x, d.stamp_ns, delta);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      const std::uint64_t compute = options_.delay == DelayModel::fixed ? fixed_ns : std::max<std::uint64_t>(1, to_ns(wall));
      last_compute_s = static_cast<double>(compute) * 1e-9;
      compute_s.push_back(last_compute_s);
      wall_s.push_back(wall);

      record = SolveRecord{};
      record.measured_ns = rel(d.stamp_ns);
      record.began_ns = rel(begin);
      record.start_ns = rel(o.start_ns);
      record.seq = o.seq;
      record.success = o.success;
      record.message = o.message;
      record.iterations = o.result.iterations;
      record.cost = o.result.cost;
      record.horizon_s = m.horizon();
      record.steps = m.steps();
      record.settings_version = m.settingsVersion();
      record.delta_s = o.delta_s;
      record.compute_s = last_compute_s;
      record.wall_s = wall;
      busy = true;
      done_ns = begin + compute;
    }
  };

  robot_port.write_state(t0, sim.state());
  std::size_t next_push = 0;
  std::uint64_t next_progress = 0;
  double last_far_s = 0.0;  // the last tick at which the ball was beyond kSettledWithin_m of the final goal
  bool ever_outside = false;
  std::uint64_t k = 0;
  for (; k < steps; ++k) {
    const std::uint64_t t = t0 + k * step_ns;
    const double t_s = static_cast<double>(k * step_ns) * 1e-9;

    // amc-sim: the torque for [t, t + step], the pushes due.
    Model::Input u;
    std::uint64_t u_stamp = 0;
    if (robot_port.read_command(u, u_stamp) != shm::PortRead::none) sim.set_torque(u);
    while (next_push < scenario.pushes.size() && scenario.pushes[next_push].time_s <= t_s + 1e-9) {
      const sim::PushEvent& p = scenario.pushes[next_push++];
      sim.push(p);
      observer.on_push(rel(t), p);
    }

    // amc-supervisor and amc-mpc: everything that has happened by t.
    supervise(t);
    if (use_mpc) {
      run_mpc(t);
      if ((t - t0) % kSupervisorPeriodNs == 0) {
        watchdog.tick(t);
        supervisor::RequestedMode mode;
        std::string reason;
        if (watchdog.take_change(mode, reason)) {
          controller.request_mode(to_rt(mode));
          ++result.mode_requests;
          observer.on_mode_request(rel(t), mode, reason);
        }
      }
    }

    // amc-rt-loop's tick.
    if ((t - t0) % tick_ns == 0) {
      const TickRecord r = loop.tick(t);
      const Model::State& x = sim.state();
      observer.on_tick(rel(t), x, r);
      summary.on_true_state(t, x.data(), NX);
      summary.on_applied_input(t, to_monitor(r.mode), r.u, NU);
      if (r.state_stamp_ns != 0) {
        Delivery d{t + latency_ns, r.state_stamp_ns, Model::State::Zero()};
        for (int i = 0; i < NX; ++i) d.x[i] = r.x[i];
        to_supervisor.push_back(d);
        if (use_mpc) to_mpc.push_back(d);
      }
      const double far = (model.ballPosition(x) - adaptation.settings().goal_m).norm();
      if (far > kSettledWithin_m) {
        last_far_s = t_s;
        ever_outside = true;
      }
    }

    sim.step();
    // Fallen (beyond sim.toml's fall_tilt_rad): what follows is no robot any more.
    if (sim.fallen() || !sim.state().allFinite()) {
      ++k;
      break;
    }
    robot_port.write_state(t + step_ns, sim.state());

    if (progress && k * step_ns >= next_progress) {
      progress(t_s);
      next_progress += kProgressEveryNs;
    }
  }
  const std::uint64_t end = t0 + k * step_ns;
  if (progress) progress(static_cast<double>(k * step_ns) * 1e-9);

  if (sim.state().allFinite()) summary.on_true_state(end, sim.state().data(), NX);
  result.summary = summary.summary(end);
  result.simulated_s = static_cast<double>(k * step_ns) * 1e-9;
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  result.speed_factor = result.wall_s > 0 ? result.simulated_s / result.wall_s : 0.0;
  result.fell = sim.fallen() || !sim.state().allFinite();
  // Settled from the tick after the last one outside, unless that was the run's last.
  const double settled_from = ever_outside ? last_far_s + rt.period_s() : 0.0;
  result.settle_s = !result.fell && settled_from < result.simulated_s - 1e-9 ? settled_from : -1.0;
  result.compute_s_median = median_of(compute_s);
  result.solve_wall_s_median = median_of(wall_s);
  result.final_goal_m = adaptation.settings().goal_m;
  return result;
}

}  // namespace amc::experiment
