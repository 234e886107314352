// iLQG against IPOPT on the same discretized optimal control problem:
//   min h(x_N) + sum_k dt l(x_k, u_k)  s.t.  x_0 = x0,  x_{k+1} = F(x_k, u_k)  (RK4, 0.02 s)
// written for IPOPT as a multiple-shooting NLP over w = [x_0 u_0 x_1 u_1 ... x_{N-1} u_{N-1} x_N],
// with the model's exact RK4 Jacobians in the constraint Jacobian and a
// limited-memory Hessian of the Lagrangian. Both solvers start from the
// rollout of the same LQR policy; iLQG runs to convergence and must reach
// IPOPT's optimal cost within 1e-6 relative and its trajectory within 1e-4.
// With input limits, IPOPT has them as bounds on the u_k and iLQG is the
// control-limited one; both must also agree on which inputs are at a limit.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include "optcon_test_support.hpp"

namespace {

using namespace amc::optcon;
using Ipopt::Index;
using Ipopt::Number;

template <class Model>
class ShootingNlp : public Ipopt::TNLP {
 public:
  static constexpr int nx = Model::nx;
  static constexpr int nu = Model::nu;
  static constexpr int block = nx + nu;
  using State = typename Model::State;
  using Input = typename Model::Input;
  using Cost = QuadraticCost<nx, nu>;

