// The MPC step of the paper (Neunert et al., Sec. III) for any robot
// (robots::Robot): from a measured state,
// predict the state at the time the new schedule will apply (Sec. III-C),
// solve the finite-horizon problem there with iLQG (4 iterations, RK4,
// initialized from the time-constant LQR about the goal, Sec. III-E/F), and
// turn the policy into a gain schedule for the RT loop. It also measures, as
// states keep arriving, how good each prediction was.
//
// Plain class, no clock and no transport: the caller passes the measurement
// time, the prediction horizon delta (prediction_delay() of the last solve's
// measured duration) and the states it sees, and publishes the schedule it
// gets (Schedule's layout is GainScheduleWriter::publish's). Everything is
// sized at construction by max_horizon; solve() and apply() allocate nothing.
//
//   MpcSolver<R> mpc(robot, config);             // R: a robots::Robot (components/robots)
//   mpc.set_goal(p);                            // a task point (robots::TaskPoint)
//   SettingsResult r = mpc.apply(settings);   // between solves; r.error says why when refused
//   const SolveOutcome& o = mpc.solve(x_m, t_m_ns, mpc.prediction_delay(last_solve_s));
//   if (o.success) { writer.publish(mpc.schedule().meta(), mpc.schedule().gains(), mpc.schedule().states(), now);
//                    mpc.published(now); }
//   mpc.feed_state(stamp_ns, x);            // every measured state
//   PredictionError e; if (mpc.take_prediction_error(e)) ...
#pragma once

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "amc/model/rk4_discretization.hpp"
#include "amc/mpc/mpc_settings.hpp"
#include "amc/mpc/prediction_error.hpp"
#include "amc/mpc/schedule.hpp"
#include "amc/mpc/state_predictor.hpp"
#include "amc/optcon/cost.hpp"
#include "amc/optcon/ilqg.hpp"
#include "amc/optcon/lqr.hpp"
#include "amc/optcon/mpc_config.hpp"
#include "amc/robots/robot.hpp"

namespace amc::mpc {

template <int NX>
struct SolveOutcomeOf {
  std::uint64_t seq = 0;         // solves so far, this one included; the schedule's id when it made one
  bool success = false;          // a finite schedule was made; schedule() now holds it
  const char* message = "";      // why it failed, or what was off ("regularization limit"); "" when all went well
  optcon::IlqgResult result;     // iterations, cost, status of the iLQG solve
  std::uint64_t measured_ns = 0; // t_m
  std::uint64_t start_ns = 0;    // t_m + delta: when the schedule's first step applies
  double delta_s = 0.0;          // the prediction horizon used
  Eigen::Matrix<double, NX, 1> x_measured;
  Eigen::Matrix<double, NX, 1> x_predicted;  // the state the solve started from
  PredictionStats prediction;
};

template <robots::Robot R>
class MpcSolver {
 public:
  using Robot = R;
  using Model = typename R::Model;
  static constexpr int nx = Model::nx;
  static constexpr int nu = Model::nu;
  using State = typename Model::State;
  using Input = typename Model::Input;
  using Gain = optcon::AffineGain<nx, nu>;
  using Cost = optcon::QuadraticCost<nx, nu>;
  using Solver = optcon::Ilqg<Model, Cost>;
  using ScheduleType = Schedule<nx, nu>;
  using Settings = SettingsValues<nx, nu>;
  using SolveOutcome = SolveOutcomeOf<nx>;

  // The cost, goal and settings from the configuration (mpc.toml). Throws
  // std::runtime_error when no stabilizing LQR exists for them.
  MpcSolver(const R& robot, const optcon::MpcConfig& config);
  MpcSolver(const MpcSolver&) = delete;
  MpcSolver& operator=(const MpcSolver&) = delete;

