// iLQG on the ballbot and the cart-pole: convergence, first-order optimality
// (adjoint gradient, independent of the solver's own bookkeeping), the policy
// and nominal trajectory it returns, horizons, modes and regularization; and
// that a solve allocates nothing (counted by test/support's operator new),
// across solves that change the horizon, the goal, the weights (from a loaded
// configuration), the mode and profiling. One file: the ballbot's solver is
// the heaviest template of the tree to compile (some 45 s under ASan).

#include <catch2/catch.hpp>

#include <chrono>
#include <limits>

#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "amc/optcon/mpc_config.hpp"
#include "optcon_test_support.hpp"

namespace {

using namespace amc::optcon;
using amc::model::BallbotModel;
using amc::model::CartPoleModel;
using BallbotIlqg = Ilqg<BallbotModel, BallbotCost>;

// Max deviation of the rollout of the solver's policy from its nominal trajectory.
template <class Solver>
double policy_rollout_mismatch(const Solver& s) {
  typename Solver::State x = s.state(0), x_next;
  typename Solver::Input u;
  double worst = 0.0;
  for (int k = 0; k < s.steps(); ++k) {
    apply_affine_gain<Solver::nx, Solver::nu>(s.policy(k), x, u);
    worst = std::max(worst, (u - s.input(k)).cwiseAbs().maxCoeff());
    s.dynamics().step(x, u, x_next);
    x = x_next;
    worst = std::max(worst, (x - s.state(k + 1)).cwiseAbs().maxCoeff());
  }
  return worst;
}

}  // namespace

TEST_CASE("iLQG converges on the ballbot to a stationary point of the discrete problem", "[optcon][ilqg]") {
  const auto p = test::ballbot_problem();
  BallbotIlqg solver(p.rk4, p.cost, 150, test::converged_settings());
  std::vector<BallbotModel::State> x;
  std::vector<BallbotModel::Input> u;
  for (const auto& x0 : test::ballbot_initial_states()) {
    const IlqgResult& r = solver.solve(x0, 150, p.lqr.affine_gain());
    INFO("status " << to_string(r.status) << ", iterations " << r.iterations << ", J " << r.cost);
    REQUIRE(r.status == IlqgStatus::converged);
    CHECK(r.iterations <= 20);
    CHECK(r.cost < r.initial_cost);
    CHECK(r.mu == 0.0);
    test::nominal(solver, x, u);
    CHECK(solver.trajectory_cost(x.data(), u.data(), 150) == Approx(r.cost).epsilon(1e-13));
    // dJ/du = 0 at the optimum, in closed loop; the LQR guess's derivative is O(1) (next test).
    const double derivative =
        test::closed_loop_derivative(p.rk4, p.cost, x0, 150, [&](int k) -> const auto& { return solver.policy(k); });
    INFO("closed-loop dJ/deps " << derivative);
    CHECK(std::abs(derivative) < 1e-6);
    CHECK(policy_rollout_mismatch(solver) < 1e-12);
    // The robot actually goes to the goal (terminal ball position within 10 cm).
    const double r_ball = p.model.parameters().ball_radius;
    CHECK(r_ball * std::abs(x.back()(6) - p.cost.goal()(6)) < 0.1);
    CHECK(r_ball * std::abs(x.back()(8) - p.cost.goal()(8)) < 0.1);
  }
}

TEST_CASE("the LQR initial guess is far from optimal, so the optimality check can fail", "[optcon][ilqg]") {
  const auto p = test::ballbot_problem();
  IlqgSettings one = test::converged_settings();
  one.mode = IterationMode::fixed_iterations;
  one.iterations = 1;
  BallbotIlqg solver(p.rk4, p.cost, 150, one);
  const auto x0 = test::ballbot_initial_states()[2];
  const AffineGain<10, 3> G = p.lqr.affine_gain();
  const double derivative = test::closed_loop_derivative(p.rk4, p.cost, x0, 150, [&](int) -> const auto& { return G; });
  INFO("closed-loop dJ/deps of the LQR policy " << derivative);
  CHECK(std::abs(derivative) > 1e-2);
  // The initial cost the solver reports is the LQR rollout's.
  std::vector<BallbotModel::State> x(151);
  std::vector<BallbotModel::Input> u(150);
  x[0] = x0;
  for (std::size_t k = 0; k < 150; ++k) {
    p.lqr.input(x[k], u[k]);
    p.rk4.step(x[k], u[k], x[k + 1]);
  }
  const IlqgResult& r = solver.solve(x0, 150, p.lqr.affine_gain());
  CHECK(r.iterations == 1);
  CHECK(r.initial_cost == Approx(solver.trajectory_cost(x.data(), u.data(), 150)).epsilon(1e-13));
}

