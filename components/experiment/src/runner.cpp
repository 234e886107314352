#include "amc/experiment/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include "amc/common/statistics.hpp"
#include "amc/estimator/estimator_node.hpp"
#include "amc/mpc/mpc_node.hpp"
#include "amc/rt_loop/rt_loop_node.hpp"
#include "amc/shm/gain_schedule.hpp"
#include "amc/shm/hardware_port.hpp"
#include "amc/sim/mujoco_plant.hpp"
#include "amc/sim/plant.hpp"
#include "amc/sim/sim_node.hpp"
#include "amc/supervisor/supervisor_node.hpp"

namespace amc::experiment {

namespace {

constexpr std::uint64_t kSupervisorPeriodNs = 2'000'000;  // amc-supervisor's loop
constexpr std::uint64_t kProgressEveryNs = 100'000'000;

std::uint64_t to_ns(double s) { return static_cast<std::uint64_t>(std::llround(s * 1e9)); }

// A message on its way to a node: it arrives at at_ns.
template <class Msg>
struct InFlight {
  std::uint64_t at_ns;
  Msg msg;
};

// The estimator node of a robot with estimated parameters; nothing for the others.
template <class R>
struct EstimatorOf {
  using type = std::nullptr_t;
};
template <robots::EstimableRobot R>
struct EstimatorOf<R> {
  using type = estimator::EstimatorNode<R>;
};

// What the runner records of an update.
template <robots::EstimableRobot R>
EstimateRecord estimate_record(const estimator::EstimatorNode<R>& node) {
  const auto& r = node.result();
  EstimateRecord e;
  e.proposed = r.proposed;
  e.version = r.version;
  for (std::size_t i = 0; i < r.values.size(); ++i) {
    e.names.push_back(R::estimated_parameter_names[i]);
    e.units.push_back(R::estimated_parameter_units[i]);
    e.values.push_back(r.values[i]);
    e.std_devs.push_back(r.std_dev[i]);
    e.in_force.push_back(node.estimator().proposed_values()[i]);
  }
  e.holdout_rms = r.holdout_rms;
  e.holdout_rms_nominal = r.holdout_rms_nominal;
  e.fit_transitions = r.fit_transitions;
  e.dropped_samples = r.non_finite_samples + r.frozen_samples;
  e.outliers = r.outliers;
  e.reason = std::string(r.reason.view());
  if (!r.dropped.empty()) e.reason += "; dropped " + std::string(r.dropped.view());
  return e;
}

template <robots::Robot R>
RunResult run_robot(const R& robot, const RunSetup& setup, const RunOptions& options, RunObserver& observer,
                    const std::function<void(double)>& progress) {
  constexpr int nx = R::Model::nx, nu = R::Model::nu;
  using RtNode = rt_loop::RtLoopNode<R>;
  const auto wall_start = std::chrono::steady_clock::now();
  const sim::Scenario& scenario = setup.scenario;
  const bool use_mpc = options.controller == Controller::mpc;
  const std::uint64_t t0 = ExperimentRunner::kClockStartNs;
  observer.on_start(t0, setup.robot);

  // --- the plant: the plant file's robot, the robot file's by default -------
  const R plant_robot = sim::load_plant(robot, setup.plant_robot_file);
  sim::SimNode<R> plant(plant_robot, setup.sim, scenario,
                        sim::make_plant_engine(setup.plant_engine, plant_robot,
                                               setup.plant_robot_file.empty() ? setup.robot_file : setup.plant_robot_file,
                                               setup.sim.step_s));
  auto& sim = plant.sim();

  // --- the supervisor: a fixed-goal task holds the scenario's goal ---------
  supervisor::Task task = setup.task;
  if (task.goal_kind == supervisor::Task::GoalKind::fixed) task.start_goal_m = scenario.goal_m;
  const supervisor::MpcLimits limits{setup.mpc.step_length, setup.mpc.max_horizon, nx, nu, R::task_dim};
  supervisor::SupervisorNode supervisor(*setup.robot, limits, setup.supervisor, task,
                                        [](log::Level, const std::string&) {});
  const robots::TaskPoint goal0 = supervisor.goal();

  // --- the RT loop ---------------------------------------------------------
  rt_loop::RtLoopConfig rt = setup.rt_loop;
  if (options.controller == Controller::plain_lqr) rt.fallback_max_position_error_m = std::numeric_limits<double>::infinity();
  const std::string port_name = options.segment_prefix + "_port";
  const std::string gains_name = options.segment_prefix + "_gains";
  shm::HardwarePort<nx, nu> robot_port(port_name, shm::HardwarePortBase::Side::robot);
  shm::HardwarePort<nx, nu> controller_port(port_name, shm::HardwarePortBase::Side::controller);
  rt_loop::ReaderHandover<typename RtNode::Reader> schedules;
  RtNode rt_node(robot, rt, setup.mpc, goal0, controller_port, schedules);
  rt_node.request_mode(use_mpc ? ControlMode::mpc : ControlMode::lqr);

  // --- the MPC -------------------------------------------------------------
  std::unique_ptr<mpc::MpcNode<R>> mpc_node;
  std::unique_ptr<shm::GainScheduleWriter> writer;
  if (use_mpc) {
    mpc_node = std::make_unique<mpc::MpcNode<R>>(robot, setup.mpc, goal0);
    writer = std::make_unique<shm::GainScheduleWriter>(
        gains_name, shm::GainScheduleGeometry{nx, nu, static_cast<std::uint32_t>(mpc_node->schedule().capacity())});
    schedules.offer(std::make_unique<typename RtNode::Reader>(gains_name, rt.interpolation));
  }

  // --- the estimator -------------------------------------------------------
  constexpr bool estimable = robots::EstimableRobot<R>;
  std::optional<typename EstimatorOf<R>::type> estimator_node;
  estimator::InputCorruption corruption(options.estimator_corruption);
  msg::State corrupted_state;
  std::uint64_t update_ns = 0;
  if constexpr (estimable) {
    if (options.estimation) {
      estimator_node.emplace(robot, setup.estimator);
      update_ns = to_ns(setup.estimator.update_period_s);
    }
  }

  monitor::RunSummary summary({setup.robot, goal0, setup.sim.fall_tilt_rad});
  RunResult result;
  result.plant = sim.describe_plant();
  if constexpr (estimable) {
    result.estimation = estimator_node.has_value();
    for (const double v : plant_robot.estimated_parameters()) result.plant_parameters.push_back(v);
    // Until the first update (and without the estimator): the robot file's values in force.
    EstimateRecord& e = result.last_estimate;
    const auto nominal = robot.estimated_parameters();
    for (std::size_t i = 0; i < nominal.size(); ++i) {
      e.names.push_back(R::estimated_parameter_names[i]);
      e.units.push_back(R::estimated_parameter_units[i]);
      e.values.push_back(std::numeric_limits<double>::quiet_NaN());
      e.std_devs.push_back(std::numeric_limits<double>::quiet_NaN());
      e.in_force.push_back(nominal[i]);
    }
    e.reason = estimator_node ? "no update yet" : "estimation off";
  }
  const std::uint64_t step_ns = to_ns(setup.sim.step_s);
  const std::uint64_t tick_ns = to_ns(rt.period_s());
  const std::uint64_t latency_ns = to_ns(options.state_latency_s);
  const std::uint64_t fixed_ns = to_ns(options.fixed_delay_s);
  const auto steps = static_cast<std::uint64_t>(std::llround(scenario.duration_s / setup.sim.step_s));

  std::deque<InFlight<msg::State>> to_supervisor, to_mpc, states_to_estimator;
  std::deque<InFlight<msg::AppliedInput>> inputs_to_estimator;
  std::deque<InFlight<msg::MpcSettings>> settings_queue;
  std::deque<InFlight<msg::ModelEstimate>> estimates_to_rt, estimates_to_mpc, estimates_to_supervisor;
  msg::ModelEstimate estimate_out;
  // The MPC's state between events.
  bool busy = false;
  std::uint64_t free_ns = t0, done_ns = 0;
  SolveRecord record;
  std::vector<double> compute_s, wall_s;
  compute_s.reserve(static_cast<std::size_t>(scenario.duration_s * 400));
  wall_s.reserve(compute_s.capacity());
  msg::MpcStatus status;
  msg::ModeCommand mode_out;
  msg::State state_msg, true_state;
  msg::AppliedInput input_msg;
  std::optional<typename RtNode::ModeChange> change;
  msg::MpcSettings newest_settings;
  std::vector<double> first_gain(static_cast<std::size_t>(nu * (nx + 1)));

  // The supervisor's side of each state that has arrived by t; its settings
  // reach the RT loop (amc-rt-loop reads them) and the MPC.
  auto supervise = [&](std::uint64_t t) {
    while (!to_supervisor.empty() && to_supervisor.front().at_ns <= t) {
      const InFlight<msg::State>& d = to_supervisor.front();
      if (supervisor.on_state(d.msg)) {
        const msg::MpcSettings& s = supervisor.settings_message();
        observer.on_settings(d.at_ns, s, supervisor.adaptation().wanted_horizon_s());
        summary.set_goal(supervisor.goal());
        rt_node.on_settings(s);
        if (use_mpc) settings_queue.push_back({d.at_ns, s});
      }
      to_supervisor.pop_front();
    }
  };

  auto finish_solve = [&]() {
    mpc::MpcNode<R>& m = *mpc_node;
    const auto& o = m.solver().outcome();
    if (o.success) {
      const auto& s = m.schedule();
      writer->publish(s.meta(), s.gains(), s.states(), done_ns);
      const auto G = s.gain(0);
      for (int i = 0; i < nu; ++i)
        for (int j = 0; j <= nx; ++j) first_gain[static_cast<std::size_t>(i * (nx + 1) + j)] = G(i, j);
    }
    m.finish(done_ns, record.compute_s, status);
    status.stamp_ns(done_ns);
    record.published_ns = done_ns;
    supervisor.on_mpc_status(done_ns, status);
    summary.on_mpc_status(done_ns, status.solve_seq(), status.success(), status.solve_time_ms(), status.horizon_s(),
                          status.prediction_for_seq(), status.prediction_error(), status.prediction_error_without());
    observer.on_solve(record, status, o.success ? std::span<const double>(first_gain) : std::span<const double>());
    busy = false;
    free_ns = done_ns;
  };

  // The MPC up to time t: finish what is due, start what can start.
  auto run_mpc = [&](std::uint64_t t) {
    mpc::MpcNode<R>& m = *mpc_node;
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
      // The newest state there at `begin` (amc-mpc's reader keeps only the
      // newest); the newest settings published by then, before the solve.
      while (to_mpc.size() > 1 && to_mpc[1].at_ns <= begin) to_mpc.pop_front();
      m.on_state(to_mpc.front().msg);
      to_mpc.pop_front();
      bool have_settings = false;
      while (!settings_queue.empty() && settings_queue.front().at_ns <= begin) {
        have_settings = true;
        newest_settings = std::move(settings_queue.front().msg);
        settings_queue.pop_front();
      }
      if (have_settings && !m.on_settings(newest_settings).applied) ++result.settings_refused;
      if constexpr (estimable) {
        while (!estimates_to_mpc.empty() && estimates_to_mpc.front().at_ns <= begin) {
          ++(m.on_model_estimate(estimates_to_mpc.front().msg).applied ? result.estimates_applied
                                                                        : result.estimates_refused);
          estimates_to_mpc.pop_front();
        }
      }
      if (!m.ready()) continue;
      const auto w0 = std::chrono::steady_clock::now();
      m.solve();
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      const std::uint64_t compute = options.delay == DelayModel::fixed ? fixed_ns : std::max<std::uint64_t>(1, to_ns(wall));
      compute_s.push_back(static_cast<double>(compute) * 1e-9);
      wall_s.push_back(wall);
      record = SolveRecord{begin, 0, static_cast<double>(compute) * 1e-9, wall};
      busy = true;
      done_ns = begin + compute;
    }
  };
  robot_port.write_state(t0, sim.state());
  std::uint64_t next_progress = 0;
  double last_far_s = 0.0;  // the last tick at which the robot was beyond kSettledWithin_m of the final goal
  bool ever_outside = false;
  std::uint64_t k = 0;
  for (; k < steps; ++k) {
    const std::uint64_t t = t0 + k * step_ns;
    const double t_s = static_cast<double>(k * step_ns) * 1e-9;

    // amc-sim: the input for [t, t + step], the pushes due.
    typename R::Model::Input u;
    std::uint64_t u_stamp = 0;
    if (robot_port.read_command(u, u_stamp) != shm::PortRead::none) sim.set_torque(u);
    std::string what;
    while (const sim::PushEvent* p = plant.next_due_push()) {
      if (!plant.apply(*p, what)) throw std::runtime_error("scenario push " + what);
      observer.on_push(t, *p);
    }

    // amc-estimator: the samples that have arrived by t; an update when due.
    if constexpr (estimable) {
      if (estimator_node) {
        while (!states_to_estimator.empty() && states_to_estimator.front().at_ns <= t) {
          estimator_node->on_state(states_to_estimator.front().msg);
          states_to_estimator.pop_front();
        }
        while (!inputs_to_estimator.empty() && inputs_to_estimator.front().at_ns <= t) {
          estimator_node->on_applied_input(inputs_to_estimator.front().msg);
          inputs_to_estimator.pop_front();
        }
        if (t > t0 && (t - t0) % update_ns == 0) {
          const bool proposed = estimator_node->update(estimate_out);
          result.last_estimate = estimate_record(*estimator_node);
          observer.on_estimate(t, result.last_estimate);
          if (proposed) {
            estimate_out.stamp_ns(t);
            estimates_to_rt.push_back({t + latency_ns, estimate_out});
            estimates_to_supervisor.push_back({t + latency_ns, estimate_out});
            if (use_mpc) estimates_to_mpc.push_back({t + latency_ns, estimate_out});
          }
        }
      }
      // amc-supervisor: the equilibrium its tilt is measured from.
      while (!estimates_to_supervisor.empty() && estimates_to_supervisor.front().at_ns <= t) {
        std::string text;
        supervisor.on_model_estimate(estimates_to_supervisor.front().msg, text);
        estimates_to_supervisor.pop_front();
      }
      // amc-rt-loop's non-RT thread: a new estimate for the fallback.
      while (!estimates_to_rt.empty() && estimates_to_rt.front().at_ns <= t) {
        ++(rt_node.on_model_estimate(estimates_to_rt.front().msg).applied ? result.estimates_applied
                                                                           : result.estimates_refused);
        estimates_to_rt.pop_front();
      }
    }

    // amc-supervisor and amc-mpc: everything that has happened by t.
    supervise(t);
    if (use_mpc) {
      run_mpc(t);
      if ((t - t0) % kSupervisorPeriodNs == 0 && supervisor.tick(t, mode_out)) {
        rt_node.on_mode_command(mode_out);
        ++result.mode_requests;
        if (const auto mode = dds::from_message(mode_out.mode())) observer.on_mode_request(t, *mode, mode_out.reason().c_str());
      }
    }

    // amc-rt-loop's tick, and what its publishing thread makes of it.
    if ((t - t0) % tick_ns == 0) {
      typename RtNode::Record r = rt_node.tick(t);
      const bool has_state = rt_node.on_record(r, state_msg, input_msg, change);
      plant.true_state(t, true_state);
      observer.on_tick(true_state, input_msg);
      summary.on_true_state(t, true_state.x());
      summary.on_applied_input(t, dds::from_message(input_msg.mode()), input_msg.u(), input_msg.saturated());
      if (has_state) {
        to_supervisor.push_back({t + latency_ns, state_msg});
        if (use_mpc) to_mpc.push_back({t + latency_ns, state_msg});
        if (estimator_node) {
          corrupted_state = state_msg;
          if (!corruption.empty()) corruption.apply(t_s, corrupted_state.x());
          states_to_estimator.push_back({t + latency_ns, corrupted_state});
        }
      }
      if (estimator_node) inputs_to_estimator.push_back({t + latency_ns, input_msg});
      if (robots::distance(robot.task_position(sim.state()), supervisor.goal()) > ExperimentRunner::kSettledWithin_m) {
        last_far_s = t_s;
        ever_outside = true;
      }
    }

    sim.step();
    // Fallen: what follows is no robot any more.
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
  if (sim.state().allFinite()) {
    plant.true_state(end, true_state);
    summary.on_true_state(end, true_state.x());
  }
  result.summary = summary.summary(end);
  result.simulated_s = static_cast<double>(k * step_ns) * 1e-9;
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  result.speed_factor = result.wall_s > 0 ? result.simulated_s / result.wall_s : 0.0;
  result.fell = sim.fallen() || !sim.state().allFinite();
  // Settled from the tick after the last one outside, unless that was the run's last.
  const double settled_from = ever_outside ? last_far_s + rt.period_s() : 0.0;
  result.settle_s = !result.fell && settled_from < result.simulated_s - 1e-9 ? settled_from : -1.0;
  result.compute_s_median = median(compute_s);
  result.solve_wall_s_median = median(wall_s);
  result.final_goal = supervisor.goal();
  return result;
}

}  // namespace

RunSetup load_run_setup(const ExperimentFile& file, const std::filesystem::path& task_file) {
  RunSetup s;
  s.robot_file = file.robot_file;
  s.robot = file.robot;
  s.plant_robot_file = file.plant_robot_file;
  sim::check_plant_kind(s.robot->kind(), s.plant_robot_file);
  s.scenario = file.scenario;
  s.sim = sim::load_sim_config(file.sim_file);
  s.rt_loop = rt_loop::load_rt_loop_config(file.rt_loop_file);
  s.mpc = optcon::load_mpc_config(file.mpc_file, s.robot->nx(), s.robot->nu());
  s.supervisor = supervisor::load_supervisor_config(file.supervisor_file);
  s.estimator_file = file.estimator_file;
  if (!s.estimator_file.empty()) s.estimator = estimator::load_estimator_settings(s.estimator_file);
  const supervisor::MpcLimits limits{s.mpc.step_length, s.mpc.max_horizon, s.robot->nx(), s.robot->nu(),
                                     s.robot->task_dim()};
  s.task = supervisor::load_task(task_file.empty() ? file.task_file : task_file, limits);
  return s;
}

ExperimentRunner::ExperimentRunner(const RunSetup& setup, const RunOptions& options)
    : setup_(setup), options_(options) {
  if (!(options.fixed_delay_s > 0.0) || !(options.fixed_delay_s <= 1.0))
    throw std::invalid_argument("the fixed computation delay must be in (0, 1] s");
  if (!(options.state_latency_s >= 0.0) || !(options.state_latency_s <= 1.0))
    throw std::invalid_argument("the state latency must be in [0, 1] s");
  if (!(setup.scenario.duration_s > 0.0)) throw std::invalid_argument("the scenario has no duration");
  if (!setup.robot) throw std::invalid_argument("the run has no robot");
  // A MuJoCo plant needs its MJCF file: refused here, before any run starts.
  if (setup.plant_engine == sim::PlantEngineKind::mujoco) {
    sim::mujoco_model_file(setup.plant_robot_file.empty() ? setup.robot_file : setup.plant_robot_file);
  }
}

RunResult ExperimentRunner::run(RunObserver& observer, const std::function<void(double)>& progress) {
  return robots::with_robot(setup_.robot_file, [&](const auto& robot) {
    return run_robot(robot, setup_, options_, observer, progress);
  });
}

}  // namespace amc::experiment
