// The MPC step of the paper (Neunert et al., Sec. III): from a measured state,
// predict the state at the time the new schedule will apply (Sec. III-C),
// solve the finite-horizon problem there with iLQG (4 iterations, RK4,
// initialized from the time-constant LQR about the goal, Sec. III-E/F), and
// turn the policy into a gain schedule for the RT loop. It also measures, as
// states keep arriving, how good each prediction was.
//
// Plain class, no clock and no transport: the caller passes the measurement
// time, the prediction horizon delta (predictionDelay() of the last solve's
// measured duration) and the states it sees, and publishes the schedule it
// gets (Schedule's layout is GainScheduleWriter::publish's). Everything is
// sized at construction by max_horizon; solve() and apply() allocate nothing.
//
//   MpcSolver mpc(model, config);
//   mpc.setGoal(X, Y);
//   SettingsResult r = mpc.apply(settings);   // between solves; r.error says why when refused
//   const SolveOutcome& o = mpc.solve(x_m, t_m_ns, mpc.predictionDelay(last_solve_s));
//   if (o.success) { writer.publish(mpc.schedule().meta(), mpc.schedule().gains(), mpc.schedule().states(), now);
//                    mpc.published(now); }
//   mpc.feedState(stamp_ns, x);            // every measured state
//   PredictionError e; if (mpc.takePredictionError(e)) ...
#pragma once

#include <cstdint>
#include <vector>

#include "amc/model/ballbot.hpp"
#include "amc/model/rk4_discretization.hpp"
#include "amc/mpc/mpc_settings.hpp"
#include "amc/mpc/prediction_error.hpp"
#include "amc/mpc/schedule.hpp"
#include "amc/mpc/state_predictor.hpp"
#include "amc/optcon/cost.hpp"
#include "amc/optcon/ilqg.hpp"
#include "amc/optcon/lqr.hpp"
#include "amc/optcon/mpc_config.hpp"

namespace amc::mpc {

using model::BallbotModel;
using BallbotSchedule = Schedule<BallbotModel::nx, BallbotModel::nu>;
using MpcSettingsValues = SettingsValues<BallbotModel::nx, BallbotModel::nu>;

// The ballbot standing upright and at rest with its ball at world (X, Y) (m):
// the ball centre is (r phi_y, -r phi_x), so phi_y = X / r, phi_x = -Y / r.
BallbotModel::State ballbotGoalState(const model::BallbotParameters& parameters, double x_m, double y_m);

struct SolveOutcome {
  std::uint64_t seq = 0;         // solves so far, this one included; the schedule's id when it made one
  bool success = false;          // a finite schedule was made; schedule() now holds it
  const char* message = "";      // why it failed, or what was off ("regularization limit"); "" when all went well
  optcon::IlqgResult result;     // iterations, cost, status of the iLQG solve
  std::uint64_t measured_ns = 0; // t_m
  std::uint64_t start_ns = 0;    // t_m + delta: when the schedule's first step applies
  double delta_s = 0.0;          // the prediction horizon used
  BallbotModel::State x_measured;
  BallbotModel::State x_predicted;  // the state the solve started from
  PredictionStats prediction;
};

class MpcSolver {
 public:
  using Model = BallbotModel;
  static constexpr int nx = Model::nx;
  static constexpr int nu = Model::nu;
  using State = Model::State;
  using Input = Model::Input;
  using Gain = optcon::AffineGain<nx, nu>;
  using Cost = optcon::QuadraticCost<nx, nu>;
  using Solver = optcon::Ilqg<Model, Cost>;

  // The cost, goal and settings from the configuration (mpc.toml). Throws
  // std::runtime_error when no stabilizing LQR exists for them.
  MpcSolver(const Model& model, const optcon::MpcConfig& config);
  MpcSolver(const MpcSolver&) = delete;
  MpcSolver& operator=(const MpcSolver&) = delete;

