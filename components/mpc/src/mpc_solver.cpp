#include "amc/mpc/mpc_solver.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace amc::mpc {

namespace {

optcon::QuadraticCost<10, 3> configuredCost(const optcon::MpcConfig& config) {
  optcon::QuadraticCost<10, 3> cost;
  optcon::applyCostConfig(config.cost, cost);
  return cost;
}

int checkedSteps(const optcon::MpcConfig& config, int (optcon::MpcConfig::*count)() const, const char* what) {
  const int n = (config.*count)();
  if (n < 1) throw std::invalid_argument(std::string("MpcSolver: ") + what + " is not a whole number of steps");
  return n;
}

// The LQR about `goal` (upright, at rest: no torque needed) for steps of dt,
// with the weights iLQG's cost implies.
optcon::LqrController<BallbotModel> goalLqr(const BallbotModel& model, const optcon::QuadraticCost<10, 3>& cost,
                                            const BallbotModel::State& goal, double dt) {
  Eigen::Matrix<double, 10, 10> Q;
  Eigen::Matrix<double, 3, 3> R;
  optcon::lqrWeightsFromCost(cost, dt, Q, R);
  auto lqr = optcon::discreteLqr(model::Rk4Discretization<BallbotModel>(model, dt), goal,
                                 BallbotModel::Input::Zero(), Q, R);
  if (!lqr.ok()) {
    throw std::runtime_error(std::string("MpcSolver: no LQR about the goal for steps of ") + std::to_string(dt) +
                             " s: " + optcon::toString(lqr.status));
  }
  return lqr;
}

// diag = configured .* scales (empty scales: as configured); nullptr or why not.
template <int N>
const char* scaledWeights(const SettingsVector<N>& scales, const Eigen::Matrix<double, N, 1>& configured,
                          bool positive, Eigen::Matrix<double, N, 1>& out, const char* wrong_dimension,
                          const char* bad_value) {
  if (scales.empty()) {
    out = configured;
    return nullptr;
  }
  if (!scales.hasDimension()) return wrong_dimension;
  for (int i = 0; i < N; ++i) {
    const double v = scales.values[i];
    if (!std::isfinite(v) || v < 0.0 || (positive && v == 0.0)) return bad_value;
  }
  out = configured.cwiseProduct(scales.values);
  return nullptr;
}

bool finiteSchedule(const BallbotSchedule& s) {
  for (int k = 0; k < s.steps(); ++k) {
    if (!s.gain(k).allFinite() || !s.state(k).allFinite()) return false;
  }
  return true;
}

}  // namespace

BallbotModel::State ballbotGoalState(const model::BallbotParameters& parameters, double x_m, double y_m) {
  using I = BallbotModel::Index;
  const double r = parameters.ball_radius;
  if (!(r > 0.0)) throw std::invalid_argument("ballbotGoalState: ball radius must be positive");
  BallbotModel::State goal = BallbotModel::State::Zero();
  goal(I::phi_y) = x_m / r;
  goal(I::phi_x) = -y_m / r;
  return goal;
}

MpcSolver::MpcSolver(const Model& model, const optcon::MpcConfig& config)
    : model_(model),
      prediction_(config.prediction),
      solver_(model::Rk4Discretization<Model>(model, config.step_length), configuredCost(config),
              checkedSteps(config, &optcon::MpcConfig::capacity, "max_horizon"), config.ilqg),
      steps_(checkedSteps(config, &optcon::MpcConfig::steps, "horizon")),
      warm_start_(config.warm_start),
      lqr_(goalLqr(model, solver_.cost(), solver_.cost().goal(), config.step_length)),
      lqr_gain_(lqr_.affineGain()),
      fallback_gain_(goalLqr(model, solver_.cost(), solver_.cost().goal(), config.prediction.step_s).affineGain()),
      predictor_(model, PredictorSettings{config.prediction.step_s},
                 fallback_gain_, Input::Constant(model.parameters().max_motor_torque)),
      warm_(static_cast<std::size_t>(solver_.capacity())),
      tracker_(32),
      configured_q_(solver_.cost().runningStateWeight().diagonal()),
      configured_h_(solver_.cost().terminalWeight().diagonal()),
      configured_r_(solver_.cost().runningInputWeight().diagonal()),
      configured_ilqg_(config.ilqg) {
  if (steps_ > solver_.capacity()) throw std::invalid_argument("MpcSolver: horizon beyond max_horizon");
  schedules_.reserve(3);
  for (int i = 0; i < 3; ++i) schedules_.emplace_back(solver_.capacity());
  outcome_.x_measured.setZero();
  outcome_.x_predicted.setZero();
}

