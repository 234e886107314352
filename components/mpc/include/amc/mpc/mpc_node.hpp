// The MPC component as a node: MpcSolver with what surrounds it in the
// running system, between messages and the solver, and nothing of a
// transport or a clock. amc-mpc drives it over DDS and shared memory on the
// wall clock; amc-experiment drives the same node in process on a simulated
// clock, so the two cannot drift apart.
//
//   node.on_settings(msg)         newest MpcSettings: applied before the next solve
//   node.on_model_estimate(msg)   a new estimate of the robot's parameters: its
//                                 model, predictor and goal, before the next solve
//   node.on_state(msg)            every measured state (prediction errors; the newest is solved from)
//   node.on_link_status(msg)      an RT loop on another host measured the link: the delay predicted
//   if (node.ready()) {
//     const auto& o = node.solve();               // settings, prediction, iLQG
//     if (o.success) writer.publish(node.schedule() ...);   // the caller's hand-over
//     node.finish(published_ns, compute_s, status_msg);     // status of that solve
//   }
//   node.report(window_s)         once a second: the window's figures, for
//                                 describe(report) (a log line) and health(report) (the heartbeat)
//
// Everything is sized at construction; on_state, solve and finish allocate
// nothing (the status message's trajectory is reserved for max_horizon).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "amc/common/log.hpp"
#include "amc/common/statistics.hpp"
#include "amc/dds/component_health.hpp"
#include "amc/dds/convert.hpp"
#include "amc/dds/types.hpp"
#include "amc/estimator/model_estimate_message.hpp"
#include "amc/mpc/mpc_solver.hpp"
#include "amc/optcon/mpc_config.hpp"
#include "amc/robots/robot.hpp"

namespace amc::mpc {

template <robots::Robot R>
class MpcNode {
 public:
  using Solver = MpcSolver<R>;
  using State = typename Solver::State;
  using SolveOutcome = typename Solver::SolveOutcome;
  static constexpr int nx = Solver::nx;
  static constexpr int nu = Solver::nu;

  MpcNode(const R& robot, const optcon::MpcConfig& config, const robots::TaskPoint& goal)
      : solver_(robot, config) {
    solver_.set_goal(goal);
    status_trajectory_capacity_ = static_cast<std::size_t>((solver_.schedule().capacity() + 1) * nx);
    window_ms_.reserve(4096);
  }

  Solver& solver() { return solver_; }
  const Solver& solver() const { return solver_; }
  const typename Solver::ScheduleType& schedule() const { return solver_.schedule(); }

  // --- inputs --------------------------------------------------------------
  // Applied at once (between solves); the result says what changed or why not.
  SettingsResult on_settings(const msg::MpcSettings& m) {
    settings_.version = m.version();
    settings_.horizon_s = m.horizon_s();
    settings_.goal_state.assign(std::span<const double>(m.goal_state()));
    settings_.state_weight_scales.assign(std::span<const double>(m.state_weight_scales()));
    settings_.input_weight_scales.assign(std::span<const double>(m.input_weight_scales()));
    settings_.terminal_weight_scales.assign(std::span<const double>(m.terminal_weight_scales()));
    settings_.terminal_cost_to_go = m.terminal_cost_to_go();
    settings_.iterations = m.iterations();
    settings_.max_solve_time_s = m.max_solve_time_s();
    return solver_.apply(settings_);
  }
  const typename Solver::Settings& last_settings() const { return settings_; }
  // The log line of on_settings' result: what the settings changed, or why
  // they were refused and which version stays in force.
  std::string describe(const SettingsResult& r) const {
    if (!r.applied) {
      return log::text("settings version ", settings_.version, " refused: ", r.error, "; keeping version ",
                       solver_.settings_version());
    }
    const char* lqr = r.lqr_recomputed   ? "; initial LQR recomputed (Riccati)"
                      : r.lqr_retargeted ? "; initial LQR re-targeted"
                                         : "";
    return log::text("settings version ", settings_.version, " applied: horizon ", solver_.horizon(), " s",
                     solver_.terminal_cost_to_go() > 0.0 ? log::text(", terminal cost-to-go ", solver_.terminal_cost_to_go())
                                                          : std::string(),
                     r.goal_changed ? ", new goal" : "", r.weights_changed ? ", new weights" : "",
                     r.iterations_changed ? describe_iterations() : std::string(), lqr);
  }