  // --- the problem ---------------------------------------------------------
  // Goal: ball at world (X, Y) m, upright, at rest (terminal cost's x_d).
  void setGoal(double x_m, double y_m);
  // Any goal state; the initial LQR policy and the fallback follow it.
  // Not allocation-free (it solves two Riccati equations): between solves.
  void setGoalState(const State& goal);
  const State& goal() const { return solver_.cost().goal(); }
  // Horizon in seconds: a whole number of steps, at most max_horizon.
  void setHorizon(double horizon_s);
  int steps() const { return steps_; }
  double stepLength() const { return solver_.dynamics().stepLength(); }
  double horizon() const { return steps_ * stepLength(); }
  // The adaptation layer's settings, all or nothing, for the next solve:
  // horizon (rounded to whole steps), goal, weight scales over the configured
  // diagonals, iterations. Anything out of range, non-finite or of the wrong
  // dimension, or a problem without a stabilizing LQR, is refused and nothing
  // changes (settingsVersion() included). The initial LQR policy follows: a
  // goal that moves only the ball position re-targets it (the ballbot is
  // translation invariant in phi_x, phi_y, so the gain K is the same); new
  // weights, or a goal that differs in any other coordinate, solve one
  // Riccati equation, which is fixed-size and allocates nothing either (test
  // "apply ... allocates nothing"), but takes longer than a plain apply: call
  // it between solves. The predictor's model of the RT loop's fallback is
  // left alone; the RT loop re-targets its own LQR to the settings' goal
  // (amc-rt-loop reads MpcSettings too), which the predictor's model lags
  // only while the RT loop is in LQR.
  SettingsResult apply(const MpcSettingsValues& settings);
  // The version of the settings in force; 0: as configured.
  std::uint64_t settingsVersion() const { return settings_version_; }
  void setWarmStart(bool on) { warm_start_ = on; }
  bool warmStart() const { return warm_start_; }

  // delta for the next solve: the fixed delay plus the last solve's measured
  // duration (the paper assumes it constant over two solves); 0 when
  // prediction is off.
  double predictionDelay(double last_solve_s) const;
  bool predictionEnabled() const { return prediction_.enabled; }
  void setPredictionEnabled(bool on) { prediction_.enabled = on; }

  // The time-constant LQR about the goal at the MPC's step: the initial policy.
  const optcon::LqrController<Model>& lqr() const { return lqr_; }
  const Gain& initialPolicy() const { return lqr_gain_; }
  // The RT loop's LQR fallback the predictor assumes outside a schedule. By
  // default the LQR about the goal designed for the RT loop's period
  // (prediction.step_s) with the same weights; an RT loop configured
  // otherwise is told here.
  const Gain& fallbackGain() const { return fallback_gain_; }
  void setFallbackGain(const Gain& fallback);

  // --- one MPC step --------------------------------------------------------
  // Predict x_m (measured at t_m_ns) forward by delta_s, solve from there, and
  // make the schedule (start t_m + delta) the one in force.
  const SolveOutcome& solve(const State& x_m, std::uint64_t t_m_ns, double delta_s);
  const SolveOutcome& outcome() const { return outcome_; }
  // The schedule in force reached the RT loop at publish_ns; until then the
  // predictor assumes the RT loop still applied the one before it.
  void published(std::uint64_t publish_ns);

  // The schedule of the last successful solve (empty before one).
  const BallbotSchedule& schedule() const { return schedules_[current_]; }
  // Its nominal trajectory: steps() + 1 states (the noiseless rollout of the policy).
  const State& nominalState(int k) const { return solver_.state(k); }
  int nominalSteps() const { return solver_.steps(); }
  const Solver& solver() const { return solver_; }
  const StatePredictor<Model>& predictor() const { return predictor_; }

  // --- prediction quality --------------------------------------------------
  void feedState(std::uint64_t stamp_ns, const State& x) { tracker_.feed(stamp_ns, x); }
  bool takePredictionError(PredictionError& out) { return tracker_.take(out); }
  const PredictionErrorTracker<nx>& tracker() const { return tracker_; }

 private:
  void buildWarmStart(std::uint64_t start_ns);

  Model model_;
  optcon::PredictionConfig prediction_;
  Solver solver_;
  int steps_;
  bool warm_start_;
  optcon::LqrController<Model> lqr_;
  Gain lqr_gain_;
  Gain fallback_gain_;
  StatePredictor<Model> predictor_;
  std::vector<BallbotSchedule> schedules_;  // three: in force, the one before, the one being made
  int current_ = 0, previous_ = 1, spare_ = 2;
  std::uint64_t current_from_ns_ = 0;
  std::vector<Gain> warm_;
  PredictionErrorTracker<nx> tracker_;
  std::uint64_t seq_ = 0;
  SolveOutcome outcome_;
  // What apply() scales and falls back to: the configuration's diagonals and iLQG settings.
  State configured_q_, configured_h_;
  Input configured_r_;
  optcon::IlqgSettings configured_ilqg_;
  std::uint64_t settings_version_ = 0;
};

}  // namespace amc::mpc