void MpcSolver::setGoal(double x_m, double y_m) { setGoalState(ballbotGoalState(model_.parameters(), x_m, y_m)); }

void MpcSolver::setGoalState(const State& goal) {
  if (!goal.allFinite()) throw std::invalid_argument("MpcSolver::setGoalState: goal not finite");
  // Both LQRs first, so a failure leaves the solver as it was.
  auto lqr = goalLqr(model_, solver_.cost(), goal, stepLength());
  const Gain fallback = goalLqr(model_, solver_.cost(), goal, predictor_.settings().step_s).affineGain();
  solver_.cost().setGoal(goal);
  lqr_ = std::move(lqr);
  lqr_gain_ = lqr_.affineGain();
  setFallbackGain(fallback);
}

void MpcSolver::setFallbackGain(const Gain& fallback) {
  fallback_gain_ = fallback;
  predictor_.setFallback(fallback);
}

void MpcSolver::setHorizon(double horizon_s) {
  const double n = std::round(horizon_s / stepLength());
  if (!(std::abs(n * stepLength() - horizon_s) <= 1e-9 * std::max(1.0, horizon_s)) || n < 1 ||
      n > solver_.capacity()) {
    throw std::invalid_argument("MpcSolver::setHorizon: not a whole number of steps in [1, max_horizon]");
  }
  steps_ = static_cast<int>(n);
}

SettingsResult MpcSolver::apply(const MpcSettingsValues& s) {
  using I = Model::Index;
  SettingsResult r;
  auto refuse = [&r](const char* why) {
    r.error = why;
    return r;
  };
  // Everything is checked and computed first, then committed: a refusal leaves all as it was.
  if (!std::isfinite(s.horizon_s)) return refuse("horizon_s not finite");
  const double n = std::round(s.horizon_s / stepLength());
  if (n < 1.0) return refuse("horizon_s below one step");
  if (n > solver_.capacity()) return refuse("horizon_s beyond max_horizon");

  State goal = solver_.cost().goal();
  if (!s.goal_state.empty()) {
    if (!s.goal_state.hasDimension()) return refuse("goal_state has the wrong dimension");
    if (!s.goal_state.values.allFinite()) return refuse("goal_state not finite");
    goal = s.goal_state.values;
  }

  State q, h;
  Input rw;
  if (const char* e = scaledWeights(s.state_weight_scales, configured_q_, false, q,
                                    "state_weight_scales has the wrong dimension",
                                    "state_weight_scales must be finite and >= 0")) {
    return refuse(e);
  }
  if (const char* e = scaledWeights(s.input_weight_scales, configured_r_, true, rw,
                                    "input_weight_scales has the wrong dimension",
                                    "input_weight_scales must be finite and > 0")) {
    return refuse(e);
  }
  if (const char* e = scaledWeights(s.terminal_weight_scales, configured_h_, false, h,
                                    "terminal_weight_scales has the wrong dimension",
                                    "terminal_weight_scales must be finite and >= 0")) {
    return refuse(e);
  }

  if (s.iterations > static_cast<std::uint32_t>(configured_ilqg_.max_iterations)) {
    return refuse("iterations beyond the configured max_iterations");
  }
  optcon::IlqgSettings ilqg = configured_ilqg_;
  if (s.iterations == 0) {
    ilqg.mode = optcon::IterationMode::to_convergence;
  } else {
    ilqg.mode = optcon::IterationMode::fixed_iterations;
    ilqg.iterations = static_cast<int>(s.iterations);
  }

  const Cost& cost = solver_.cost();
  r.horizon_changed = static_cast<int>(n) != steps_;
  r.goal_changed = goal != cost.goal();
  r.weights_changed = q != cost.runningStateWeight().diagonal() || rw != cost.runningInputWeight().diagonal() ||
                      h != cost.terminalWeight().diagonal();
  const optcon::IlqgSettings& now = solver_.settings();
  r.iterations_changed = ilqg.mode != now.mode || ilqg.iterations != now.iterations;

  // The initial policy. The LQR's gain depends on the weights and on where
  // the model is linearized, and the ballbot's dynamics do not depend on the
  // ball position (phi_x, phi_y): a goal elsewhere in the plane only moves
  // x_eq. Any other change of the goal (yaw, tilt, rates) is a new
  // linearization point and must be an equilibrium; solve for it.
  State moved = goal - lqr_.x_eq;
  moved(I::phi_x) = 0.0;
  moved(I::phi_y) = 0.0;
  const bool riccati = r.weights_changed || !(moved.array() == 0.0).all();
  Cost next = cost;  // fixed-size: a copy on the stack
  next.setRunningStateWeight(q.asDiagonal());
  next.setRunningInputWeight(rw.asDiagonal());
  next.setTerminalWeight(h.asDiagonal());
  next.setGoal(goal);
  optcon::LqrController<Model> lqr;
  if (riccati) {
    Eigen::Matrix<double, nx, nx> Q_lqr;
    Eigen::Matrix<double, nu, nu> R_lqr;
    optcon::lqrWeightsFromCost(next, stepLength(), Q_lqr, R_lqr);
    lqr = optcon::discreteLqr(solver_.dynamics(), goal, Input::Zero(), Q_lqr, R_lqr);
    if (!lqr.ok()) {
      r.lqr_status = lqr.status;
      return refuse(lqr.status == optcon::LqrStatus::not_an_equilibrium
                        ? "goal_state is not an equilibrium (upright, at rest): no LQR to start from"
                        : "no stabilizing LQR for these weights and goal");
    }
  }

  // Commit.
  steps_ = static_cast<int>(n);
  solver_.cost() = next;
  solver_.setSettings(ilqg);
  if (riccati) {
    lqr_ = lqr;
    r.lqr_recomputed = true;
  } else if (r.goal_changed) {
    lqr_.x_eq = goal;
    r.lqr_retargeted = true;
  }
  lqr_gain_ = lqr_.affineGain();
  settings_version_ = s.version;
  r.applied = true;
  return r;
}

