#pragma once

// iLQG (Todorov & Li 2005; here in the form of Tassa, Erez & Todorov 2012,
// "Synthesis and stabilization of complex behaviors through online
// trajectory optimization") for any DynamicsModel discretized with RK4 and any
// CostFunction. The problem is
//   min J = h(x_N) + sum_{k<N} dt l(x_k, u_k)   s.t.  x_{k+1} = F(x_k, u_k),  x_0 given,
// with F the RK4 step; the dynamics enter through their exact first
// derivatives (no second-order dynamics terms, as in Tassa et al.).
// With input limits (set_input_limits) the problem also has
// lower <= u_k <= upper, solved as in Tassa, Mansard & Todorov 2014
// ("Control-limited differential dynamic programming"): each backward step
// minimizes its quadratic model of Q over the box (box_qp.hpp), the feedback
// gains are zero in the inputs clamped at a limit, and every rollout clamps
// its inputs to the limits. When the initial policy asks for more than the
// limits somewhere, its clipped rollout can be a poor start (a robot that
// falls because its LQR saturates): then the first iteration ignores the
// limits, and the solve goes on from the better of two feasible
// trajectories, the clipped rollouts of the initial policy and of that
// iteration's (see solve_from).
//
// One iteration: linearize F along the nominal trajectory (exact RK4
// Jacobians; four steps at once for a LaneSecondOrderModel), expand the cost
// to second order, run the backward Riccati pass with Levenberg-Marquardt
// regularization of Q_uu, then a forward pass with a
// backtracking line search that accepts a step when the actual cost reduction
// is a large enough share of the reduction the quadratic model predicts.
//
// Layout (Crocoddyl style): the description -- Rk4Discretization (model and
// step length), cost, settings -- is separate from the per-step data (stored
// by value, sized to a capacity at construction). A solve sets its horizon
// (steps <= capacity), may follow changes of weights, goal, model or settings,
// and allocates nothing.
//
// Output: the time-indexed affine policy of the paper's eq. (2),
// u_k = G_k [1; x] with G_k = K(t_k)^T (nu x (nx + 1)), and the nominal
// trajectory (x_0..x_N, u_0..u_{N-1}), which is exactly the rollout of that
// policy from x_0.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "amc/model/model.hpp"
#include "amc/model/rk4_discretization.hpp"
#include "amc/model/small_ldlt.hpp"
#include "amc/optcon/box_qp.hpp"
#include "amc/optcon/cost.hpp"
#include "amc/optcon/policy.hpp"
#include "amc/optcon/step_team.hpp"

namespace amc::optcon {

enum class IterationMode {
  fixed_iterations,  // `iterations` iterations (paper: 4), fewer once the convergence test holds
  to_convergence,    // until the convergence test holds, at most `max_iterations`
};

struct IlqgSettings {
  IterationMode mode = IterationMode::fixed_iterations;
  int iterations = 4;        // fixed_iterations mode
  int max_iterations = 100;  // to_convergence mode
  // Converged (either mode) when the reduction the quadratic model predicts
  // for a full step is at most tolerance * max(1, |J|).
  double tolerance = 1e-12;

  // Levenberg-Marquardt regularization Q_uu + mu I with Tassa et al.'s
  // schedule: on failure  delta = max(factor, delta factor), mu = max(mu_min, mu delta);
  //            on success delta = min(1/factor, delta/factor), mu = mu delta, or 0 below mu_min.
  double mu_initial = 0.0;
  double mu_min = 1e-6;
  double mu_max = 1e10;  // beyond it the solve gives up (status regularization_limit)
  double mu_factor = 2.0;

  // Line search: alpha = 1, b, b^2, ... (line_search_steps values, b = line_search_factor);
  // a step is accepted when (J - J_new) / expected(alpha) > min_reduction_ratio.
  int line_search_steps = 10;
  double line_search_factor = 0.5;
  double min_reduction_ratio = 1e-4;

  // Time the phases of each solve (a few steady_clock reads per iteration).
  bool profile = false;

  // Threads of the linearization (StepTeam): the same result for any number,
  // only sooner. 1: the caller's thread alone. With more, the line search's
  // trial also runs with the helpers linearizing it behind it (the next
  // iteration's linearization, kept when the trial is accepted).
  int threads = 1;

  // Wall-time budget of a solve (s); 0: none. An iteration starts only when
  // it is predicted to end within the budget (from the last iteration's
  // duration, or, before the first, from the previous solve's time per step
  // and iteration, lowered by a quarter, down to the fastest one measured,
  // at each solve it stops before its first iteration), and a line search
  // tries a further step size only when one more trial fits; otherwise the
  // solve returns its best accepted iterate with status time_budget. The
  // first solve of a solver has nothing to predict its first iteration from:
  // that one runs unless the budget is spent already.
  double max_solve_time_s = 0.0;
};

// Throws std::invalid_argument naming the first bad field.
inline void validate(const IlqgSettings& settings);

enum class IlqgStatus {
  iterations_done,          // fixed_iterations: all iterations ran
  converged,                // the convergence test holds (fixed_iterations: before the last iteration)
  iteration_limit,          // to_convergence: max_iterations ran without converging
  regularization_limit,     // mu exceeded mu_max; the last accepted trajectory is returned
  initial_rollout_diverged, // the initial policy's rollout is not finite; policy = initial policy
  time_budget               // the next iteration (or step size) would have crossed max_solve_time_s;
                            // the best accepted trajectory is returned
};

inline const char* to_string(IlqgStatus status);

// Wall time per phase of one solve (seconds); filled only with settings.profile.
struct IlqgPhaseTimes {
  double dynamics = 0.0;  // linearization: RK4 steps with exact Jacobians
  double cost = 0.0;      // second-order cost expansion
  double backward = 0.0;  // Riccati pass, including retries with larger mu
  double forward = 0.0;   // rollouts: the initial one and every line-search trial (RK4 steps + cost values);
                          // with a team, also the next iteration's linearization and cost expansion, which
                          // then run behind the trial (pipelined)
  double total = 0.0;     // the whole solve; total minus the four phases is bookkeeping (policy assembly, swaps)
};

struct IlqgResult {
  IlqgStatus status = IlqgStatus::iterations_done;
  int iterations = 0;                 // linearize + backward + line search cycles run
  int accepted_steps = 0;             // line searches that accepted a step
  double initial_cost = 0.0;          // J of the initial policy's rollout
  double cost = 0.0;                  // J of the returned nominal trajectory
  double expected_reduction = 0.0;    // full-step prediction of the last backward pass
  double last_step_size = 0.0;        // alpha of the last accepted step (0 when none)
  double mu = 0.0;                    // regularization at the end
  int inputs_at_limits = 0;           // entries u_k(i) of the returned nominal at an input limit
  bool relaxed_start = false;         // with limits: the first iteration ran without them (the initial
                                      // policy's rollout left them) and its clipped rollout was the better start
  IlqgPhaseTimes times;
};

template <model::DynamicsModel Model, CostFunction Cost>
  requires(Cost::nx == Model::nx && Cost::nu == Model::nu)
class Ilqg {
 public:
  static constexpr int nx = Model::nx;
  static constexpr int nu = Model::nu;
  using State = typename Model::State;
  using Input = typename Model::Input;
  using StateMatrix = typename Model::StateMatrix;
  using InputMatrix = typename Model::InputMatrix;
  using Gain = AffineGain<nx, nu>;
  // Row-major, so that K^T in the backward pass is a plain column-major operand.
  using FeedbackGain = Eigen::Matrix<double, nu, nx, Eigen::RowMajor>;
  using Dynamics = model::Rk4Discretization<Model>;