TEST_CASE("fixed-iteration mode runs its iterations, fewer once converged, and the cost never increases",
          "[optcon][ilqg]") {
  const auto p = test::ballbot_problem();
  IlqgSettings s;
  BallbotIlqg solver(p.rk4, p.cost, 150, s);
  const auto x0 = test::ballbot_initial_states()[1];
  double previous = INFINITY;
  int converged_after = 0;
  for (int iterations = 1; iterations <= 12; ++iterations) {
    s.iterations = iterations;
    solver.set_settings(s);
    const IlqgResult& r = solver.solve(x0, 150, p.lqr.affine_gain());
    INFO(iterations << " iterations: " << to_string(r.status) << " after " << r.iterations);
    if (r.status == IlqgStatus::converged) {
      if (converged_after == 0) converged_after = r.iterations;
      CHECK(r.iterations == converged_after);  // the same point each time: the test looks at the same numbers
      CHECK(r.expected_reduction <= s.tolerance * std::max(1.0, r.cost));
    } else {
      REQUIRE(r.status == IlqgStatus::iterations_done);
      CHECK(r.iterations == iterations);
      CHECK(converged_after == 0);
    }
    CHECK(r.cost <= previous);
    CHECK(policy_rollout_mismatch(solver) < 1e-12);
    previous = r.cost;
  }
  // From 0.5-2 m away the paper's 4 do not converge yet; 12 do.
  CHECK(converged_after > 4);
  CHECK(converged_after <= 12);
  // At the goal there is nothing to improve: one iteration finds that out.
  s.iterations = 4;
  solver.set_settings(s);
  const IlqgResult& at_goal = solver.solve(p.cost.goal(), 150, p.lqr.affine_gain());
  CHECK(at_goal.status == IlqgStatus::converged);
  CHECK(at_goal.iterations == 1);
  // The paper's 4 iterations come within 1e-6 of the converged cost (paper V-C: converges in <= 3).
  s.iterations = 4;
  solver.set_settings(s);
  const double four = solver.solve(x0, 150, p.lqr.affine_gain()).cost;
  solver.set_settings(test::converged_settings());
  const double converged = solver.solve(x0, 150, p.lqr.affine_gain()).cost;
  CHECK((four - converged) / converged < 1e-6);
}

TEST_CASE("the horizon changes per solve up to the capacity", "[optcon][ilqg]") {
  const auto p = test::ballbot_problem();
  BallbotIlqg solver(p.rk4, p.cost, 250, test::converged_settings());
  CHECK(solver.capacity() == 250);
  const auto x0 = test::ballbot_initial_states()[0];
  for (int steps : {150, 25, 250, 1, 50}) {
    const IlqgResult& r = solver.solve(x0, steps, p.lqr.affine_gain());
    CHECK(r.status == IlqgStatus::converged);
    CHECK(solver.steps() == steps);
    CHECK(policy_rollout_mismatch(solver) < 1e-12);
  }
  CHECK_THROWS_AS(solver.solve(x0, 251, p.lqr.affine_gain()), std::invalid_argument);
  CHECK_THROWS_AS(solver.solve(x0, 0, p.lqr.affine_gain()), std::invalid_argument);
  CHECK_THROWS_AS(BallbotIlqg(p.rk4, p.cost, 0), std::invalid_argument);
}

TEST_CASE("a new goal and new weights take effect at the next solve", "[optcon][ilqg]") {
  using I = BallbotModel::Index;
  const auto p = test::ballbot_problem();
  BallbotIlqg solver(p.rk4, p.cost, 150, test::converged_settings());
  const double r = p.model.parameters().ball_radius;
  const BallbotModel::State start = p.cost.goal();  // at rest at the old goal
  BallbotModel::State goal = p.cost.goal();
  goal(I::phi_y) += 1.0 / r;  // 1 m further
  solver.cost().set_goal(goal);
  REQUIRE(solver.solve(start, 150, p.lqr.affine_gain()).status == IlqgStatus::converged);
  CHECK(r * std::abs(solver.state(150)(I::phi_y) - goal(I::phi_y)) < 0.1);
  const double moved_cost = solver.result().cost;
  // Ten times the input weight: the same task costs more.
  solver.cost().set_running_input_weight(10.0 * p.cost.running_input_weight());
  REQUIRE(solver.solve(start, 150, p.lqr.affine_gain()).status == IlqgStatus::converged);
  CHECK(solver.result().cost > moved_cost);
}