  // --- the problem ---------------------------------------------------------
  // Goal: the robot's goal state at task point p (terminal cost's x_d).
  void set_goal(const robots::TaskPoint& p) { set_goal_state(robot_.goal_state(p)); }
  // Any goal state; the initial LQR policy and the fallback follow it.
  // Not allocation-free (it solves two Riccati equations): between solves.
  void set_goal_state(const State& goal);
  const State& goal() const { return solver_.cost().goal(); }
  // Horizon in seconds: a whole number of steps, at most max_horizon.
  void set_horizon(double horizon_s);
  int steps() const { return steps_; }
  double step_length() const { return solver_.dynamics().step_length(); }
  double horizon() const { return steps_ * step_length(); }
  // The adaptation layer's settings, all or nothing, for the next solve:
  // horizon (rounded to whole steps), goal, weight scales over the configured
  // diagonals, the terminal cost's share of the LQR's cost-to-go, iterations. Anything out of range, non-finite or of the wrong
  // dimension, or a problem without a stabilizing LQR, is refused and nothing
  // changes (settings_version() included). The initial LQR policy follows: a
  // goal that moves only the robot's position coordinates re-targets it (the
  // dynamics do not depend on them, robot.hpp, so the gain K is the same);
  // new weights, or a goal that differs in any other coordinate, solve one
  // Riccati equation, which is fixed-size and allocates nothing either (test
  // "apply ... allocates nothing"), but takes longer than a plain apply: call
  // it between solves. The predictor's model of the RT loop's fallback is
  // left alone; the RT loop re-targets its own LQR to the settings' goal
  // (amc-rt-loop reads MpcSettings too), which the predictor's model lags
  // only while the RT loop is in LQR. A goal_state is one of the robot as
  // constructed (the robot file's, which the supervisor knows); after
  // set_robot it is moved as set_robot moves the goal (goal_state_as).
  SettingsResult apply(const Settings& settings);
  // The version of the settings in force; 0: as configured.
  std::uint64_t settings_version() const { return settings_version_; }
  // The same kind of robot with other parameters (e.g. an estimate of the
  // plant's): the model of the solve and of the predictor, the goal state
  // and both LQRs follow. The goal stays at its task point and moves by what
  // the robot's goal state there moved (a leaning equilibrium for a body CoM
  // off the axis); any other part of it stays. All or nothing: throws
  // std::runtime_error and changes nothing when no LQR exists about the new
  // goal. Solves two Riccati equations (fixed-size, no allocation): between
  // solves.
  void set_robot(const R& robot);
  // w of the terminal cost in force, (1 - w) s H + w P: H the configured
  // (scaled) terminal weight, P the cost-to-go of lqr(), the LQR about the
  // goal at the MPC's step. P values the whole future under that LQR, so a
  // short horizon still pays for not having arrived; the LQR itself is
  // designed with s H (lqr_weights_from_cost), never with the blend.
  double terminal_cost_to_go() const { return cost_to_go_; }
  void set_warm_start(bool on) { warm_start_ = on; }
  bool warm_start() const { return warm_start_; }
  // Whether the solves plan within the robot's input limits (mpc.toml's
  // input_limits); the limits follow set_robot.
  bool input_limited() const { return solver_.input_limited(); }

  // delta for the next solve: the fixed delay plus the last solve's measured
  // duration (the paper assumes it constant over two solves); 0 when
  // prediction is off.
  double prediction_delay(double last_solve_s) const;
  // The communication part of delta: fixed_delay_s as configured until a
  // schedule link measures it (state to the MPC, schedule to an RT loop on
  // another host: MpcNode::on_link_status).
  double communication_delay() const { return prediction_.fixed_delay_s; }
  void set_communication_delay(double s) { prediction_.fixed_delay_s = s; }
  bool prediction_enabled() const { return prediction_.enabled; }
  void set_prediction_enabled(bool on) { prediction_.enabled = on; }

  // The time-constant LQR about the goal at the MPC's step: the initial policy
  // (with initial_policy = "lqr") and what pads a warm start.
  const optcon::LqrController<Model>& lqr() const { return lqr_; }
  const Gain& initial_policy() const { return initial_policy_ == optcon::InitialPolicy::zero ? zero_gain_ : lqr_gain_; }
  // The RT loop's LQR fallback the predictor assumes outside a schedule. By
  // default the LQR about the goal designed for the RT loop's period
  // (prediction.step_s) with the same weights; an RT loop configured
  // otherwise is told here.
  const Gain& fallback_gain() const { return fallback_gain_; }
  void set_fallback_gain(const Gain& fallback);

  // --- one MPC step --------------------------------------------------------
  // Predict x_m (measured at t_m_ns) forward by delta_s, solve from there, and
  // make the schedule (start t_m + delta) the one in force.
  const SolveOutcome& solve(const State& x_m, std::uint64_t t_m_ns, double delta_s);
  const SolveOutcome& outcome() const { return outcome_; }
  // The schedule in force reached the RT loop at publish_ns; until then the
  // predictor assumes the RT loop still applied the one before it.
  void published(std::uint64_t publish_ns);