  // A cost with constant running Hessians has them once per solve (hessians()),
  // and each step only its gradient.
  static constexpr bool kConstantHessians = ConstantRunningHessians<Cost>;
  using RunningHessians = RunningCostHessians<nx, nu>;
  using StepCost = std::conditional_t<kConstantHessians, RunningCostGradient<nx, nu>, RunningCostDerivatives<nx, nu>>;

  // Everything the backward pass needs at step k, and what it leaves there.
  struct alignas(64) StepData {
    StateMatrix A;                           // dF/dx at (x_k, u_k)
    InputMatrix B;                           // dF/du
    StepCost cost;                           // of dt l, at (x_k, u_k)
    FeedbackGain K;                          // du = k + K dx
    Input k;
  };

  // Scratch of the backward pass; holds V_x, V_xx of the step after the current one.
  struct BackwardWorkspace {
    State Vx;
    StateMatrix Vxx;
    StateMatrix VxxA;
    InputMatrix VxxB;
    State Qx;
    Input Qu;
    StateMatrix Qxx;
    Eigen::Matrix<double, nu, nu> Quu;
    Eigen::Matrix<double, nu, nu> Quu_reg;
    Eigen::Matrix<double, nu, nx, Eigen::RowMajor> Qux;  // row-major as FeedbackGain
    Eigen::Matrix<double, nu, nx> QuuK_Qux;
    Input Quuk_Qu;
    BoxQpSolution<nu> qp;  // with input limits, when the unconstrained step leaves them
  };

  Ilqg(const Dynamics& dynamics, const Cost& cost, int capacity, const IlqgSettings& settings = {})
      : dynamics_(dynamics), cost_(cost), settings_(settings), capacity_(capacity) {
    if (capacity < 1) throw std::invalid_argument("Ilqg: capacity must be at least one step");
    validate(settings);
    const auto n = static_cast<std::size_t>(capacity);
    steps_data_.resize(n);
    x_.resize(n + 1);
    x_trial_.resize(n + 1);
    u_.resize(n);
    u_trial_.resize(n);
    policy_.resize(n);
    make_team();
  }

  // --- the description; changes take effect at the next solve -------------
  Cost& cost() { return cost_; }
  const Cost& cost() const { return cost_; }
  // The running Hessians of dt l every step shares, with kConstantHessians;
  // set at each solve's start.
  const RunningHessians& hessians() const { return hessians_; }
  const Dynamics& dynamics() const { return dynamics_; }
  void set_dynamics(const Dynamics& dynamics) { dynamics_ = dynamics; }
  const IlqgSettings& settings() const { return settings_; }
  // A new thread count starts a new team (threads, allocation): between solves.
  void set_settings(const IlqgSettings& settings) {
    validate(settings);
    const bool new_team = settings.threads != settings_.threads;
    settings_ = settings;
    if (new_team) make_team();
  }
  int capacity() const { return capacity_; }

  // Input limits lower <= u <= upper (entries may be infinite); throws
  // std::invalid_argument unless lower <= upper and neither is NaN. Without
  // a finite entry the solver is the unconstrained one.
  void set_input_limits(const Input& lower, const Input& upper) {
    for (int i = 0; i < nu; ++i) {
      if (!(lower(i) <= upper(i))) throw std::invalid_argument("Ilqg::set_input_limits: needs lower <= upper, not NaN");
    }
    u_lower_ = lower;
    u_upper_ = upper;
    limited_ = lower.array().isFinite().any() || upper.array().isFinite().any();
  }
  void clear_input_limits() {
    u_lower_.setConstant(-std::numeric_limits<double>::infinity());
    u_upper_.setConstant(std::numeric_limits<double>::infinity());
    limited_ = false;
  }
  bool input_limited() const { return limited_; }
  const Input& input_lower() const { return u_lower_; }
  const Input& input_upper() const { return u_upper_; }

  // Optimize the policy over `steps` steps of dynamics().step_length() from x0,
  // starting from the rollout of a time-constant affine policy (e.g. LQR).
  const IlqgResult& solve(const State& x0, int steps, const Gain& initial_policy) {
    return solve_from(x0, steps, [&](int) -> const Gain& { return initial_policy; });
  }

  // The same from a time-varying affine policy u_k = G_k [1; x], G_k =
  // initial_policy[k] for k < steps (e.g. the previous solve's policy, shifted:
  // a warm start). The array must not be this solver's own policy storage.
  const IlqgResult& solve(const State& x0, int steps, const Gain* initial_policy) {
    return solve_from(x0, steps, [&](int k) -> const Gain& { return initial_policy[k]; });
  }