TEST_CASE("iLQG converges on the cart-pole", "[optcon][ilqg]") {
  const auto p = test::cartpole_problem();
  Ilqg<CartPoleModel, QuadraticCost<4, 1>> solver(p.rk4, p.cost, 100, test::converged_settings());
  const IlqgResult& r = solver.solve(test::cartpole_initial_state(), 100, p.lqr.affine_gain());
  REQUIRE(r.status == IlqgStatus::converged);
  CHECK(r.cost < r.initial_cost);
  std::vector<CartPoleModel::State> x;
  std::vector<CartPoleModel::Input> u;
  test::nominal(solver, x, u);
  const double derivative = test::closed_loop_derivative(p.rk4, p.cost, test::cartpole_initial_state(), 100,
                                                       [&](int k) -> const auto& { return solver.policy(k); });
  CHECK(std::abs(derivative) < 1e-6);
  // The open-loop gradient is well conditioned on this short, mildly unstable problem.
  CHECK(test::max_input_gradient(p.rk4, p.cost, x, u) < 1e-7);
  CHECK(std::abs(x.back()(2) - M_PI) < 0.05);
}

TEST_CASE("the backward step refuses an indefinite Q_uu until regularized", "[optcon][ilqg]") {
  using Solver = Ilqg<CartPoleModel, QuadraticCost<4, 1>>;
  Solver::StepData s;
  s.A.setIdentity();
  s.B.setZero();
  s.B(1, 0) = 0.1;
  s.cost.lx.setZero();
  s.cost.lu.setConstant(1.0);
  Solver::RunningHessians h;
  h.lxx.setIdentity();
  h.luu.setConstant(-1.0);  // concave in u
  h.lux.setZero();
  Solver::BackwardWorkspace ws;
  ws.Vx.setZero();
  ws.Vxx.setIdentity();  // B^T Vxx B = 0.01
  double dV1 = 0.0, dV2 = 0.0;
  CHECK_FALSE(Solver::backward_step(s, h, 0.0, ws, dV1, dV2));
  ws.Vx.setZero();
  ws.Vxx.setIdentity();
  REQUIRE(Solver::backward_step(s, h, 2.0, ws, dV1, dV2));
  // k = -(Q_uu + mu)^-1 Q_u with Q_uu = -0.99: -(1 / 1.01).
  CHECK(s.k(0) == Approx(-1.0 / 1.01));
}

TEST_CASE("the backward step without regularization leaves out what vanishes: within 1e-12 of the full step",
          "[optcon][ilqg]") {
  // Along the LQR policy's rollout, 1.5 m from the goal (far from optimal, so
  // that k is large), from the terminal cost: mu = 0 (the terms of
  // Q_uu k + Q_u and Q_uu K + Q_ux left out) against mu = 1e-300, which runs
  // the full eq. (11) with the same Q_uu + mu I to the bit.
  const auto p = test::ballbot_problem();
  const int steps = 150;
  std::vector<BallbotModel::State> x(steps + 1);
  std::vector<BallbotModel::Input> u(steps);
  x[0] = test::ballbot_initial_states()[2];
  for (int k = 0; k < steps; ++k) {
    apply_affine_gain<10, 3>(p.lqr.affine_gain(), x[k], u[k]);
    p.rk4.step(x[k], u[k], x[k + 1]);
  }
  const double dt = p.rk4.step_length();
  BallbotIlqg::RunningHessians h;
  p.cost.running_hessians(h);
  h.lxx *= dt;
  h.luu *= dt;
  h.lux *= dt;
  TerminalCostDerivatives<10> terminal;
  p.cost.terminal_derivatives(x[steps], terminal);
  BallbotIlqg::BackwardWorkspace exact, full;
  exact.Vx = full.Vx = terminal.hx;
  exact.Vxx = full.Vxx = terminal.hxx;
  double dV1e = 0, dV2e = 0, dV1f = 0, dV2f = 0, worst = 0;
  amc::model::Rk4Workspace<BallbotModel> ws;
  BallbotModel::State x_next;
  for (int k = steps - 1; k >= 0; --k) {
    BallbotIlqg::StepData se, sf;
    p.rk4.step_with_jacobians(x[k], u[k], x_next, se.A, se.B, ws);
    p.cost.running_gradient(x[k], u[k], se.cost);
    se.cost.lx *= dt;
    se.cost.lu *= dt;
    sf = se;
    REQUIRE(BallbotIlqg::backward_step(se, h, 0.0, exact, dV1e, dV2e));
    REQUIRE(BallbotIlqg::backward_step(sf, h, 1e-300, full, dV1f, dV2f));
    REQUIRE(full.Quu_reg == full.Quu);
    auto rel = [](const auto& a, const auto& b) { return (a - b).norm() / b.norm(); };
    worst = std::max({worst, rel(se.K, sf.K), rel(se.k, sf.k), rel(exact.Vx, full.Vx), rel(exact.Vxx, full.Vxx)});
  }
  INFO("largest relative difference " << worst);
  CHECK(worst < 1e-12);
  CHECK(worst > 0.0);  // the two are different arithmetic
  CHECK(std::abs(dV1e - dV1f) <= 1e-12 * std::abs(dV1f));
  CHECK(std::abs(dV2e - dV2f) <= 1e-12 * std::abs(dV2f));
}