  ShootingNlp(const amc::model::Rk4Discretization<Model>& rk4, const Cost& cost, const State& x0, int steps,
              const std::vector<State>& x_guess, const std::vector<Input>& u_guess, const Input& u_lower,
              const Input& u_upper)
      : rk4_(rk4),
        cost_(cost),
        x0_(x0),
        steps_(steps),
        x_guess_(x_guess),
        u_guess_(u_guess),
        u_lower_(u_lower),
        u_upper_(u_upper) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = steps_ * block + nx;
    m = (steps_ + 1) * nx;
    nnz_jac_g = nx + steps_ * (nx * nx + nx * nu + nx);
    nnz_h_lag = 0;  // limited-memory Hessian
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = -1e19;  // IPOPT's "no bound"
      x_u[i] = 1e19;
    }
    for (int k = 0; k < steps_; ++k) {
      for (int i = 0; i < nu; ++i) {
        if (std::isfinite(u_lower_(i))) x_l[k * block + nx + i] = u_lower_(i);
        if (std::isfinite(u_upper_(i))) x_u[k * block + nx + i] = u_upper_(i);
      }
    }
    for (Index i = 0; i < m; ++i) g_l[i] = g_u[i] = 0.0;
    return true;
  }

  bool get_starting_point(Index, bool, Number* w, bool, Number*, Number*, Index, bool, Number*) override {
    for (int k = 0; k < steps_; ++k) {
      state_at(w, k) = x_guess_[static_cast<std::size_t>(k)];
      input_at(w, k) = u_guess_[static_cast<std::size_t>(k)];
    }
    state_at(w, steps_) = x_guess_[static_cast<std::size_t>(steps_)];
    return true;
  }

  bool eval_f(Index, const Number* w, bool, Number& f) override {
    f = 0.0;
    for (int k = 0; k < steps_; ++k) f += rk4_.step_length() * cost_.running(state_at(w, k), input_at(w, k));
    f += cost_.terminal(state_at(w, steps_));
    return true;
  }

  bool eval_grad_f(Index, const Number* w, bool, Number* grad) override {
    RunningCostDerivatives<nx, nu> d;
    for (int k = 0; k < steps_; ++k) {
      cost_.running_derivatives(state_at(w, k), input_at(w, k), d);
      state_at(grad, k) = rk4_.step_length() * d.lx;
      input_at(grad, k) = rk4_.step_length() * d.lu;
    }
    TerminalCostDerivatives<nx> t;
    cost_.terminal_derivatives(state_at(w, steps_), t);
    state_at(grad, steps_) = t.hx;
    return true;
  }

  // g_0 = x_0 - x0, g_{k+1} = x_{k+1} - F(x_k, u_k).
  bool eval_g(Index, const Number* w, bool, Index, Number* g) override {
    Eigen::Map<State> g0(g);
    g0 = state_at(w, 0) - x0_;
    State x_next;
    for (int k = 0; k < steps_; ++k) {
      rk4_.step(state_at(w, k), input_at(w, k), x_next);
      Eigen::Map<State> gk(g + (k + 1) * nx);
      gk = state_at(w, k + 1) - x_next;
    }
    return true;
  }

  bool eval_jac_g(Index, const Number* w, bool, Index, Index, Index* row, Index* col, Number* values) override {
    if (values == nullptr) {
      Index e = 0;
      for (int i = 0; i < nx; ++i, ++e) {
        row[e] = i;
        col[e] = i;
      }
      for (int k = 0; k < steps_; ++k) {
        const int r0 = (k + 1) * nx;
        for (int i = 0; i < nx; ++i) {
          for (int j = 0; j < block; ++j, ++e) {  // -[A B] over x_k, u_k
            row[e] = r0 + i;
            col[e] = k * block + j;
          }
          row[e] = r0 + i;  // +I over x_{k+1}
          col[e] = (k + 1) * block + i;
          ++e;
        }
      }
      return true;
    }
    Index e = 0;
    for (int i = 0; i < nx; ++i) values[e++] = 1.0;
    amc::model::Rk4Workspace<Model> ws;
    State x_next;
    typename Model::StateMatrix A;
    typename Model::InputMatrix B;
    for (int k = 0; k < steps_; ++k) {
      rk4_.step_with_jacobians(state_at(w, k), input_at(w, k), x_next, A, B, ws);
      for (int i = 0; i < nx; ++i) {
        for (int j = 0; j < nx; ++j) values[e++] = -A(i, j);
        for (int j = 0; j < nu; ++j) values[e++] = -B(i, j);
        values[e++] = 1.0;
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Index, const Number* w, const Number*, const Number*, Index,
                         const Number*, const Number*, Number objective, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    objective_ = objective;
    x_.resize(static_cast<std::size_t>(steps_) + 1);
    u_.resize(static_cast<std::size_t>(steps_));
    for (int k = 0; k < steps_; ++k) {
      x_[static_cast<std::size_t>(k)] = state_at(w, k);
      u_[static_cast<std::size_t>(k)] = input_at(w, k);
    }
    x_.back() = state_at(w, steps_);
  }

  Ipopt::SolverReturn status() const { return status_; }
  double objective() const { return objective_; }
  const std::vector<State>& states() const { return x_; }
  const std::vector<Input>& inputs() const { return u_; }

 private:
  static Eigen::Map<const State> state_at(const Number* w, int k) { return Eigen::Map<const State>(w + k * block); }
  static Eigen::Map<State> state_at(Number* w, int k) { return Eigen::Map<State>(w + k * block); }
  static Eigen::Map<const Input> input_at(const Number* w, int k) { return Eigen::Map<const Input>(w + k * block + nx); }
  static Eigen::Map<Input> input_at(Number* w, int k) { return Eigen::Map<Input>(w + k * block + nx); }

  amc::model::Rk4Discretization<Model> rk4_;
  Cost cost_;
  State x0_;
  int steps_;
  std::vector<State> x_guess_;
  std::vector<Input> u_guess_;
  Input u_lower_, u_upper_;
  Ipopt::SolverReturn status_ = Ipopt::INTERNAL_ERROR;
  double objective_ = 0.0;
  std::vector<State> x_;
  std::vector<Input> u_;
};

struct Comparison {
  double cost_ilqg = 0.0;
  double cost_ipopt = 0.0;
  double relative_cost_difference = 0.0;
  double max_state_difference = 0.0;
  double max_input_difference = 0.0;
  int ilqg_iterations = 0;
  int ipopt_iterations = 0;
  int inputs_at_limits = 0;           // iLQG's
  int active_set_differences = 0;     // inputs at a limit in one solution and not in the other
  double max_limit_violation = 0.0;   // iLQG's inputs beyond the limits
};

// Without limits when `limit` is infinite, else |u_i| <= limit. Both solvers
// start from the rollout of the LQR policy; with limits, from the clipped
// rollout of the unconstrained optimum's policy (iLQG's, solved first). The
// problem is not convex: from the clipped LQR rollout, on which the robot
// falls with tight limits, the two end in different local minima (3 s, 1 N m:
// IPOPT at J = 982, iLQG at 17.7).
template <class Model>
Comparison compare(const test::Problem<Model>& p, const typename Model::State& x0, int steps,
                   double limit = std::numeric_limits<double>::infinity()) {
  using State = typename Model::State;
  using Input = typename Model::Input;
  using Gain = AffineGain<Model::nx, Model::nu>;
  Comparison c;
  const Input u_lower = Input::Constant(-limit);
  const Input u_upper = Input::Constant(limit);

  Ilqg<Model, QuadraticCost<Model::nx, Model::nu>> ilqg(p.rk4, p.cost, steps, test::converged_settings());
  std::vector<Gain> initial_policy(static_cast<std::size_t>(steps), p.lqr.affine_gain());
  if (std::isfinite(limit)) {
    REQUIRE(ilqg.solve(x0, steps, p.lqr.affine_gain()).status == IlqgStatus::converged);
    for (int k = 0; k < steps; ++k) initial_policy[static_cast<std::size_t>(k)] = ilqg.policy(k);
  }
  ilqg.set_input_limits(u_lower, u_upper);
  const IlqgResult& r = ilqg.solve(x0, steps, initial_policy.data());
  INFO("iLQG status " << to_string(r.status));
  REQUIRE(r.status == IlqgStatus::converged);
  c.cost_ilqg = r.cost;
  c.ilqg_iterations = r.iterations;
  c.inputs_at_limits = r.inputs_at_limits;

  // IPOPT starts from the (clipped) rollout of the same policy as iLQG.
  std::vector<State> x_guess(static_cast<std::size_t>(steps) + 1);
  std::vector<Input> u_guess(static_cast<std::size_t>(steps));
  x_guess[0] = x0;
  for (std::size_t k = 0; k < u_guess.size(); ++k) {
    apply_affine_gain<Model::nx, Model::nu>(initial_policy[k], x_guess[k], u_guess[k]);
    u_guess[k] = u_guess[k].cwiseMax(u_lower).cwiseMin(u_upper);
    p.rk4.step(x_guess[k], u_guess[k], x_guess[k + 1]);
  }
  Ipopt::SmartPtr<ShootingNlp<Model>> nlp =
      new ShootingNlp<Model>(p.rk4, p.cost, x0, steps, x_guess, u_guess, u_lower, u_upper);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  // A long history: with 50 pairs a 1e-16 change of the dynamics' Jacobians
  // decided whether the 3 s ballbot problem ended in a failed restoration
  // near the rounding floor; with 100 all of them reach the tolerance.
  app->Options()->SetIntegerValue("limited_memory_max_history", 100);
  app->Options()->SetNumericValue("tol", 1e-9);  // the dual infeasibility floor is ~2e-10 here (rounding)
  app->Options()->SetNumericValue("constr_viol_tol", 1e-11);
  app->Options()->SetIntegerValue("max_iter", 5000);
  // Only the real tolerance counts: never stop at IPOPT's "acceptable" level.
  app->Options()->SetIntegerValue("acceptable_iter", 5000);
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");  // no banner
  REQUIRE(app->Initialize() == Ipopt::Solve_Succeeded);
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
  INFO("IPOPT status " << static_cast<int>(status));
  REQUIRE(status == Ipopt::Solve_Succeeded);
  c.ipopt_iterations = app->Statistics()->IterationCount();
  c.cost_ipopt = nlp->objective();
  c.relative_cost_difference = std::abs(c.cost_ilqg - c.cost_ipopt) / std::abs(c.cost_ipopt);
  for (int k = 0; k <= steps; ++k) {
    const auto i = static_cast<std::size_t>(k);
    c.max_state_difference = std::max(c.max_state_difference, (ilqg.state(k) - nlp->states()[i]).cwiseAbs().maxCoeff());
    if (k < steps) {
      const Input& u = ilqg.input(k);
      const Input& u_ipopt = nlp->inputs()[i];
      c.max_input_difference = std::max(c.max_input_difference, (u - u_ipopt).cwiseAbs().maxCoeff());
      c.max_limit_violation = std::max(
          {c.max_limit_violation, (u - u_upper).maxCoeff(), (u_lower - u).maxCoeff()});
      // At a limit: iLQG's clamped input is exactly there; IPOPT's interior
      // point stops within its tolerance of it.
      for (int j = 0; j < Model::nu; ++j) {
        const bool ilqg_at = u(j) == u_lower(j) || u(j) == u_upper(j);
        const bool ipopt_at = std::abs(u_ipopt(j) - u_lower(j)) < 1e-6 || std::abs(u_ipopt(j) - u_upper(j)) < 1e-6;
        if (ilqg_at != ipopt_at) ++c.active_set_differences;
      }
    }
  }
  return c;
}

void report(const char* name, const Comparison& c) {
  std::printf(
      "%s: J_ilqg %.12g (%d it), J_ipopt %.12g (%d it), rel. diff %.2e, max |dx| %.2e, max |du| %.2e, "
      "%d inputs at limits, %d differ\n",
      name, c.cost_ilqg, c.ilqg_iterations, c.cost_ipopt, c.ipopt_iterations, c.relative_cost_difference,
      c.max_state_difference, c.max_input_difference, c.inputs_at_limits, c.active_set_differences);
}

void check_agreement(const Comparison& c) {
  CHECK(c.relative_cost_difference < 1e-6);
  CHECK(c.max_state_difference < 1e-4);
  CHECK(c.max_input_difference < 1e-4);
  CHECK(c.active_set_differences == 0);
  CHECK(c.max_limit_violation <= 0.0);
}

}  // namespace