 private:
  // policy_at(k) -> const Gain&: the initial policy's gain at step k.
  template <class PolicyAt>
  const IlqgResult& solve_from(const State& x0, int steps, PolicyAt&& policy_at) {
    if (steps < 1 || steps > capacity_) throw std::invalid_argument("Ilqg::solve: steps must be in [1, capacity]");
    using Clock = std::chrono::steady_clock;
    const bool profile = settings_.profile;
    const double budget = settings_.max_solve_time_s;
    const Clock::time_point solve_start = profile || budget > 0.0 ? Clock::now() : Clock::time_point{};
    auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - solve_start).count(); };
    Clock::time_point mark = solve_start;
    // Seconds since the last mark, added to `phase`.
    auto lap = [&](double& phase) {
      if (!profile) return;
      const Clock::time_point now = Clock::now();
      phase += std::chrono::duration<double>(now - mark).count();
      mark = now;
    };
    // Start the next phase here: what ran since the last lap counts as "rest".
    auto skip = [&] {
      if (profile) mark = Clock::now();
    };

    steps_ = steps;
    result_ = IlqgResult{};
    IlqgPhaseTimes& times = result_.times;
    if constexpr (kConstantHessians) {
      cost_.running_hessians(hessians_);
      scale_hessians(hessians_);
    }

    // The initial policy as "nominal + feedback", so that the policy assembled
    // at the end is the initial one if no iteration succeeds.
    x_[0] = x0;
    for (int k = 0; k < steps; ++k) {
      StepData& s = steps_data_[static_cast<std::size_t>(k)];
      s.K = policy_at(k).template rightCols<nx>();
      s.k.setZero();
    }
    // The initial policy as the result: its rollout diverged (J not finite).
    auto diverged = [&](double J_bad) -> const IlqgResult& {
      result_.status = IlqgStatus::initial_rollout_diverged;
      for (int k = 0; k < steps; ++k) policy_[static_cast<std::size_t>(k)] = policy_at(k);
      result_.cost = J_bad;
      if (profile) times.total = std::chrono::duration<double>(Clock::now() - solve_start).count();
      return result_;
    };
    // linearized: the nominal's linearization and cost expansion are done
    // already, the rollout (or, later, the accepted trial of the last
    // iteration) was pipelined, with a team of threads. The rollout is not
    // with a budget: alone, it tells how long a solve's steps take before any
    // iteration.
    double J = 0.0;
    bool linearized = false;
    if (team_->size() > 1 && budget <= 0.0) {
      auto rollout = [&](const auto& step_done) {
        J = rollout_affine(policy_at, false, x_, u_, step_done);
        return std::isfinite(J);
      };
      linearized = run_linearizing(rollout, x_, u_);
    } else {
      J = rollout_affine(policy_at, false, x_, u_);
    }
    // With a budget: what a rollout takes (leaving the relaxed iteration takes two).
    const double rollout_s = budget > 0.0 ? elapsed() : 0.0;
    // With limits, the initial policy's rollout as it is when it keeps within
    // them; else iterate once without them (relaxed) from that rollout, unless
    // it diverges: then from the clipped one.
    bool relaxed = false;
    if (limited_ && outside_limits()) {
      relaxed = std::isfinite(J);
      if (!relaxed) {
        J = rollout_affine(policy_at, true, x_, u_);
        linearized = false;
      }
    }
    result_.initial_cost = J;
    lap(times.forward);
    if (!std::isfinite(J)) return diverged(J);
    // Leaves the relaxed iteration: the nominal becomes the better of the
    // clipped rollouts of the policy it made (alpha = 0: u_k + K_k (x - x_k))
    // and of the initial policy (the latter alone when the budget stopped the
    // solve before the iteration). False when neither is finite.
    auto leave_relaxed = [&]() -> bool {
      relaxed = false;
      if (result_.iterations == 0) {
        J = rollout_affine(policy_at, true, x_, u_);
        result_.initial_cost = J;
        return std::isfinite(J);
      }
      const double J_relaxed = forward_pass(0.0, true);
      std::swap(x_, x_trial_);
      std::swap(u_, u_trial_);
      const double J_initial = rollout_affine(policy_at, true, x_trial_, u_trial_);
      result_.initial_cost = J_initial;
      if (std::isfinite(J_relaxed) && !(J_initial < J_relaxed)) {
        J = J_relaxed;
        result_.relaxed_start = true;
        return true;
      }
      std::swap(x_, x_trial_);
      std::swap(u_, u_trial_);
      for (int k = 0; k < steps; ++k) {
        StepData& s = steps_data_[static_cast<std::size_t>(k)];
        s.K = policy_at(k).template rightCols<nx>();
      }
      J = J_initial;
      return std::isfinite(J);
    };

    double mu = settings_.mu_initial;
    double delta = 1.0;
    const double f0 = settings_.mu_factor;
    auto increase_mu = [&] {
      delta = std::max(f0, delta * f0);
      mu = std::max(settings_.mu_min, mu * delta);
    };
    auto decrease_mu = [&] {
      delta = std::min(1.0 / f0, delta / f0);
      mu = mu * delta > settings_.mu_min ? mu * delta : 0.0;
    };