TEST_CASE("an initial policy whose rollout diverges is reported", "[optcon][ilqg]") {
  const auto p = test::cartpole_problem();
  Ilqg<CartPoleModel, QuadraticCost<4, 1>> solver(p.rk4, p.cost, 100);
  AffineGain<4, 1> runaway = AffineGain<4, 1>::Zero();
  runaway(0, 2) = 1e200;  // u = 1e200 th
  const IlqgResult& r = solver.solve(test::cartpole_initial_state(), 100, runaway);
  CHECK(r.status == IlqgStatus::initial_rollout_diverged);
  CHECK(r.iterations == 0);
  CHECK(solver.policy(0) == runaway);
}

TEST_CASE("bad solver settings are refused", "[optcon][ilqg]") {
  IlqgSettings s;
  s.iterations = 0;
  CHECK_THROWS_AS(validate(s), std::invalid_argument);
  s = IlqgSettings{};
  s.mu_factor = 1.0;
  CHECK_THROWS_AS(validate(s), std::invalid_argument);
  s = IlqgSettings{};
  s.line_search_factor = 1.0;
  CHECK_THROWS_AS(validate(s), std::invalid_argument);
  s = IlqgSettings{};
  s.threads = 0;
  CHECK_THROWS_AS(validate(s), std::invalid_argument);
  s = IlqgSettings{};
  s.max_solve_time_s = -1e-3;
  CHECK_THROWS_AS(validate(s), std::invalid_argument);
  s.max_solve_time_s = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(validate(s), std::invalid_argument);
  CHECK_NOTHROW(validate(IlqgSettings{}));
}

TEST_CASE("profiling fills the phase times of a solve", "[optcon][ilqg]") {
  const auto p = test::ballbot_problem();
  IlqgSettings s;
  s.profile = true;
  BallbotIlqg solver(p.rk4, p.cost, 50, s);
  const IlqgPhaseTimes t = solver.solve(test::ballbot_initial_states()[0], 50, p.lqr.affine_gain()).times;
  CHECK(t.dynamics > 0.0);
  CHECK(t.cost > 0.0);
  CHECK(t.backward > 0.0);
  CHECK(t.forward > 0.0);
  CHECK(t.total >= t.dynamics + t.cost + t.backward + t.forward);
  s.profile = false;
  solver.set_settings(s);
  CHECK(solver.solve(test::ballbot_initial_states()[0], 50, p.lqr.affine_gain()).times.total == 0.0);
}

TEST_CASE("the linearization's threads change nothing in the result, to the bit", "[optcon][ilqg]") {
  const auto p = test::ballbot_problem();
  IlqgSettings one, three;
  three.threads = 3;
  BallbotIlqg a(p.rk4, p.cost, 150, one), b(p.rk4, p.cost, 150, three);
  for (const int steps : {150, 25, 5}) {  // 5 steps: fewer than two per thread, the caller alone
    for (const auto& x0 : test::ballbot_initial_states()) {
      INFO(steps << " steps");
      const IlqgResult& ra = a.solve(x0, steps, p.lqr.affine_gain());
      const IlqgResult& rb = b.solve(x0, steps, p.lqr.affine_gain());
      REQUIRE(ra.cost == rb.cost);
      REQUIRE(ra.iterations == rb.iterations);
      for (int k = 0; k < steps; ++k) {
        REQUIRE(a.policy(k) == b.policy(k));
        REQUIRE(a.state(k + 1) == b.state(k + 1));
      }
    }
  }
  // With input limits (clamped trials, box QPs), and to convergence.
  const BallbotModel::Input limit = BallbotModel::Input::Constant(2.0);
  a.set_input_limits(-limit, limit);
  b.set_input_limits(-limit, limit);
  for (const auto& x0 : test::ballbot_initial_states()) {
    const IlqgResult& ra = a.solve(x0, 150, p.lqr.affine_gain());
    const IlqgResult& rb = b.solve(x0, 150, p.lqr.affine_gain());
    REQUIRE(ra.cost == rb.cost);
    REQUIRE(ra.inputs_at_limits == rb.inputs_at_limits);
    for (int k = 0; k < 150; ++k) REQUIRE(a.policy(k) == b.policy(k));
  }
  a.clear_input_limits();
  b.clear_input_limits();
  IlqgSettings converge_one = test::converged_settings(), converge_three = test::converged_settings();
  converge_three.threads = 3;
  a.set_settings(converge_one);
  b.set_settings(converge_three);
  const auto x_far = test::ballbot_initial_states()[2];
  const IlqgResult& ca = a.solve(x_far, 150, p.lqr.affine_gain());
  const IlqgResult& cb = b.solve(x_far, 150, p.lqr.affine_gain());
  REQUIRE(ca.iterations > 4);
  CHECK(ca.cost == cb.cost);
  CHECK(ca.iterations == cb.iterations);
  a.set_settings(one);

  // A new thread count between solves: a new team, the same answer.
  three.threads = 2;
  b.set_settings(three);
  const auto x0 = test::ballbot_initial_states()[1];
  CHECK(a.solve(x0, 100, p.lqr.affine_gain()).cost == b.solve(x0, 100, p.lqr.affine_gain()).cost);
}