TEST_CASE("iLQG reaches IPOPT's optimum on the ballbot, 1 s horizon", "[optcon][ipopt]") {
  const auto p = test::ballbot_problem();
  const auto x0s = test::ballbot_initial_states();
  for (std::size_t i = 0; i < x0s.size(); ++i) {
    const Comparison c = compare(p, x0s[i], 50);
    report(("ballbot 1 s, state " + std::to_string(i)).c_str(), c);
    check_agreement(c);
  }
}

TEST_CASE("iLQG reaches IPOPT's optimum on the ballbot, 3 s horizon", "[optcon][ipopt]") {
  const auto p = test::ballbot_problem();
  const auto x0s = test::ballbot_initial_states();
  for (std::size_t i = 0; i < x0s.size(); ++i) {
    const Comparison c = compare(p, x0s[i], 150);
    report(("ballbot 3 s, state " + std::to_string(i)).c_str(), c);
    check_agreement(c);
  }
}

TEST_CASE("iLQG reaches IPOPT's optimum on the cart-pole", "[optcon][ipopt]") {
  const auto p = test::cartpole_problem();
  const Comparison c = compare(p, test::cartpole_initial_state(), 100);
  report("cart-pole 2 s", c);
  check_agreement(c);
}

// The limits bind: the unconstrained optima above need up to 5.5-8.8 N m over
// 1 s and 1.1-2.5 N m over 3 s, the cart-pole 14.6 N.
TEST_CASE("control-limited iLQG reaches IPOPT's optimum with torque bounds on the ballbot, 1 s horizon",
          "[optcon][ipopt][limits]") {
  const auto p = test::ballbot_problem();
  const auto x0s = test::ballbot_initial_states();
  for (std::size_t i = 0; i < x0s.size(); ++i) {
    const Comparison c = compare(p, x0s[i], 50, 3.0);
    report(("ballbot 1 s, |u| <= 3 N m, state " + std::to_string(i)).c_str(), c);
    check_agreement(c);
    CHECK(c.inputs_at_limits > 0);
  }
}

TEST_CASE("control-limited iLQG reaches IPOPT's optimum with torque bounds on the ballbot, 3 s horizon",
          "[optcon][ipopt][limits]") {
  const auto p = test::ballbot_problem();
  const auto x0s = test::ballbot_initial_states();
  const double limits[] = {1.5, 1.0, 1.25};
  for (std::size_t i = 0; i < x0s.size(); ++i) {
    const Comparison c = compare(p, x0s[i], 150, limits[i]);
    char name[64];
    std::snprintf(name, sizeof name, "ballbot 3 s, |u| <= %g N m, state %zu", limits[i], i);
    report(name, c);
    check_agreement(c);
    CHECK(c.inputs_at_limits > 0);
  }
}

TEST_CASE("control-limited iLQG reaches IPOPT's optimum with a force bound on the cart-pole",
          "[optcon][ipopt][limits]") {
  const auto p = test::cartpole_problem();
  const Comparison c = compare(p, test::cartpole_initial_state(), 100, 8.0);
  report("cart-pole 2 s, |u| <= 8 N", c);
  check_agreement(c);
  CHECK(c.inputs_at_limits > 0);
}