  // The schedule of the last successful solve (empty before one).
  const ScheduleType& schedule() const { return schedules_[current_]; }
  // Its nominal trajectory: steps() + 1 states (the noiseless rollout of the policy).
  const State& nominal_state(int k) const { return solver_.state(k); }
  int nominal_steps() const { return solver_.steps(); }
  const Solver& solver() const { return solver_; }
  const StatePredictor<Model>& predictor() const { return predictor_; }
  const R& robot() const { return robot_; }
  // The robot as constructed, whose goal states the settings carry.
  const R& configured_robot() const { return configured_robot_; }

  // --- prediction quality --------------------------------------------------
  void feed_state(std::uint64_t stamp_ns, const State& x) { tracker_.feed(stamp_ns, x); }
  bool take_prediction_error(PredictionError& out) { return tracker_.take(out); }
  const PredictionErrorTracker<nx>& tracker() const { return tracker_; }

 private:
  void build_warm_start(std::uint64_t start_ns);
  // Goal, running reference, terminal blend and both LQRs for `goal` on
  // `robot` (robot_ itself, or another of its kind that then replaces it).
  void retarget(const R& robot, const State& goal);
  // The running cost's state reference for a goal: as configured, with the
  // robot's position coordinates moved to the goal's (the running cost
  // follows the goal along the task space; elsewhere it is what mpc.toml
  // says), then moved from the configured robot to robot_ (goal_state_as: a
  // body CoM off the axis leans the reference as it leans the goal, so the
  // running cost does not pull the body to what the robot file calls upright).
  State running_reference_for(const State& goal) const;
  // The cost the LQRs are designed with: c with the unblended terminal weight h.
  static Cost design_cost(const Cost& c, const State& h) {
    Cost d = c;
    d.set_terminal_weight(h.asDiagonal());
    return d;
  }
  // (1 - w) H + (w / s) P: the terminal weight that, times the cost's scale
  // s, is (1 - w) s H + w P.
  static typename Cost::StateWeight blended_terminal(const State& h, double w, double s,
                                                     const typename Cost::StateWeight& P) {
    typename Cost::StateWeight H = (1.0 - w) * typename Cost::StateWeight(h.asDiagonal());
    if (w > 0.0) H += (w / s) * P;
    return H;
  }