namespace {
// The paper's cost without its constant-Hessians interface: iLQG then keeps
// the Hessians in every step, as for any other cost.
struct PerStepHessiansCost {
  static constexpr int nx = 10;
  static constexpr int nu = 3;
  BallbotCost cost;
  double running(const BallbotModel::State& x, const BallbotModel::Input& u) const { return cost.running(x, u); }
  void running_derivatives(const BallbotModel::State& x, const BallbotModel::Input& u,
                           RunningCostDerivatives<10, 3>& d) const {
    cost.running_derivatives(x, u, d);
  }
  double terminal(const BallbotModel::State& x) const { return cost.terminal(x); }
  void terminal_derivatives(const BallbotModel::State& x, TerminalCostDerivatives<10>& t) const {
    cost.terminal_derivatives(x, t);
  }
};
static_assert(CostFunction<PerStepHessiansCost> && !ConstantRunningHessians<PerStepHessiansCost>);
}  // namespace

TEST_CASE("constant Hessians kept once per solve change nothing, to the bit", "[optcon][ilqg]") {
  const auto p = test::ballbot_problem();
  using PerStep = Ilqg<BallbotModel, PerStepHessiansCost>;
  static_assert(BallbotIlqg::kConstantHessians && !PerStep::kConstantHessians);
  static_assert(sizeof(PerStep::StepData) - sizeof(BallbotIlqg::StepData) >= sizeof(RunningCostHessians<10, 3>));
  IlqgSettings two;
  two.threads = 2;  // the pipelined expansion too
  for (const IlqgSettings& settings : {IlqgSettings{}, two}) {
    BallbotIlqg a(p.rk4, p.cost, 150, settings);
    PerStep b(p.rk4, PerStepHessiansCost{p.cost}, 150, settings);
    for (const bool limited : {false, true}) {
      if (limited) {
        const BallbotModel::Input limit = BallbotModel::Input::Constant(2.0);
        a.set_input_limits(-limit, limit);
        b.set_input_limits(-limit, limit);
      }
      for (const auto& x0 : test::ballbot_initial_states()) {
        INFO((limited ? "limited, " : "") << settings.threads << " threads");
        const IlqgResult& ra = a.solve(x0, 150, p.lqr.affine_gain());
        const IlqgResult& rb = b.solve(x0, 150, p.lqr.affine_gain());
        REQUIRE(ra.iterations == 4);
        REQUIRE(ra.cost == rb.cost);
        REQUIRE(ra.expected_reduction == rb.expected_reduction);
        for (int k = 0; k < 150; ++k) {
          REQUIRE(a.policy(k) == b.policy(k));
          REQUIRE(a.state(k + 1) == b.state(k + 1));
        }
      }
    }
  }
}