    const bool to_convergence = settings_.mode == IterationMode::to_convergence;
    const int max_iterations = to_convergence ? settings_.max_iterations : settings_.iterations;
    result_.status = to_convergence ? IlqgStatus::iteration_limit : IlqgStatus::iterations_done;
    // With a budget: the predicted duration of an iteration up to its first
    // line-search trial, and of one trial.
    double iteration_s = seconds_per_step_iteration_ * steps;
    double trial_s = 0.0;
    double iteration_start = 0.0;
    while (result_.iterations < max_iterations) {
      if (budget > 0.0) {
        iteration_start = elapsed();
        if (iteration_start + iteration_s + (relaxed ? 2.0 * rollout_s : 0.0) > budget) {
          // Cut before any iteration by the last solve's figure alone: lower
          // it towards the fastest one measured, so that one slow iteration
          // (a preempted thread) cannot stop every later solve from iterating
          // and measuring again, while a budget too short for even the
          // fastest iteration is never overrun by trying.
          if (result_.iterations == 0) {
            seconds_per_step_iteration_ =
                std::max(fastest_seconds_per_step_iteration_, 0.75 * seconds_per_step_iteration_);
          }
          result_.status = IlqgStatus::time_budget;
          break;
        }
      }
      ++result_.iterations;
      if (!linearized) {
        linearize();
        lap(times.dynamics);
        expand_cost();
        lap(times.cost);
      }
      linearized = false;

      double dV1 = 0.0, dV2 = 0.0;
      const bool with_limits = limited_ && !relaxed;
      bool backward_ok = backward_pass(mu, with_limits, dV1, dV2);
      while (!backward_ok && mu <= settings_.mu_max) {
        increase_mu();
        backward_ok = mu <= settings_.mu_max && backward_pass(mu, with_limits, dV1, dV2);
      }
      lap(times.backward);
      if (!backward_ok) {
        result_.status = IlqgStatus::regularization_limit;
        break;
      }
      result_.expected_reduction = -(dV1 + dV2);
      // Converged, in either mode: no step can lower the cost by more than
      // rounding, so the iterations left would only burn time (a line search
      // of rejected trials each, at the goal).
      if (result_.expected_reduction <= settings_.tolerance * std::max(1.0, std::abs(J))) {
        // Converged without the limits: go on with them from the clipped trajectory.
        if (relaxed) {
          if (!leave_relaxed()) break;
          skip();
          continue;
        }
        result_.status = IlqgStatus::converged;
        break;
      }

      bool accepted = false;
      bool out_of_time = false;
      double alpha = 1.0;
      double trial_start = 0.0;
      const bool pipeline =
          team_->size() > 1 && !relaxed && (to_convergence || result_.iterations < max_iterations);
      for (int trial = 0; trial < settings_.line_search_steps; ++trial, alpha *= settings_.line_search_factor) {
        if (budget > 0.0) {
          trial_start = elapsed();
          if (trial > 0 && trial_start + trial_s > budget) {
            out_of_time = true;
            break;
          }
        }
        const double expected = -alpha * (dV1 + alpha * dV2);
        auto acceptable = [&](double J_new) {
          const double actual = J - J_new;
          const double ratio = expected > 0.0 ? actual / expected : (actual > 0.0 ? 1.0 : -1.0);
          return std::isfinite(J_new) && ratio > settings_.min_reduction_ratio;
        };
        bool ok = false;
        const double J_new =
            pipeline ? forward_pass_linearizing(alpha, with_limits, acceptable, ok) : forward_pass(alpha, with_limits);
        if (!pipeline) ok = acceptable(J_new);
        if (budget > 0.0) {
          const double now = elapsed();
          trial_s = now - trial_start;
          if (trial == 0) {
            iteration_s = now - iteration_start;
            seconds_per_step_iteration_ = iteration_s / steps;
            fastest_seconds_per_step_iteration_ =
                fastest_seconds_per_step_iteration_ > 0.0
                    ? std::min(fastest_seconds_per_step_iteration_, seconds_per_step_iteration_)
                    : seconds_per_step_iteration_;
          }
        }
        if (ok) {
          J = J_new;
          accepted = true;
          linearized = pipeline;
          break;
        }
      }
      if (accepted) {
        std::swap(x_, x_trial_);
        std::swap(u_, u_trial_);
        ++result_.accepted_steps;
        result_.last_step_size = alpha;
        decrease_mu();
      }
      if (relaxed && !leave_relaxed()) break;
      lap(times.forward);
      if (!accepted && out_of_time) {
        result_.status = IlqgStatus::time_budget;
        break;
      }
      if (!accepted) {
        increase_mu();
        if (mu > settings_.mu_max) {
          result_.status = IlqgStatus::regularization_limit;
          break;
        }
      }
      skip();
    }
    // Stopped within the relaxed iteration (budget, regularization,
    // convergence): its nominal may leave the limits.
    if (relaxed) leave_relaxed();
    if (!std::isfinite(J)) return diverged(J);