double MpcSolver::predictionDelay(double last_solve_s) const {
  if (!prediction_.enabled) return 0.0;
  return prediction_.fixed_delay_s + (last_solve_s > 0.0 && std::isfinite(last_solve_s) ? last_solve_s : 0.0);
}

void MpcSolver::published(std::uint64_t publish_ns) {
  if (!schedules_[current_].empty()) current_from_ns_ = publish_ns;
}

void MpcSolver::buildWarmStart(std::uint64_t start_ns) {
  // The schedule in force, sampled where the new steps lie (as the RT loop
  // would interpolate it), then the LQR beyond its end.
  const BallbotSchedule& in_force = schedules_[current_];
  const auto dt_ns = stepLength() * 1e9;
  BallbotSchedule::Sample sample;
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

const SolveOutcome& MpcSolver::solve(const State& x_m, std::uint64_t t_m_ns, double delta_s) {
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

  const BallbotSchedule& cur = schedules_[current_];
  const BallbotSchedule& prev = schedules_[previous_];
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
  if (warm) buildWarmStart(outcome_.start_ns);
  outcome_.result = warm ? solver_.solve(outcome_.x_predicted, steps_, warm_.data())
                         : solver_.solve(outcome_.x_predicted, steps_, lqr_gain_);
  const optcon::IlqgStatus status = outcome_.result.status;
  if (status == optcon::IlqgStatus::initial_rollout_diverged) {
    outcome_.message = "initial rollout diverged";
    return outcome_;
  }
  if (!std::isfinite(outcome_.result.cost)) {
    outcome_.message = "cost not finite";
    return outcome_;
  }

  BallbotSchedule& next = schedules_[spare_];
  next.reset(outcome_.seq, outcome_.start_ns, stepLength(), steps_);
  for (int k = 0; k < steps_; ++k) {
    next.gain(k) = solver_.policy(k);
    next.state(k) = solver_.state(k);
  }
  if (!finiteSchedule(next)) {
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
  if (status == optcon::IlqgStatus::regularization_limit || status == optcon::IlqgStatus::iteration_limit) {
    outcome_.message = optcon::toString(status);
  }
  tracker_.expect(outcome_.seq, outcome_.start_ns, t_m_ns, outcome_.x_predicted, x_m);
  return outcome_;
}

}  // namespace amc::mpc