  R robot_;
  // The robot as constructed (the robot file's): the supervisor's settings
  // speak of its goal states, which an estimated robot_ moves to its own.
  R configured_robot_;
  optcon::PredictionConfig prediction_;
  Solver solver_;
  int steps_;
  bool warm_start_;
  bool input_limits_;
  optcon::InitialPolicy initial_policy_;
  optcon::LqrController<Model> lqr_;
  Gain lqr_gain_;
  Gain zero_gain_ = Gain::Zero();
  Gain fallback_gain_;
  StatePredictor<Model> predictor_;
  std::vector<ScheduleType> schedules_;  // three: in force, the one before, the one being made
  int current_ = 0, previous_ = 1, spare_ = 2;
  std::uint64_t current_from_ns_ = 0;
  std::vector<Gain> warm_;
  PredictionErrorTracker<nx> tracker_;
  std::uint64_t seq_ = 0;
  SolveOutcome outcome_;
  // What apply() scales and falls back to: the configuration's diagonals and iLQG settings.
  State configured_q_, configured_h_, configured_x_ref_;
  Input configured_r_;
  optcon::IlqgSettings configured_ilqg_;
  std::uint64_t settings_version_ = 0;
  State terminal_diag_;     // diag H in force before the blend (what the LQRs are designed with)
  double cost_to_go_ = 0.0; // w in force
};

// ---------------------------------------------------------------------------

namespace detail {

template <int NX, int NU>
optcon::QuadraticCost<NX, NU> configured_cost(const optcon::MpcConfig& config) {
  optcon::QuadraticCost<NX, NU> cost;
  optcon::apply_cost_config(config.cost, cost);
  return cost;
}

inline int checked_steps(const optcon::MpcConfig& config, int (optcon::MpcConfig::*count)() const, const char* what) {
  const int n = (config.*count)();
  if (n < 1) throw std::invalid_argument(std::string("MpcSolver: ") + what + " is not a whole number of steps");
  return n;
}

// The LQR about `goal` (an equilibrium under u_eq) for steps of dt, with the
// weights iLQG's cost implies.
template <class Model, class Cost>
optcon::LqrController<Model> goal_lqr(const Model& model, const Cost& cost, const typename Model::State& goal,
                                     const typename Model::Input& u_eq, double dt) {
  Eigen::Matrix<double, Model::nx, Model::nx> Q;
  Eigen::Matrix<double, Model::nu, Model::nu> R;
  optcon::lqr_weights_from_cost(cost, dt, Q, R);
  auto lqr = optcon::discrete_lqr(model::Rk4Discretization<Model>(model, dt), goal, u_eq, Q, R);
  if (!lqr.ok()) {
    throw std::runtime_error(std::string("MpcSolver: no LQR about the goal for steps of ") + std::to_string(dt) +
                             " s: " + optcon::to_string(lqr.status));
  }
  return lqr;
}

// diag = configured .* scales (empty scales: as configured); nullptr or why not.
template <int N>
const char* scaled_weights(const SettingsVector<N>& scales, const Eigen::Matrix<double, N, 1>& configured,
                          bool positive, Eigen::Matrix<double, N, 1>& out, const char* wrong_dimension,
                          const char* bad_value) {
  if (scales.empty()) {
    out = configured;
    return nullptr;
  }
  if (!scales.has_dimension()) return wrong_dimension;
  for (int i = 0; i < N; ++i) {
    const double v = scales.values[i];
    if (!std::isfinite(v) || v < 0.0 || (positive && v == 0.0)) return bad_value;
  }
  out = configured.cwiseProduct(scales.values);
  return nullptr;
}

template <int NX, int NU>
bool finite_schedule(const Schedule<NX, NU>& s) {
  for (int k = 0; k < s.steps(); ++k) {
    if (!s.gain(k).allFinite() || !s.state(k).allFinite()) return false;
  }
  return true;
}

}  // namespace detail

template <robots::Robot R>
MpcSolver<R>::MpcSolver(const R& robot, const optcon::MpcConfig& config)
    : robot_(robot),
      configured_robot_(robot),
      prediction_(config.prediction),
      solver_(model::Rk4Discretization<Model>(robot.model(), config.step_length), detail::configured_cost<nx, nu>(config),
              detail::checked_steps(config, &optcon::MpcConfig::capacity, "max_horizon"), config.ilqg),
      steps_(detail::checked_steps(config, &optcon::MpcConfig::steps, "horizon")),
      warm_start_(config.warm_start),
      input_limits_(config.input_limits),
      initial_policy_(config.initial_policy),
      lqr_(detail::goal_lqr(robot.model(), solver_.cost(), solver_.cost().goal(), robot.equilibrium_input(),
                           config.step_length)),
      lqr_gain_(lqr_.affine_gain()),
      fallback_gain_(detail::goal_lqr(robot.model(), solver_.cost(), solver_.cost().goal(), robot.equilibrium_input(),
                                     config.prediction.step_s)
                         .affine_gain()),
      predictor_(robot.model(), PredictorSettings{config.prediction.step_s}, fallback_gain_, robot.input_lower(),
                 robot.input_upper()),
      warm_(static_cast<std::size_t>(solver_.capacity())),
      tracker_(32),
      configured_q_(solver_.cost().running_state_weight().diagonal()),
      configured_h_(solver_.cost().terminal_weight().diagonal()),
      configured_x_ref_(solver_.cost().running_state_reference()),
      configured_r_(solver_.cost().running_input_weight().diagonal()),
      configured_ilqg_(config.ilqg),
      terminal_diag_(configured_h_) {
  if (steps_ > solver_.capacity()) throw std::invalid_argument("MpcSolver: horizon beyond max_horizon");
  if (input_limits_) solver_.set_input_limits(robot.input_lower(), robot.input_upper());
  solver_.cost().set_running_reference(running_reference_for(solver_.cost().goal()), solver_.cost().running_input_reference());
  schedules_.reserve(3);
  for (int i = 0; i < 3; ++i) schedules_.emplace_back(solver_.capacity());
  outcome_.x_measured.setZero();
  outcome_.x_predicted.setZero();
}

template <robots::Robot R>
void MpcSolver<R>::set_goal_state(const State& goal) {
  if (!goal.allFinite()) throw std::invalid_argument("MpcSolver::set_goal_state: goal not finite");
  retarget(robot_, goal);
}

template <robots::Robot R>
void MpcSolver<R>::set_robot(const R& robot) {
  retarget(robot, robots::goal_state_as(robot_, robot, goal()));
}

template <robots::Robot R>
void MpcSolver<R>::retarget(const R& robot, const State& goal) {
  // Both LQRs first, so a failure leaves the solver as it was.
  const Cost design = design_cost(solver_.cost(), terminal_diag_);
  auto lqr = detail::goal_lqr(robot.model(), design, goal, robot.equilibrium_input(), step_length());
  const Gain fallback =
      detail::goal_lqr(robot.model(), design, goal, robot.equilibrium_input(), predictor_.settings().step_s)
          .affine_gain();
  if (&robot != &robot_) {
    robot_ = robot;
    solver_.set_dynamics(model::Rk4Discretization<Model>(robot_.model(), step_length()));
    if (input_limits_) solver_.set_input_limits(robot_.input_lower(), robot_.input_upper());
    predictor_.set_model(robot_.model());
  }
  solver_.cost().set_goal(goal);
  solver_.cost().set_running_reference(running_reference_for(goal), solver_.cost().running_input_reference());
  solver_.cost().set_terminal_weight(blended_terminal(terminal_diag_, cost_to_go_, design.terminal_scale(), lqr.dare.P));
  lqr_ = std::move(lqr);
  lqr_gain_ = lqr_.affine_gain();
  set_fallback_gain(fallback);
}

template <robots::Robot R>
typename MpcSolver<R>::State MpcSolver<R>::running_reference_for(const State& goal) const {
  State ref = configured_x_ref_;
  const robots::PositionCoordinates position = robot_.position();
  for (int k = 0; k < position.count; ++k) {
    const int i = position.index[static_cast<std::size_t>(k)];
    ref(i) = goal(i);
  }
  return robots::goal_state_as(configured_robot_, robot_, ref);
}

template <robots::Robot R>
void MpcSolver<R>::set_fallback_gain(const Gain& fallback) {
  fallback_gain_ = fallback;
  predictor_.set_fallback(fallback);
}

template <robots::Robot R>
void MpcSolver<R>::set_horizon(double horizon_s) {
  const double n = std::round(horizon_s / step_length());
  if (!(std::abs(n * step_length() - horizon_s) <= 1e-9 * std::max(1.0, horizon_s)) || n < 1 ||
      n > solver_.capacity()) {
    throw std::invalid_argument("MpcSolver::set_horizon: not a whole number of steps in [1, max_horizon]");
  }
  steps_ = static_cast<int>(n);
}

template <robots::Robot R>
SettingsResult MpcSolver<R>::apply(const Settings& s) {
  SettingsResult r;
  auto refuse = [&r](const char* why) {
    r.error = why;
    return r;
  };
  // Everything is checked and computed first, then committed: a refusal leaves all as it was.
  if (!std::isfinite(s.horizon_s)) return refuse("horizon_s not finite");
  const double n = std::round(s.horizon_s / step_length());
  if (n < 1.0) return refuse("horizon_s below one step");
  if (n > solver_.capacity()) return refuse("horizon_s beyond max_horizon");

  State goal = solver_.cost().goal();
  if (!s.goal_state.empty()) {
    if (!s.goal_state.has_dimension()) return refuse("goal_state has the wrong dimension");
    if (!s.goal_state.values.allFinite()) return refuse("goal_state not finite");
    goal = robots::goal_state_as(configured_robot_, robot_, s.goal_state.values);
  }

  State q, h;
  Input rw;
  if (const char* e = detail::scaled_weights(s.state_weight_scales, configured_q_, false, q,
                                    "state_weight_scales has the wrong dimension",
                                    "state_weight_scales must be finite and >= 0")) {
    return refuse(e);
  }
  if (const char* e = detail::scaled_weights(s.input_weight_scales, configured_r_, true, rw,
                                    "input_weight_scales has the wrong dimension",
                                    "input_weight_scales must be finite and > 0")) {
    return refuse(e);
  }
  if (const char* e = detail::scaled_weights(s.terminal_weight_scales, configured_h_, false, h,
                                    "terminal_weight_scales has the wrong dimension",
                                    "terminal_weight_scales must be finite and >= 0")) {
    return refuse(e);
  }

  const double w = s.terminal_cost_to_go;
  if (!(w >= 0.0 && w <= 1.0)) return refuse("terminal_cost_to_go must be in [0, 1]");
  if (w > 0.0 && !(solver_.cost().terminal_scale() > 0.0)) {
    return refuse("terminal_cost_to_go needs a terminal_scale > 0");
  }

  if (s.iterations > static_cast<std::uint32_t>(configured_ilqg_.max_iterations)) {
    return refuse("iterations beyond the configured max_iterations");
  }
  if (!(s.max_solve_time_s >= 0.0 && s.max_solve_time_s <= 1.0)) return refuse("max_solve_time_s must be in [0, 1]");
  optcon::IlqgSettings ilqg = configured_ilqg_;
  if (s.iterations == 0) {
    ilqg.mode = optcon::IterationMode::to_convergence;
  } else {
    ilqg.mode = optcon::IterationMode::fixed_iterations;
    ilqg.iterations = static_cast<int>(s.iterations);
  }
  if (s.max_solve_time_s > 0.0) ilqg.max_solve_time_s = s.max_solve_time_s;

  const Cost& cost = solver_.cost();
  r.horizon_changed = static_cast<int>(n) != steps_;
  r.goal_changed = goal != cost.goal();
  const bool design_changed = q != cost.running_state_weight().diagonal() ||
                              rw != cost.running_input_weight().diagonal() || h != terminal_diag_;
  r.weights_changed = design_changed || w != cost_to_go_;
  const optcon::IlqgSettings& now = solver_.settings();
  r.iterations_changed = ilqg.mode != now.mode || ilqg.iterations != now.iterations ||
                         ilqg.max_solve_time_s != now.max_solve_time_s;

  // The initial policy. The LQR's gain depends on the weights and on where
  // the model is linearized, and the dynamics do not depend on the robot's
  // position coordinates: a goal elsewhere only moves x_eq. Any other change
  // of the goal (yaw, tilt, rates) is a new linearization point and must be
  // an equilibrium; solve for it.
  State moved = goal - lqr_.x_eq;
  const robots::PositionCoordinates position = robot_.position();
  for (int k = 0; k < position.count; ++k) moved(position.index[static_cast<std::size_t>(k)]) = 0.0;
  const bool riccati = design_changed || !(moved.array() == 0.0).all();
  Cost next = cost;  // fixed-size: a copy on the stack; designed with diag h, blended below
  next.set_running_state_weight(q.asDiagonal());
  next.set_running_input_weight(rw.asDiagonal());
  next.set_terminal_weight(h.asDiagonal());
  next.set_goal(goal);
  next.set_running_reference(running_reference_for(goal), cost.running_input_reference());
  optcon::LqrController<Model> lqr;
  if (riccati) {
    Eigen::Matrix<double, nx, nx> Q_lqr;
    Eigen::Matrix<double, nu, nu> R_lqr;
    optcon::lqr_weights_from_cost(next, step_length(), Q_lqr, R_lqr);
    lqr = optcon::discrete_lqr(solver_.dynamics(), goal, robot_.equilibrium_input(), Q_lqr, R_lqr);
    if (!lqr.ok()) {
      r.lqr_status = lqr.status;
      return refuse(lqr.status == optcon::LqrStatus::not_an_equilibrium
                        ? "goal_state is not an equilibrium: no LQR to start from"
                        : "no stabilizing LQR for these weights and goal");
    }
  }
  next.set_terminal_weight(blended_terminal(h, w, next.terminal_scale(), riccati ? lqr.dare.P : lqr_.dare.P));

  // Commit.
  steps_ = static_cast<int>(n);
  solver_.cost() = next;
  solver_.set_settings(ilqg);
  if (riccati) {
    lqr_ = lqr;
    r.lqr_recomputed = true;
  } else if (r.goal_changed) {
    lqr_.x_eq = goal;
    r.lqr_retargeted = true;
  }
  lqr_gain_ = lqr_.affine_gain();
  terminal_diag_ = h;
  cost_to_go_ = w;
  settings_version_ = s.version;
  r.applied = true;
  return r;
}

template <robots::Robot R>
double MpcSolver<R>::prediction_delay(double last_solve_s) const {
  if (!prediction_.enabled) return 0.0;
  return prediction_.fixed_delay_s + (last_solve_s > 0.0 && std::isfinite(last_solve_s) ? last_solve_s : 0.0);
}

template <robots::Robot R>
void MpcSolver<R>::published(std::uint64_t publish_ns) {
  if (!schedules_[current_].empty()) current_from_ns_ = publish_ns;
}

template <robots::Robot R>
void MpcSolver<R>::build_warm_start(std::uint64_t start_ns) {
  // The schedule in force, sampled where the new steps lie (as the RT loop
  // would interpolate it), then the LQR beyond its end.
  const ScheduleType& in_force = schedules_[current_];
  const auto dt_ns = step_length() * 1e9;
  typename ScheduleType::Sample sample;
  for (int k = 0; k < steps_; ++k) {
    const std::uint64_t t = start_ns + static_cast<std::uint64_t>(std::llround(k * dt_ns));
    Gain& g = warm_[static_cast<std::size_t>(k)];
    if (in_force.sample(t, sample) == shm::ReadStatus::ok) {
      g = sample.K;
    } else {
      g = lqr_gain_;
    }
  }
}

template <robots::Robot R>
const typename MpcSolver<R>::SolveOutcome& MpcSolver<R>::solve(const State& x_m, std::uint64_t t_m_ns, double delta_s) {
  outcome_.seq = ++seq_;
  outcome_.success = false;
  outcome_.message = "";
  outcome_.result = optcon::IlqgResult{};
  outcome_.measured_ns = t_m_ns;
  outcome_.delta_s = delta_s > 0.0 ? delta_s : 0.0;
  outcome_.start_ns = t_m_ns + static_cast<std::uint64_t>(std::llround(outcome_.delta_s * 1e9));
  outcome_.x_measured = x_m;
  if (!x_m.allFinite()) {
    outcome_.message = "measured state not finite";
    outcome_.x_predicted = x_m;
    outcome_.prediction = PredictionStats{};
    return outcome_;
  }

  const ScheduleType& cur = schedules_[current_];
  const ScheduleType& prev = schedules_[previous_];
  SchedulesInForce<nx, nu> in_force;
  in_force.current = cur.empty() ? nullptr : &cur;
  in_force.current_from_ns = current_from_ns_;
  in_force.previous = prev.empty() ? nullptr : &prev;
  outcome_.x_predicted = predictor_.predict(x_m, t_m_ns, outcome_.delta_s, in_force);
  outcome_.prediction = predictor_.stats();
  if (!outcome_.x_predicted.allFinite()) {
    outcome_.message = "predicted state not finite";
    return outcome_;
  }

  const bool warm = warm_start_ && !cur.empty();
  if (warm) build_warm_start(outcome_.start_ns);
  outcome_.result = warm ? solver_.solve(outcome_.x_predicted, steps_, warm_.data())
                         : solver_.solve(outcome_.x_predicted, steps_, initial_policy());
  const optcon::IlqgStatus status = outcome_.result.status;
  if (status == optcon::IlqgStatus::initial_rollout_diverged) {
    outcome_.message = "initial rollout diverged";
    return outcome_;
  }
  if (!std::isfinite(outcome_.result.cost)) {
    outcome_.message = "cost not finite";
    return outcome_;
  }

  ScheduleType& next = schedules_[spare_];
  next.reset(outcome_.seq, outcome_.start_ns, step_length(), steps_);
  for (int k = 0; k < steps_; ++k) {
    next.gain(k) = solver_.policy(k);
    next.state(k) = solver_.state(k);
  }
  if (!detail::finite_schedule(next)) {
    outcome_.message = "schedule not finite";
    return outcome_;
  }
  // The new schedule is in force; the one before stays for the time until it is published.
  const int old_previous = previous_;
  previous_ = current_;
  current_ = spare_;
  spare_ = old_previous;
  current_from_ns_ = 0;
  outcome_.success = true;
  // A success with a note: the status' iterations say how far it got.
  if (status == optcon::IlqgStatus::regularization_limit || status == optcon::IlqgStatus::iteration_limit ||
      status == optcon::IlqgStatus::time_budget) {
    outcome_.message = optcon::to_string(status);
  }
  tracker_.expect(outcome_.seq, outcome_.start_ns, t_m_ns, outcome_.x_predicted, x_m);
  return outcome_;
}

}  // namespace amc::mpc