    // u = u_k + K_k (x - x_k) around the nominal: the rollout of this policy
    // from x0 is the nominal trajectory (the accepted step, alpha included).
    for (int k = 0; k < steps; ++k) {
      const auto i = static_cast<std::size_t>(k);
      affine_gain_around<nx, nu>(steps_data_[i].K, x_[i], u_[i], policy_[i]);
    }
    if (limited_) {
      for (int k = 0; k < steps; ++k) {
        const Input& u = u_[static_cast<std::size_t>(k)];
        result_.inputs_at_limits +=
            static_cast<int>(((u.array() == u_lower_.array()) || (u.array() == u_upper_.array())).count());
      }
    }
    result_.cost = J;
    result_.mu = mu;
    if (profile) times.total = std::chrono::duration<double>(Clock::now() - solve_start).count();
    return result_;
  }

 public:
  // --- the last solve's output ----------------------------------------------
  int steps() const { return steps_; }
  const Gain& policy(int k) const { return policy_[static_cast<std::size_t>(k)]; }  // k < steps()
  const State& state(int k) const { return x_[static_cast<std::size_t>(k)]; }       // k <= steps()
  const Input& input(int k) const { return u_[static_cast<std::size_t>(k)]; }       // k < steps()
  const IlqgResult& result() const { return result_; }

  // J = h(x_N) + sum dt l(x_k, u_k) of a trajectory (steps() steps, as the solver counts it).
  double trajectory_cost(const State* x, const Input* u, int steps) const {
    const double dt = dynamics_.step_length();
    double J = 0.0;
    for (int k = 0; k < steps; ++k) J += dt * cost_.running(x[k], u[k]);
    return J + cost_.terminal(x[steps]);
  }

  // --- the per-step kernels, public so that the benchmark times exactly them ---
  // One backward step: from V_x, V_xx of step k+1 in ws to those of step k;
  // writes K, k into s and adds to the expected-reduction terms. False when
  // Q_uu + mu I is not positive definite. h: the step's running Hessians
  // (dt l), hessians() or s.cost.
  static bool backward_step(StepData& s, const RunningHessians& h, double mu, BackwardWorkspace& ws, double& dV1,
                            double& dV2) {
    expand_q(s, h, mu, ws);
    const model::SmallLdlt<nu> ldlt(ws.Quu_reg);
    if (!ldlt.positive_definite()) return false;
    s.k = -ws.Qu;
    ldlt.solveInPlace(s.k);
    s.K = -ws.Qux;
    ldlt.solveInPlace(s.K);
    update_value(s, ws, mu == 0.0, dV1, dV2);
    return true;
  }

  // The same with lower <= u + k <= upper (u: the nominal input of the step):
  // k minimizes the quadratic model of Q over the box, and K is zero in the
  // rows of the inputs clamped at a limit. When the unconstrained k keeps
  // within the limits it is that minimum, and the step is backward_step's.
  static bool backward_step(StepData& s, const RunningHessians& h, const Input& u, const Input& lower,
                            const Input& upper, double mu, BackwardWorkspace& ws, double& dV1, double& dV2) {
    expand_q(s, h, mu, ws);
    const model::SmallLdlt<nu> ldlt(ws.Quu_reg);
    if (!ldlt.positive_definite()) return false;
    s.k = -ws.Qu;
    ldlt.solveInPlace(s.k);
    const Input k_lower = lower - u;
    const Input k_upper = upper - u;
    bool exact_gains = mu == 0.0;
    if (((s.k.array() >= k_lower.array()) && (s.k.array() <= k_upper.array())).all()) {
      s.K = -ws.Qux;
      ldlt.solveInPlace(s.K);
    } else {
      exact_gains = false;
      solve_box_qp<nu>(ws.Quu_reg, ws.Qu, k_lower, k_upper, s.k, ws.qp);
      if (!ws.qp.ok()) return false;
      s.k = ws.qp.x;
      s.K = -ws.Qux;
      for (int i = 0; i < nu; ++i) {
        if (ws.qp.clamped & (1u << i)) s.K.row(i).setZero();
      }
      ws.qp.free_factor.solveInPlace(s.K);
    }
    update_value(s, ws, exact_gains, dV1, dV2);
    return true;
  }

 private:
  // out += L^T R in the lower triangle of out (the columns J.. of it), L and R
  // with nx columns: half the products of a symmetric result.
  template <int J = 0, class L, class R>
  static void add_lower_product(StateMatrix& out, const L& left, const R& right) {
    if constexpr (J < nx) {
      out.col(J).template tail<nx - J>().noalias() +=
          left.template rightCols<nx - J>().transpose().lazyProduct(right.col(J));
      add_lower_product<J + 1>(out, left, right);
    }
  }

  // Q's expansion at step k from V_x, V_xx of step k+1; Q_uu + mu I into
  // Quu_reg; of Q_xx (symmetric) only the lower triangle.
  static void expand_q(const StepData& s, const RunningHessians& h, double mu, BackwardWorkspace& ws) {
    // lazyProduct throughout: Eigen's default product would send these small
    // fixed-size products to its GEMM kernel, about twice as slow here.
    ws.VxxA.noalias() = ws.Vxx.lazyProduct(s.A);
    ws.VxxB.noalias() = ws.Vxx.lazyProduct(s.B);
    ws.Qx = s.cost.lx;
    ws.Qx.noalias() += s.A.transpose().lazyProduct(ws.Vx);
    ws.Qu = s.cost.lu;
    ws.Qu.noalias() += s.B.transpose().lazyProduct(ws.Vx);
    ws.Qxx = h.lxx;
    add_lower_product(ws.Qxx, s.A, ws.VxxA);
    ws.Qux = h.lux;
    ws.Qux.noalias() += s.B.transpose().lazyProduct(ws.VxxA);
    ws.Quu = h.luu;
    ws.Quu.noalias() += s.B.transpose().lazyProduct(ws.VxxB);
    ws.Quu_reg = ws.Quu;
    ws.Quu_reg.diagonal().array() += mu;
  }

  // V_x, V_xx of step k from Q and the gains (into ws), and the expected-reduction terms.
  // exact_gains: k = -Q_uu^-1 Q_u and K = -Q_uu^-1 Q_ux (no regularization,
  // no clamped input), where the terms in Q_uu k + Q_u and Q_uu K + Q_ux
  // vanish (to rounding, ~1e-16 relative) and are left out.
  static void update_value(const StepData& s, BackwardWorkspace& ws, bool exact_gains, double& dV1, double& dV2) {
    ws.Quuk_Qu.noalias() = ws.Quu.lazyProduct(s.k);
    dV1 += s.k.dot(ws.Qu);
    dV2 += 0.5 * s.k.dot(ws.Quuk_Qu);
    ws.Vx = ws.Qx;
    ws.Vx.noalias() += ws.Qux.transpose().lazyProduct(s.k);
    // V_xx is symmetric (the sum of the terms, not each one): its lower
    // triangle, then mirrored, so that it is exactly symmetric; rounding
    // asymmetry would grow over the horizon.
    ws.Vxx = ws.Qxx;
    add_lower_product(ws.Vxx, ws.Qux, s.K);
    if (!exact_gains) {
      // Tassa et al. eq. (11): the value function of the regularized (or
      // clamped) gains under the true Q.
      ws.Quuk_Qu += ws.Qu;
      ws.QuuK_Qux.noalias() = ws.Quu.lazyProduct(s.K);
      ws.QuuK_Qux += ws.Qux;
      ws.Vx.noalias() += s.K.transpose().lazyProduct(ws.Quuk_Qu);
      add_lower_product(ws.Vxx, s.K, ws.QuuK_Qux);
    }
    ws.Vxx.template triangularView<Eigen::StrictlyUpper>() = ws.Vxx.transpose();
  }

 public:
  // One forward step: u_new = u + alpha k + K (x_new - x), x_next = F(x_new, u_new);
  // returns dt l(x_new, u_new).
  static double forward_step(const Dynamics& dynamics, const Cost& cost, const StepData& s, const State& x,
                            const Input& u, double alpha, const State& x_new, Input& u_new, State& x_next) {
    trial_input(s, x, u, alpha, x_new, u_new);
    dynamics.step(x_new, u_new, x_next);
    return dynamics.step_length() * cost.running(x_new, u_new);
  }

  // u_new = u + alpha k + K (x_new - x)
  static void trial_input(const StepData& s, const State& x, const Input& u, double alpha, const State& x_new,
                          Input& u_new) {
    const State dx = x_new - x;
    u_new = u;
    u_new += alpha * s.k;
    u_new.noalias() += s.K.lazyProduct(dx);
  }

  // The same with u_new clamped to [lower, upper].
  static double forward_step(const Dynamics& dynamics, const Cost& cost, const StepData& s, const State& x,
                            const Input& u, double alpha, const State& x_new, const Input& lower,
                            const Input& upper, Input& u_new, State& x_next) {
    trial_input(s, x, u, alpha, x_new, u_new);
    u_new = u_new.cwiseMax(lower).cwiseMin(upper);
    dynamics.step(x_new, u_new, x_next);
    return dynamics.step_length() * cost.running(x_new, u_new);
  }

 private:
  // x_k, u_k from x_0 = x_[0] under u = G_k [1; x], G_k = policy_at(k), with
  // u clamped to the limits when `clamp`; step_done(k) after step k; returns J.
  struct NoStepDone {
    void operator()(int) const {}
  };
  template <class PolicyAt, class StepDone = NoStepDone>
  double rollout_affine(PolicyAt& policy_at, bool clamp, std::vector<State>& x, std::vector<Input>& u,
                        const StepDone& step_done = {}) {
    const double dt = dynamics_.step_length();
    double J = 0.0;
    x[0] = x_[0];
    for (int k = 0; k < steps_; ++k) {
      const auto i = static_cast<std::size_t>(k);
      apply_affine_gain<nx, nu>(policy_at(k), x[i], u[i]);
      if (clamp) u[i] = u[i].cwiseMax(u_lower_).cwiseMin(u_upper_);
      dynamics_.step(x[i], u[i], x[i + 1]);
      J += dt * cost_.running(x[i], u[i]);
      step_done(k);
    }
    return J + cost_.terminal(x[static_cast<std::size_t>(steps_)]);
  }

  // Whether an input of the nominal leaves the limits.
  bool outside_limits() const {
    for (int k = 0; k < steps_; ++k) {
      const Input& u = u_[static_cast<std::size_t>(k)];
      if (((u.array() < u_lower_.array()) || (u.array() > u_upper_.array())).any()) return true;
    }
    return false;
  }

  void make_team() {
    team_ = std::make_unique<StepTeam>(settings_.threads);
    // One workspace per member, of the kind linearize() uses for this model.
    if constexpr (model::LaneSecondOrderModel<Model>) lane_ws_.resize(static_cast<std::size_t>(settings_.threads));
    else rk4_ws_.resize(static_cast<std::size_t>(settings_.threads));
  }

  // Steps of a linearization block: four (one per lane of a
  // LaneSecondOrderModel), the same whatever the team's size, so that the
  // result does not depend on it.
  static constexpr int kBlock = model::Lanes::size;
  int blocks() const { return (steps_ + kBlock - 1) / kBlock; }

  // A and B of the steps of block b along (x, u), with member's workspace.
  // For a lane model the last block repeats its last step in the lanes past
  // the horizon.
  void linearize_block(int b, int member, const std::vector<State>& x, const std::vector<Input>& u) {
    // What this block writes (A, B, the cost's part), fetched for writing at
    // once: with a team the lines are often in another core's cache, and
    // fetching them one store at a time costs more than the block's arithmetic.
    if (team_->size() > 1) {
      for (int k = kBlock * b; k < std::min(kBlock * (b + 1), steps_); ++k) {
        const StepData& s = steps_data_[static_cast<std::size_t>(k)];
        prefetch_lines<true>(&s.A, &s.K);
      }
    }
    if constexpr (model::LaneSecondOrderModel<Model>) {
      LaneLinearization& w = lane_ws_[static_cast<std::size_t>(member)];
      for (int l = 0; l < kBlock; ++l) {
        const auto i = static_cast<std::size_t>(std::min(kBlock * b + l, steps_ - 1));
        w.x.set_lane(l, x[i]);
        w.u.set_lane(l, u[i]);
      }
      dynamics_.step_with_jacobians(w.x, w.u, w.x_next, w.A, w.B, w.rk4);
      for (int l = 0; l < kBlock && kBlock * b + l < steps_; ++l) {
        StepData& s = steps_data_[static_cast<std::size_t>(kBlock * b + l)];
        w.A.get_lane(l, s.A);
        w.B.get_lane(l, s.B);
      }
    } else {
      model::Rk4Workspace<Model>& ws = rk4_ws_[static_cast<std::size_t>(member)];
      State x_next;
      for (int k = kBlock * b; k < std::min(kBlock * (b + 1), steps_); ++k) {
        const auto i = static_cast<std::size_t>(k);
        StepData& s = steps_data_[i];
        dynamics_.step_with_jacobians(x[i], u[i], x_next, s.A, s.B, ws);
      }
    }
  }

  // The blocks are independent: each member of the team takes a chunk of them.
  void linearize() {
    auto chunk = [this](int begin, int end, int member) {
      for (int b = begin; b < end; ++b) linearize_block(b, member, x_, u_);
    };
    team_->run(blocks(), chunk);
  }

  // The running cost's expansion at step i of (x, u), times dt, into
  // steps_data_[i].cost: the gradient, and the Hessians unless constant.
  void expand_cost_at(std::size_t i, const std::vector<State>& x, const std::vector<Input>& u) {
    const double dt = dynamics_.step_length();
    StepCost& d = steps_data_[i].cost;
    if constexpr (kConstantHessians) {
      cost_.running_gradient(x[i], u[i], d);
    } else {
      cost_.running_derivatives(x[i], u[i], d);
      scale_hessians(d);
    }
    d.l *= dt;
    d.lx *= dt;
    d.lu *= dt;
  }

  // Hessians of l into those of dt l.
  void scale_hessians(RunningHessians& h) const {
    const double dt = dynamics_.step_length();
    h.lxx *= dt;
    h.luu *= dt;
    h.lux *= dt;
  }

  const RunningHessians& hessians_at(std::size_t i) const {
    if constexpr (kConstantHessians) return hessians_;
    else return steps_data_[i].cost;
  }

  // A line-search trial (forward_pass) with the next iteration's first two
  // phases behind it (run_linearizing), kept when accept(J_new) accepts it.
  // Returns the trial's J; `accepted` says what accept said.
  template <class Accept>
  double forward_pass_linearizing(double alpha, bool clamp, Accept&& accept, bool& accepted) {
    double J_new = 0.0;
    auto trial = [&](const auto& step_done) {
      J_new = forward_pass(alpha, clamp, step_done);
      return accept(J_new);
    };
    accepted = run_linearizing(trial, x_trial_, u_trial_);
    return J_new;
  }

  // trial(step_done) on a helper, computing (x, u) and calling step_done(k)
  // after step k, while the caller (and the other helpers) linearize (x, u)
  // and expand its cost behind it, a block as soon as the trial has passed
  // it; its thread joins them when trial returns true (accepted: the
  // terminal cost expanded too), else the work is abandoned. The trial runs
  // on a helper so that A, B and the cost, the most data, are written where
  // the backward pass reads them: the trial's thread reads only K, k and
  // writes x, u. The blocks are linearize()'s and the expansion
  // expand_cost()'s, so the result is the same to the bit. Returns what
  // trial returned.
  template <class Trial>
  bool run_linearizing(Trial& trial, const std::vector<State>& x, const std::vector<Input>& u) {
    constexpr int trial_member = 1;
    const int n_blocks = blocks();
    trial_ready_.store(0, std::memory_order_relaxed);
    next_block_.store(0, std::memory_order_relaxed);
    trial_cancelled_.store(false, std::memory_order_relaxed);
    bool accepted = false;
    auto body = [&](int, int, int member) {
      if (member == trial_member) {
        auto step_done = [this](int k) {
          if (k % kBlock == kBlock - 1 || k == steps_ - 1) trial_ready_.store(k + 1, std::memory_order_release);
        };
        accepted = trial(step_done);
        if (!accepted) {
          trial_cancelled_.store(true, std::memory_order_relaxed);
          return;
        }
        cost_.terminal_derivatives(x[static_cast<std::size_t>(steps_)], terminal_);
      }
      // The trial's progress is read again only when a block needs more of it:
      // each read takes the line from the core running the trial.
      int ready = 0;
      for (;;) {
        const int b = next_block_.fetch_add(1, std::memory_order_relaxed);
        if (b >= n_blocks) return;
        const int needed = std::min(kBlock * (b + 1), steps_);
        while (ready < needed) {
          if (trial_cancelled_.load(std::memory_order_relaxed)) return;
          ready = trial_ready_.load(std::memory_order_acquire);
          if (ready < needed) cpu_relax();
        }
        if (trial_cancelled_.load(std::memory_order_relaxed)) return;
        // The next block's trial states, if done, on their way while this one is computed.
        for (int k = needed; k < std::min(needed + kBlock, ready); ++k) {
          __builtin_prefetch(&x[static_cast<std::size_t>(k)]);
          __builtin_prefetch(&u[static_cast<std::size_t>(k)]);
        }
        linearize_block(b, member, x, u);
        for (int k = kBlock * b; k < needed; ++k) expand_cost_at(static_cast<std::size_t>(k), x, u);
      }
    };
    team_->run(2 * team_->size(), body);
    return accepted;
  }

  void expand_cost() {
    for (int k = 0; k < steps_; ++k) expand_cost_at(static_cast<std::size_t>(k), x_, u_);
    cost_.terminal_derivatives(x_[static_cast<std::size_t>(steps_)], terminal_);
  }

  // with_limits: the control-limited steps (box QP), else the unconstrained ones.
  bool backward_pass(double mu, bool with_limits, double& dV1, double& dV2) {
    dV1 = 0.0;
    dV2 = 0.0;
    bws_.Vx = terminal_.hx;
    bws_.Vxx = terminal_.hxx;
    const bool prefetch = team_->size() > 1;
    if (with_limits) {
      for (int k = steps_ - 1; k >= 0; --k) {
        const auto i = static_cast<std::size_t>(k);
        if (prefetch && k >= 2) prefetch_backward_step(i - 2);
        if (!backward_step(steps_data_[i], hessians_at(i), u_[i], u_lower_, u_upper_, mu, bws_, dV1, dV2)) {
          return false;
        }
      }
      return true;
    }
    for (int k = steps_ - 1; k >= 0; --k) {
      const auto i = static_cast<std::size_t>(k);
      if (prefetch && k >= 2) prefetch_backward_step(i - 2);
      if (!backward_step(steps_data_[i], hessians_at(i), mu, bws_, dV1, dV2)) return false;
    }
    return true;
  }

  // A step's data into the cache ahead of the backward step at it, the gains
  // for writing. With a team the lines are often in another core's cache (A
  // and B from a linearization, K and k read by the trial), and a miss the
  // step waits for costs more than the step's arithmetic.
  void prefetch_backward_step(std::size_t i) const {
    const StepData& s = steps_data_[i];
    prefetch_lines<false>(&s, &s.K);
    prefetch_lines<true>(&s.K, &s + 1);
  }

  // Likewise ahead of a trial step: the gains it reads, the states it writes.
  void prefetch_trial_step(std::size_t i) const {
    const StepData& s = steps_data_[i];
    prefetch_lines<false>(&s.K, &s + 1);
    prefetch_lines<false>(&x_[i], &x_[i] + 1);
    prefetch_lines<false>(&u_[i], &u_[i] + 1);
    prefetch_lines<true>(&x_trial_[i + 1], &x_trial_[i + 1] + 1);
    prefetch_lines<true>(&u_trial_[i], &u_trial_[i] + 1);
  }

  // The cache lines of [begin, end), for reading or for writing.
  template <bool for_writing>
  static void prefetch_lines(const void* begin, const void* end) {
    for (auto p = reinterpret_cast<std::uintptr_t>(begin) & ~std::uintptr_t{63};
         p < reinterpret_cast<std::uintptr_t>(end); p += 64) {
      __builtin_prefetch(reinterpret_cast<const void*>(p), for_writing ? 1 : 0);
    }
  }

  // Trial trajectory into x_trial_, u_trial_, its inputs clamped to the
  // limits when `clamp`; returns its J (inf/NaN when it diverges).
  // step_done(k) after step k; with a team, what a step needs is prefetched
  // two steps ahead.
  template <class StepDone = NoStepDone>
  double forward_pass(double alpha, bool clamp, const StepDone& step_done = {}) {
    const bool prefetch = team_->size() > 1;
    x_trial_[0] = x_[0];
    double J = 0.0;
    for (int k = 0; k < steps_; ++k) {
      const auto i = static_cast<std::size_t>(k);
      if (prefetch && k + 2 < steps_) prefetch_trial_step(i + 2);
      J += trial_step(i, alpha, clamp);
      step_done(k);
    }
    return J + cost_.terminal(x_trial_[static_cast<std::size_t>(steps_)]);
  }

  // Step i of a trial, from x_trial_[i] into u_trial_[i], x_trial_[i + 1]; returns its running cost.
  double trial_step(std::size_t i, double alpha, bool clamp) {
    return clamp ? forward_step(dynamics_, cost_, steps_data_[i], x_[i], u_[i], alpha, x_trial_[i], u_lower_,
                                u_upper_, u_trial_[i], x_trial_[i + 1])
                 : forward_step(dynamics_, cost_, steps_data_[i], x_[i], u_[i], alpha, x_trial_[i], u_trial_[i],
                                x_trial_[i + 1]);
  }

  Dynamics dynamics_;
  Cost cost_;
  IlqgSettings settings_;
  int capacity_;
  Input u_lower_ = Input::Constant(-std::numeric_limits<double>::infinity());
  Input u_upper_ = Input::Constant(std::numeric_limits<double>::infinity());
  bool limited_ = false;
  int steps_ = 0;
  // Measured by solves with a budget: an iteration up to its first trial, per
  // step; the last one (lowered after a cut before any iteration) and the fastest.
  double seconds_per_step_iteration_ = 0.0;
  double fastest_seconds_per_step_iteration_ = 0.0;

  std::vector<StepData> steps_data_;
  std::vector<State> x_, x_trial_;
  std::vector<Input> u_, u_trial_;
  std::vector<Gain> policy_;
  TerminalCostDerivatives<nx> terminal_;
  RunningHessians hessians_;  // of dt l, with kConstantHessians
  // Four steps' linearization at once (LaneSecondOrderModel).
  struct LaneLinearization {
    model::LaneMatrix<nx, 1> x, x_next;
    model::LaneMatrix<nu, 1> u;
    model::LaneMatrix<nx, nx> A;
    model::LaneMatrix<nx, nu> B;
    model::Rk4LaneWorkspace<Model> rk4;
  };
  std::vector<model::Rk4Workspace<Model>> rk4_ws_;  // one per member of the team (other models)
  std::vector<LaneLinearization> lane_ws_;          // likewise, for a LaneSecondOrderModel
  std::unique_ptr<StepTeam> team_;
  // A pipelined trial (forward_pass_linearizing): steps the trial has done,
  // the next block to take, and whether the trial was rejected. A line each:
  // the trial's thread writes the first while a helper takes blocks.
  alignas(64) std::atomic<int> trial_ready_{0};
  alignas(64) std::atomic<int> next_block_{0};
  alignas(64) std::atomic<bool> trial_cancelled_{false};
  BackwardWorkspace bws_;
  IlqgResult result_;
};