TEST_CASE("iLQG solves allocate nothing", "[optcon][ilqg][allocation]") {
  // The counter itself must work, or the zeros below prove nothing.
  const long probe_before = amc::test::allocations();
  int* volatile probe = new int(1);  // volatile: the compiler may not elide the allocation
  delete probe;
  REQUIRE(amc::test::allocations() == probe_before + 1);

  // Everything is created before counting starts: the problem, the solver, the configuration.
  const auto p = test::ballbot_problem();
  const MpcConfig config = load_mpc_config(std::string(AMC_SOURCE_DIR) + "/config/mpc.toml", 10, 3);
  Ilqg<amc::model::BallbotModel, BallbotCost> solver(p.rk4, p.cost, config.capacity(), config.ilqg);
  const auto x0s = test::ballbot_initial_states();
  const AffineGain<10, 3> lqr = p.lqr.affine_gain();
  IlqgSettings converge = test::converged_settings();
  converge.profile = true;
  amc::model::BallbotModel::State goal = p.cost.goal();
  goal(6) += 4.0;

  // Fixed iterations: all of them, or fewer once converged.
  auto ran = [](const IlqgResult& r) {
    return r.status == IlqgStatus::iterations_done || r.status == IlqgStatus::converged;
  };
  const long before = amc::test::allocations();
  int statuses_ok = 0;
  statuses_ok += ran(solver.solve(x0s[0], config.steps(), lqr));
  statuses_ok += ran(solver.solve(x0s[1], 25, lqr));  // shorter horizon
  solver.cost().set_goal(goal);
  solver.cost().set_running_input_weight(2.0 * p.cost.running_input_weight());
  statuses_ok += ran(solver.solve(x0s[2], config.capacity(), lqr));
  apply_cost_config(config.cost, solver.cost());  // back to the file's weights and goal
  solver.set_settings(converge);
  statuses_ok += solver.solve(x0s[2], 100, lqr).status == IlqgStatus::converged;
  solver.set_dynamics(p.rk4);
  statuses_ok += solver.solve(x0s[0], 50, lqr).status == IlqgStatus::converged;
  // Control-limited, with the limits binding (the box QP runs).
  solver.set_input_limits(amc::model::BallbotModel::Input::Constant(-3.0),
                          amc::model::BallbotModel::Input::Constant(3.0));
  const IlqgResult& limited = solver.solve(x0s[2], 50, lqr);
  statuses_ok += limited.status == IlqgStatus::converged && limited.inputs_at_limits > 0;
  solver.clear_input_limits();
  const long allocations = amc::test::allocations() - before;

  CHECK(statuses_ok == 6);
  CHECK(allocations == 0);

  // With helper threads (created before counting): neither they nor the caller allocate.
  IlqgSettings threaded = config.ilqg;
  threaded.threads = 3;
  Ilqg<amc::model::BallbotModel, BallbotCost> team_solver(p.rk4, p.cost, config.capacity(), threaded);
  team_solver.solve(x0s[0], config.steps(), lqr);  // the helpers have started (thread start-up allocates)
  const long before_team = amc::test::allocations();
  int team_ok = 0;
  for (const auto& x0 : x0s) team_ok += team_solver.solve(x0, config.steps(), lqr).iterations >= 1;
  CHECK(team_ok == static_cast<int>(x0s.size()));
  CHECK(amc::test::allocations() - before_team == 0);
}

TEST_CASE("a spent time budget returns the initial policy's rollout, and no budget changes nothing", "[optcon][ilqg]") {
  const auto p = test::ballbot_problem();
  const auto x0 = test::ballbot_initial_states()[0];
  IlqgSettings tight, loose;
  tight.max_solve_time_s = 1e-9;  // spent before the first iteration: the initial rollout alone takes longer
  loose.max_solve_time_s = 10.0;  // never reached
  BallbotIlqg unbudgeted(p.rk4, p.cost, 150), cut(p.rk4, p.cost, 150, tight), roomy(p.rk4, p.cost, 150, loose);
  const IlqgResult reference = unbudgeted.solve(x0, 150, p.lqr.affine_gain());
  REQUIRE((reference.status == IlqgStatus::iterations_done || reference.status == IlqgStatus::converged));
  REQUIRE(reference.iterations > 0);

  const IlqgResult& r = cut.solve(x0, 150, p.lqr.affine_gain());
  CHECK(r.status == IlqgStatus::time_budget);
  CHECK(r.iterations == 0);
  CHECK(r.cost == r.initial_cost);
  CHECK(r.cost == reference.initial_cost);
  for (int k = 0; k < 150; ++k) REQUIRE(cut.policy(k).isApprox(p.lqr.affine_gain(), 1e-12));

  const IlqgResult& q = roomy.solve(x0, 150, p.lqr.affine_gain());
  CHECK(q.status == reference.status);
  CHECK(q.iterations == reference.iterations);
  CHECK(q.cost == reference.cost);
  for (int k = 0; k < 150; ++k) REQUIRE(roomy.policy(k) == unbudgeted.policy(k));
}