  // A ModelEstimate (robots that have estimated parameters): the robot file's
  // robot with its values becomes the solve's model, the predictor's and the
  // goal's (MpcSolver::set_robot), at once, between solves. Refused, and
  // nothing changes, for parameters that are not the robot's or leave its
  // bounds, or when no LQR exists about the new goal; `text` is the log line.
  using ModelResult = estimator::ModelApplied;
  ModelResult on_model_estimate(const msg::ModelEstimate& m)
    requires robots::EstimableRobot<R>
  {
    ModelResult r;
    std::string why;
    const std::optional<R> robot = estimator::robot_from_message(solver_.configured_robot(), m, why);
    if (!robot) {
      r.text = why + log::text("; keeping ", describe_model_version());
      return r;
    }
    try {
      solver_.set_robot(*robot);
    } catch (const std::runtime_error& e) {
      r.text = log::text("model estimate version ", m.version(), " refused: ", e.what(), "; keeping ",
                         describe_model_version());
      return r;
    }
    model_version_ = m.version();
    r.applied = true;
    r.text = log::text("model estimate version ", m.version(), " applied: ",
                       estimator::describe_values<R>(m.values().data(), m.std_devs().size() == m.values().size()
                                                                             ? m.std_devs().data()
                                                                             : nullptr));
    return r;
  }
  // The estimate in force; 0: the robot file's parameters.
  std::uint64_t model_version() const { return model_version_; }

  // The robot side of a schedule link reported its window: the state's and
  // the schedule's transit (the median of arrival - measured stamp - compute
  // time, all on the robot's clock but the duration) becomes the
  // communication part of delta, in place of fixed_delay_s. False (nothing
  // changes) for a window without schedules or a figure outside [0, 1] s.
  bool on_link_status(const msg::ScheduleLinkStatus& m) {
    const double transit = m.transit_s_p50();
    if (m.arrival_rate_hz() <= 0.0 || !(transit >= 0.0 && transit <= 1.0)) return false;
    solver_.set_communication_delay(transit);
    return true;
  }

  // A measured state: false (ignored) when it has another dimension.
  bool on_state(const msg::State& m) {
    State x;
    if (!dds::from_message(m, x)) {
      ++bad_states_;
      return false;
    }
    solver_.feed_state(m.stamp_ns(), x);
    if (m.stamp_ns() > last_solved_stamp_) {
      x_new_ = x;
      new_stamp_ = m.stamp_ns();
      have_new_ = true;
    }
    return true;
  }
  std::uint64_t bad_states() const { return bad_states_; }

  // --- one solve -----------------------------------------------------------
  // A state newer than the last one solved is there.
  bool ready() const { return have_new_; }
  // Predicts the newest state over delta (the fixed delay plus the last
  // solve's computation time) and solves from there.
  const SolveOutcome& solve() {
    have_new_ = false;
    last_solved_stamp_ = new_stamp_;
    return solver_.solve(x_new_, new_stamp_, solver_.prediction_delay(last_compute_s_));
  }
  // The solve's schedule reached the RT loop at published_ns (when it
  // succeeded) after compute_s of computation and hand-over, the delay the
  // next prediction assumes. Fills the solve's status message.
  void finish(std::uint64_t published_ns, double compute_s, msg::MpcStatus& status) {
    const SolveOutcome& o = solver_.outcome();
    if (o.success) solver_.published(published_ns);
    last_compute_s_ = compute_s;
    ++solves_;
    if (!o.success) ++failures_;
    if (window_ms_.size() < window_ms_.capacity()) window_ms_.push_back(compute_s * 1e3);
    ++window_solves_;
    window_iterations_ += static_cast<std::uint64_t>(o.result.iterations);
    fill_status(o, compute_s * 1e3, status);
  }
  double last_compute_s() const { return last_compute_s_; }
  std::uint64_t solves() const { return solves_; }
  std::uint64_t failures() const { return failures_; }