inline void validate(const IlqgSettings& s) {
  auto fail = [](const char* what) { throw std::invalid_argument(std::string("IlqgSettings: ") + what); };
  if (s.iterations < 1) fail("iterations must be at least 1");
  if (s.max_iterations < 1) fail("max_iterations must be at least 1");
  if (!(s.tolerance >= 0.0)) fail("tolerance must be >= 0");
  if (!(s.mu_initial >= 0.0)) fail("mu_initial must be >= 0");
  if (!(s.mu_min > 0.0)) fail("mu_min must be > 0");
  if (!(s.mu_max > s.mu_min)) fail("mu_max must be > mu_min");
  if (!(s.mu_factor > 1.0)) fail("mu_factor must be > 1");
  if (s.line_search_steps < 1) fail("line_search_steps must be at least 1");
  if (!(s.line_search_factor > 0.0 && s.line_search_factor < 1.0)) fail("line_search_factor must be in (0, 1)");
  if (!(s.min_reduction_ratio >= 0.0 && s.min_reduction_ratio < 1.0)) fail("min_reduction_ratio must be in [0, 1)");
  if (s.threads < 1 || s.threads > 64) fail("threads must be in [1, 64]");
  if (!(s.max_solve_time_s >= 0.0 && s.max_solve_time_s <= 10.0)) fail("max_solve_time_s must be in [0, 10]");
}

inline const char* to_string(IlqgStatus status) {
  switch (status) {
    case IlqgStatus::iterations_done: return "iterations done";
    case IlqgStatus::converged: return "converged";
    case IlqgStatus::iteration_limit: return "iteration limit";
    case IlqgStatus::regularization_limit: return "regularization limit";
    case IlqgStatus::initial_rollout_diverged: return "initial rollout diverged";
    case IlqgStatus::time_budget: return "time budget";
  }
  return "unknown";
}

}  // namespace amc::optcon