TEST_CASE("a solve cut by its time budget returns an iterate of the unbudgeted solve", "[optcon][ilqg]") {
  // Whatever the machine's speed: the budget allows some but (on any machine
  // this runs on) not all of the four iterations, and what the solve returns
  // is, to the bit, what the same number of accepted iterations gives.
  const auto p = test::ballbot_problem();
  BallbotIlqg reference(p.rk4, p.cost, 250);
  const auto x0s = test::ballbot_initial_states();
  double full_s = 1.0;  // the fastest of three: a slow one (a busy machine) would allow all four iterations
  for (int i = 0; i < 3; ++i) {
    const auto start = std::chrono::steady_clock::now();
    reference.solve(x0s[0], 250, p.lqr.affine_gain());
    full_s = std::min(full_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  IlqgSettings budgeted;
  budgeted.max_solve_time_s = 0.5 * full_s;
  BallbotIlqg solver(p.rk4, p.cost, 250, budgeted);
  int cut = 0;
  for (int round = 0; round < 3; ++round) {
    for (const auto& x0 : x0s) {
      const IlqgResult r = solver.solve(x0, 250, p.lqr.affine_gain());
      INFO("status " << to_string(r.status) << ", " << r.iterations << " iterations, " << r.accepted_steps
                     << " accepted");
      REQUIRE((r.status == IlqgStatus::time_budget || r.status == IlqgStatus::iterations_done ||
               r.status == IlqgStatus::converged));
      CHECK(r.cost <= r.initial_cost);
      if (r.status != IlqgStatus::time_budget) continue;
      ++cut;
      CHECK(r.iterations < 4);
      if (r.accepted_steps == 0) {
        CHECK(r.cost == r.initial_cost);
        continue;
      }
      // The same number of iterations without a budget (every one of them accepted there too).
      IlqgSettings fixed;
      fixed.iterations = r.accepted_steps;
      reference.set_settings(fixed);
      const IlqgResult& f = reference.solve(x0, 250, p.lqr.affine_gain());
      REQUIRE(f.accepted_steps == r.accepted_steps);
      CHECK(f.cost == r.cost);
      for (int k = 0; k < 250; ++k) REQUIRE(reference.policy(k) == solver.policy(k));
    }
  }
  CHECK(cut > 0);
}

TEST_CASE("input limits that never bind change nothing, to the bit", "[optcon][ilqg][limits]") {
  const auto p = test::ballbot_problem();
  BallbotIlqg free_solver(p.rk4, p.cost, 150), limited(p.rk4, p.cost, 150);
  const double inf = std::numeric_limits<double>::infinity();
  limited.set_input_limits(BallbotModel::Input::Constant(-inf), BallbotModel::Input::Constant(inf));
  CHECK_FALSE(limited.input_limited());
  limited.set_input_limits(BallbotModel::Input::Constant(-100.0), BallbotModel::Input::Constant(100.0));
  CHECK(limited.input_limited());
  for (const auto& x0 : test::ballbot_initial_states()) {
    const IlqgResult a = free_solver.solve(x0, 150, p.lqr.affine_gain());
    const IlqgResult& b = limited.solve(x0, 150, p.lqr.affine_gain());
    CHECK(b.inputs_at_limits == 0);
    REQUIRE(a.cost == b.cost);
    REQUIRE(a.iterations == b.iterations);
    for (int k = 0; k < 150; ++k) REQUIRE(free_solver.policy(k) == limited.policy(k));
  }
}

TEST_CASE("control-limited iLQG plans within the limits, with no feedback in the clamped inputs", "[optcon][ilqg][limits]") {
  const auto p = test::ballbot_problem();
  const auto x0 = test::ballbot_initial_states()[2];  // 2 m away: the unconstrained plan needs up to 8.8 N m
  const double limit = 3.0;
  const BallbotModel::Input lower = BallbotModel::Input::Constant(-limit), upper = BallbotModel::Input::Constant(limit);
  BallbotIlqg unconstrained(p.rk4, p.cost, 50, test::converged_settings());
  BallbotIlqg limited(p.rk4, p.cost, 50, test::converged_settings());
  limited.set_input_limits(lower, upper);
  const IlqgResult& u = unconstrained.solve(x0, 50, p.lqr.affine_gain());
  const IlqgResult& r = limited.solve(x0, 50, p.lqr.affine_gain());
  INFO("status " << to_string(r.status) << ", " << r.iterations << " iterations, J " << r.cost);
  REQUIRE(r.status == IlqgStatus::converged);
  CHECK(r.inputs_at_limits > 0);
  int at_limit = 0, zero_rows = 0;
  double mismatch = 0.0;
  BallbotModel::State x = x0, x_next;
  BallbotModel::Input v;
  double clipped_cost = 0.0;  // the unconstrained policy, clipped after the fact as an RT loop would
  for (int k = 0; k < 50; ++k) {
    const BallbotModel::Input& uk = limited.input(k);
    REQUIRE(((uk.array() >= -limit) && (uk.array() <= limit)).all());
    for (int i = 0; i < 3; ++i) {
      const bool at = std::abs(uk(i)) == limit;
      const bool zero = limited.policy(k).row(i).tail<10>().isZero(0.0);
      at_limit += at;
      zero_rows += zero;
      if (at) CHECK(zero);  // a clamped input gets no feedback
      if (zero) CHECK(at);
    }
    // The returned policy, clamped, rolls out the nominal.
    apply_affine_gain<10, 3>(limited.policy(k), k == 0 ? x0 : x, v);
    v = v.cwiseMax(lower).cwiseMin(upper);
    mismatch = std::max(mismatch, (v - uk).cwiseAbs().maxCoeff());
    p.rk4.step(k == 0 ? x0 : x, v, x_next);
    x = x_next;
  }
  CHECK(at_limit == r.inputs_at_limits);
  CHECK(zero_rows == at_limit);
  CHECK(mismatch < 1e-9);
  x = x0;
  for (int k = 0; k < 50; ++k) {
    apply_affine_gain<10, 3>(unconstrained.policy(k), x, v);
    v = v.cwiseMax(lower).cwiseMin(upper);
    clipped_cost += p.rk4.step_length() * p.cost.running(x, v);
    p.rk4.step(x, v, x_next);
    x = x_next;
  }
  clipped_cost += p.cost.terminal(x);
  INFO("limited J " << r.cost << ", unconstrained J " << u.cost << ", unconstrained clipped J " << clipped_cost);
  CHECK(r.cost > u.cost);
  CHECK(r.cost < clipped_cost);
}

TEST_CASE("input limits with lower above upper or NaN are refused", "[optcon][ilqg][limits]") {
  const auto p = test::cartpole_problem();
  Ilqg<CartPoleModel, QuadraticCost<4, 1>> solver(p.rk4, p.cost, 10);
  using Input = CartPoleModel::Input;
  CHECK_THROWS_AS(solver.set_input_limits(Input(1.0), Input(-1.0)), std::invalid_argument);
  CHECK_THROWS_AS(solver.set_input_limits(Input(std::numeric_limits<double>::quiet_NaN()), Input(1.0)),
                  std::invalid_argument);
  CHECK_FALSE(solver.input_limited());
  solver.set_input_limits(Input(-2.0), Input(2.0));
  CHECK(solver.input_limited());
  solver.clear_input_limits();
  CHECK_FALSE(solver.input_limited());
}

TEST_CASE("a start whose clipped rollout falls is relaxed: the first iteration ignores the limits",
          "[optcon][ilqg][limits]") {
  // 3 s from state 1 with |u| <= 1 N m: the LQR asks for more; its clipped
  // rollout tilts the robot away, and a solve from it ended at J = 17.7 in a
  // local minimum (IPOPT from there: 982). From the clipped rollout of the
  // unconstrained optimum both reach 2.4401 (ipopt_test).
  const auto p = test::ballbot_problem();
  const auto x0 = test::ballbot_initial_states()[1];
  const BallbotModel::Input lower = BallbotModel::Input::Constant(-1.0), upper = BallbotModel::Input::Constant(1.0);
  BallbotIlqg free_solver(p.rk4, p.cost, 150, test::converged_settings());
  REQUIRE(free_solver.solve(x0, 150, p.lqr.affine_gain()).status == IlqgStatus::converged);
  std::vector<AffineGain<10, 3>> optimum(150);
  for (int k = 0; k < 150; ++k) optimum[static_cast<std::size_t>(k)] = free_solver.policy(k);
  BallbotIlqg limited(p.rk4, p.cost, 150, test::converged_settings());
  limited.set_input_limits(lower, upper);
  const IlqgResult reference = limited.solve(x0, 150, optimum.data());
  REQUIRE(reference.status == IlqgStatus::converged);
  const IlqgResult& r = limited.solve(x0, 150, p.lqr.affine_gain());
  INFO("from the LQR: J " << r.cost << " (" << to_string(r.status) << "), from the optimum: J " << reference.cost);
  REQUIRE(r.status == IlqgStatus::converged);
  CHECK(r.relaxed_start);
  CHECK(r.cost == Approx(reference.cost).epsilon(1e-6));
  CHECK(r.cost < r.initial_cost);
  for (int k = 0; k < 150; ++k) REQUIRE(((limited.input(k).array() >= -1.0) && (limited.input(k).array() <= 1.0)).all());

  // A budget spent before the first iteration: the clipped rollout of the initial policy.
  IlqgSettings spent;
  spent.max_solve_time_s = 1e-9;
  BallbotIlqg cut(p.rk4, p.cost, 150, spent);
  cut.set_input_limits(lower, upper);
  const IlqgResult& c = cut.solve(x0, 150, p.lqr.affine_gain());
  CHECK(c.status == IlqgStatus::time_budget);
  CHECK(c.iterations == 0);
  CHECK_FALSE(c.relaxed_start);
  CHECK(c.inputs_at_limits > 0);
  for (int k = 0; k < 150; ++k) REQUIRE(((cut.input(k).array() >= -1.0) && (cut.input(k).array() <= 1.0)).all());
}