  // --- once a second -------------------------------------------------------
  struct Report {
    double rate_hz = 0;          // solves per second over the window
    double solve_ms_median = 0;  // computation time
    double iterations_mean = 0;
    bool solving = false;        // any solve in the window
  };
  // The window since the last report (window_s long); starts the next one.
  Report report(double window_s) {
    Report r;
    r.solving = window_solves_ > 0;
    r.rate_hz = window_s > 0 ? static_cast<double>(window_solves_) / window_s : 0.0;
    r.solve_ms_median = median_in_place(window_ms_);
    r.iterations_mean = r.solving ? static_cast<double>(window_iterations_) / static_cast<double>(window_solves_) : 0;
    window_ms_.clear();
    window_solves_ = window_iterations_ = 0;
    return r;
  }
  // "200 solves/s, solve 1.9 ms median, 4 iterations; 1200 solves, 0 failed"
  std::string describe(const Report& r) const {
    return log::text(r.rate_hz, " solves/s, solve ", r.solve_ms_median, " ms median, ", r.iterations_mean,
                     " iterations; ", solves_, " solves, ", failures_, " failed");
  }
  // The heartbeat after a report: solving (degraded once a solve has
  // failed), or waiting for the state (starting before the first solve,
  // degraded after it: the states stopped coming).
  dds::ComponentHealth health(const Report& r) const {
    dds::ComponentHealth h;
    if (r.solving) {
      h.health = failures_ == 0 ? msg::HEALTH_OK : msg::HEALTH_DEGRADED;
      h.detail = "solving";
    } else {
      h.health = solves_ == 0 ? msg::HEALTH_STARTING : msg::HEALTH_DEGRADED;
      h.detail = "waiting for the state";
    }
    h.counters = {{"solves", static_cast<double>(solves_)},
                  {"failures", static_cast<double>(failures_)},
                  {"rate_hz", r.rate_hz},
                  {"solve_ms_median", r.solve_ms_median},
                  {"communication_delay_ms", solver_.communication_delay() * 1e3},
                  {"model_version", static_cast<double>(model_version_)}};
    return h;
  }

 private:
  // ", 4 iterations" / ", to convergence", and the time budget when there is one.
  std::string describe_iterations() const {
    const optcon::IlqgSettings& ilqg = solver_.solver().settings();
    return log::text(ilqg.mode == optcon::IterationMode::to_convergence ? std::string(", to convergence")
                                                                         : log::text(", ", ilqg.iterations, " iterations"),
                     ilqg.max_solve_time_s > 0.0 ? log::text(", time budget ", ilqg.max_solve_time_s * 1e3, " ms")
                                                 : std::string());
  }

  std::string describe_model_version() const {
    return model_version_ == 0 ? std::string("the robot file's model") : log::text("model version ", model_version_);
  }

  void fill_status(const SolveOutcome& o, double solve_ms, msg::MpcStatus& s) {
    s.stamp_ns(0);  // the writer stamps it
    s.solve_seq(o.seq);
    s.settings_version(solver_.settings_version());  // 0: as configured
    s.success(o.success);
    s.message(o.message);
    s.solve_time_ms(solve_ms);
    s.iterations(static_cast<std::uint32_t>(o.result.iterations));
    s.budget_cut(o.result.status == optcon::IlqgStatus::time_budget);
    s.cost(o.result.cost);
    s.horizon_s(solver_.horizon());
    s.step_s(solver_.step_length());
    s.steps(static_cast<std::uint32_t>(solver_.steps()));
    s.measured_stamp_ns(o.measured_ns);
    s.predicted_delay_s(o.delta_s);
    dds::to_sequence(o.x_predicted, s.start_state());
    auto& trajectory = s.predicted_trajectory();
    if (trajectory.capacity() < status_trajectory_capacity_) trajectory.reserve(status_trajectory_capacity_);
    if (o.success) {
      const int states = solver_.nominal_steps() + 1;
      trajectory.resize(static_cast<std::size_t>(states * nx));
      for (int k = 0; k < states; ++k) {
        const State& x = solver_.nominal_state(k);
        for (int i = 0; i < nx; ++i) trajectory[static_cast<std::size_t>(k * nx + i)] = x[i];
      }
    } else {
      trajectory.clear();
    }
    PredictionError e;
    if (solver_.take_prediction_error(e)) {
      s.prediction_for_seq(e.seq);
      s.prediction_error(e.error);
      s.prediction_error_without(e.error_without);
    } else {
      s.prediction_for_seq(0);
      s.prediction_error(0.0);
      s.prediction_error_without(0.0);
    }
  }

  Solver solver_;
  typename Solver::Settings settings_;
  State x_new_ = State::Zero();
  std::uint64_t new_stamp_ = 0, last_solved_stamp_ = 0;
  bool have_new_ = false;
  std::uint64_t model_version_ = 0;
  double last_compute_s_ = 0.0;
  std::uint64_t solves_ = 0, failures_ = 0, bad_states_ = 0;
  std::size_t status_trajectory_capacity_ = 0;
  std::vector<double> window_ms_;
  std::uint64_t window_solves_ = 0, window_iterations_ = 0;
};

}  // namespace amc::mpc
