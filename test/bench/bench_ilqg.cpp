// amc-bench: the paper's speed test (Neunert et al., Sec. V-C, V-F).
//
// iLQG on the ballbot with the paper's settings -- 4 iterations, 0.02 s steps,
// RK4, initialized from the time-constant LQR at the goal -- and the paper's
// cost, from a fixed, seeded set of artificial initial states (pushed 0.5-2 m
// from the goal, tilted up to 0.1 rad), for several horizons. Per horizon:
// median and p90 wall time per solve, the rate it allows, and the share of
// the solver's phases (paper Fig. 6), timed inside the solver in a separate
// pass with IlqgSettings::profile on (the timed pass runs with it off).
//
// In the same run it times the per-step kernels alone -- an RK4 step with
// exact Jacobians, one backward (Riccati) step, one forward step -- and
// prints floor_ratio = solve time / (steps x iterations x kernel sum): how
// close a solve is to doing nothing but its per-step work.
//
// Then the time budget (solves cut short, cost reached) and the control-limited
// solve: each torque limit's solves alternate with unconstrained ones, so
// that their ratio comes from one stretch of this machine's speed.
//
// Single-threaded; pin it to one core for figures (taskset -c N amc-bench).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "amc/model/ballbot.hpp"
#include "amc/model/lanes.hpp"
#include "amc/model/operation_count.hpp"
#include "amc/model/small_ldlt.hpp"
#include "amc/model/rk4_discretization.hpp"
#include "amc/optcon/ballbot_cost.hpp"
#include "amc/optcon/ilqg.hpp"
#include "amc/optcon/lqr.hpp"
#include "amc/robots/ballbot_robot.hpp"
#include "amc/robots/registry.hpp"

namespace {

using amc::model::BallbotModel;
using Solver = amc::optcon::Ilqg<BallbotModel, amc::optcon::BallbotCost>;
using Clock = std::chrono::steady_clock;

// The compiler must assume the value is read and the memory written.
template <class T>
inline void keep(T& value) {
  asm volatile("" : : "r"(&value) : "memory");
}

struct Options {
  std::vector<double> horizons{0.5, 1.0, 2.0, 3.0, 4.0, 5.0};
  std::vector<double> budgets_ms{0.25, 0.5, 1.0, 2.0};  // IlqgSettings::max_solve_time_s, on the longest horizon
  std::vector<double> limits_nm{10.0, 2.0, 1.5};        // |tau_i| limits of the control-limited solves
  int states = 16;     // initial states
  int repeats = 8;     // timed solves per initial state and horizon
  unsigned seed = 1;   // of the initial states
  bool json = false;
  int threads = 1;     // of the linearization (IlqgSettings::threads)
  std::string robot;   // a ballbot robot file; empty: the model's built-in Rezero
};

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: amc-bench [--json] [--horizons 0.5,1,2,3,4,5] [--budgets 0.25,0.5,1,2] [--limits 10,2,1.5]\n"
               "                 [--states N] [--repeats N] [--seed N] [--threads N] [--robot FILE]\n"
               "  iLQG speed test of Neunert et al. (Sec. V-C, V-F): ballbot, paper cost, 4 iterations,\n"
               "  0.02 s RK4 steps, LQR initialization, seeded initial states 0.5-2 m from the goal.\n"
               "  --json       print {\"peak_gflops\":..,\"kernels\":[...],\"budgets\":[...],\"rows\":[...],...} instead of tables\n"
               "  --horizons   comma-separated horizons in seconds (multiples of 0.02)\n"
               "  --budgets    time budgets of a solve in ms (max_solve_time_s), run on the longest horizon:\n"
               "               iterations done, cost reached and solve times against each (\"\": no budget table)\n"
               "  --limits     torque limits in N m (|tau_i| <= L) of control-limited solves on the 3 s horizon\n"
               "               (the longest without one), each timed against unconstrained solves in turn\n"
               "               (\"\": no limits table)\n"
               "  --states     number of initial states (default 16)\n"
               "  --repeats    timed solves per state and horizon (default 8)\n"
               "  --seed       seed of the initial states (default 1)\n"
               "  --threads    threads of the linearization (default 1; the result is the same)\n"
               "  --robot      a ballbot robot file (default: the model's built-in Rezero); the goal is its\n"
               "               balanced state at the origin (leaning, for a body CoM off the axis)\n"
               "  Pin to one core for stable figures: taskset -c 1 amc-bench\n");
}

bool parse_int(const char* text, int& out) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || v < 1 || v > 1000000) return false;
  out = static_cast<int>(v);
  return true;
}

bool parse_options(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    if (arg == "--help" || arg == "-h") {
      usage(stdout);
      std::exit(0);
    } else if (arg == "--json") {
      o.json = true;
    } else if (arg == "--states" || arg == "--repeats" || arg == "--seed" || arg == "--threads") {
      const char* v = value();
      int n = 0;
      if (!v || !parse_int(v, n)) return false;
      if (arg == "--states") o.states = n;
      else if (arg == "--repeats") o.repeats = n;
      else if (arg == "--threads") o.threads = std::min(n, 64);
      else o.seed = static_cast<unsigned>(n);
    } else if (arg == "--robot") {
      const char* v = value();
      if (!v) return false;
      o.robot = v;
    } else if (arg == "--horizons" || arg == "--budgets" || arg == "--limits") {
      const char* v = value();
      if (!v) return false;
      const bool horizons = arg == "--horizons";
      std::vector<double>& out = horizons ? o.horizons : arg == "--budgets" ? o.budgets_ms : o.limits_nm;
      out.clear();
      std::stringstream list(v);
      std::string item;
      while (std::getline(list, item, ',')) {
        char* end = nullptr;
        const double h = std::strtod(item.c_str(), &end);
        if (end == item.c_str() || *end != '\0') return false;
        if (horizons ? !(h >= 0.02) || h > 60.0 : !(h > 0.0) || h > 1000.0) return false;
        out.push_back(h);
      }
      if (out.empty() && horizons) return false;  // "" skips the budgets' or the limits' table
    } else {
      return false;
    }
  }
  return true;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// Median ns per call of body(i) over batches of back-to-back calls.
template <class Body>
double ns_per_call(Body&& body, int calls = 2000, int batches = 51) {
  std::vector<double> per_call;
  for (int i = 0; i < 200; ++i) body(i);
  for (int b = 0; b < batches; ++b) {
    const auto start = Clock::now();
    for (int i = 0; i < calls; ++i) body(i);
    per_call.push_back(std::chrono::duration<double, std::nano>(Clock::now() - start).count() / calls);
  }
  return percentile(per_call, 0.5);
}

struct Kernels {
  double rk4_jacobians_ns = 0.0;       // per step, four steps at once as the solve linearizes
  double rk4_jacobians_scalar_ns = 0.0;  // one step alone (the LQR's and the estimator's path)
  double backward_step_ns = 0.0;
  double forward_step_ns = 0.0;
  double cost_expansion_ns = 0.0;
  double sum() const { return rk4_jacobians_ns + backward_step_ns + forward_step_ns; }
};

// Floating-point operations per call of each kernel (a fused multiply-add is
// two). The model's parts are counted by running its code on CountedDouble
// (BallbotModel::*_operations, LaneLdlt); the matrix algebra around them by
// the sizes of its products, term by term as the code has them (an n-term
// inner product: n multiplications and n - 1 additions).
struct KernelFlops {
  long rk4_jacobians = 0;
  long backward_step = 0;
  long forward_step = 0;
  long cost_expansion = 0;
  long transcendental_rk4 = 0;  // sin/cos per RK4 step with Jacobians (not in the flops)
  long transcendental_forward = 0;
};

KernelFlops count_kernel_flops(const BallbotModel& model) {
  constexpr long nx = 10, nu = 3, nq = 5;
  const amc::model::OperationCount jac = model.acceleration_jacobians_operations();
  const amc::model::OperationCount f = model.dynamics_operations();
  KernelFlops c;
  // RK4 with the second-order chain: 4 Jacobian evaluations; per stage 2..4
  // the stage state (2 nx), I + c K (nx^2 + nx), c L (nx nu), the acceleration
  // rows' products (nq (nx + nu) inner products of nx terms), + Au (nq nu),
  // the weighted sums into dF/dx, dF/du (2 (nx^2 + nx nu)); at the end
  // h/6 (.) + I (nx^2 + nx + nx nu) and the state update (8 nx).
  const long stage = 2 * nx + nx * nx + nx + nx * nu + nq * (nx + nu) * (2 * nx - 1) + nq * nu + 2 * (nx * nx + nx * nu);
  c.rk4_jacobians = 4 * jac.flops + 3 * stage + nx * nx + nx + nx * nu + 8 * nx;
  c.transcendental_rk4 = 4 * jac.transcendental;

  // Backward step without regularization (mu = 0, as the kernel is timed and
  // most solves run): the products V_xx A, V_xx B (inner products of nx
  // terms), Q_x, Q_u, Q_ux, Q_uu and the lower triangle of Q_xx (nx terms
  // plus the cost's term), the LDL^T of Q_uu + mu I and its solves for k and K
  // (counted), Q_uu k and the expected-reduction terms, V_x = Q_x + Q_ux^T k
  // and the lower triangle of V_xx = Q_xx + Q_ux^T K (nu terms each), mirrored.
  amc::model::LaneMatrix<nu, nu, amc::model::CountedDouble> Quu;
  amc::model::LaneMatrix<nu, 1 + nx, amc::model::CountedDouble> rhs;
  for (int i = 0; i < nu; ++i) Quu(i, i) = 1.0;
  amc::model::operation_counter() = amc::model::OperationCount{};
  amc::model::LaneLdlt<nu, amc::model::CountedDouble>(Quu).solveInPlace(rhs);
  const long ldlt = amc::model::operation_counter().flops;
  const long lower = nx * (nx + 1) / 2;
  c.backward_step = (nx * nx + nx * nu) * (2 * nx - 1)            // V_xx A, V_xx B
                    + (nx + nu) * 2 * nx                           // Q_x, Q_u
                    + (lower + nu * nx + nu * nu) * 2 * nx         // Q_xx (lower), Q_ux, Q_uu
                    + nu + ldlt + nu + nu * nx                     // + mu I, factor and solves, negations
                    + nu * (2 * nu - 1) + 2 * nu + 2 * nu + 1      // Q_uu k, dV1, dV2
                    + nx * 2 * nu                                  // V_x
                    + lower * 2 * nu;                              // V_xx (lower)
  // Forward step: dx (nx), u + alpha k + K dx (nu + nu + nu 2 nx), the RK4
  // step (4 f, 3 stage states of 2 nx, the update 8 nx), dt l: dx, du, the
  // two quadratic forms (nx (2 nx - 1) + 2 nx - 1, likewise for nu), + and dt.
  const long running_cost = nx + nu + nx * (2 * nx - 1) + 2 * nx - 1 + nu * (2 * nu - 1) + 2 * nu - 1 + 1;
  c.forward_step = nx + 2 * nu + nu * 2 * nx + 4 * f.flops + 3 * 2 * nx + 8 * nx + running_cost + 1;
  c.transcendental_forward = 4 * f.transcendental;
  // Cost expansion per step (running_gradient, then dt times each part; the
  // constant Hessians are the solve's, once): dx, du, l_x = 2 Q dx,
  // l_u = 2 R du, l = (dx . l_x + du . l_u) / 2, and the scaling by dt.
  c.cost_expansion = nx + nu + nx * (2 * nx - 1) + nx + nu * (2 * nu - 1) + nu + (2 * nx - 1) + (2 * nu - 1) + 2 +
                     (1 + nx + nu);
  return c;
}

// Peak double-precision rate of one core: independent chains of four-wide
// fused multiply-adds (AVX2 FMA, as the kernels use), enough of them to hide
// the FMA latency. Median over batches, in GFLOP/s.
double measure_peak_gflops() {
  using amc::model::Lanes;
  constexpr int chains = 12;
  constexpr int rounds = 20000;
  Lanes acc[chains];
  for (int c = 0; c < chains; ++c) acc[c] = 1.0 + 1e-3 * c;
  const Lanes m = 1.0 - 1e-9, a = 1e-9;
  std::vector<double> gflops;
  for (int batch = 0; batch < 31; ++batch) {
    const auto start = Clock::now();
    for (int r = 0; r < rounds; ++r) {
      for (int c = 0; c < chains; ++c) acc[c] = acc[c] * m + a;  // contracted to one FMA
    }
    keep(acc);  // once per batch: a barrier per round would put every chain through memory
    const double s = std::chrono::duration<double>(Clock::now() - start).count();
    gflops.push_back(2.0 * Lanes::size * chains * rounds / s * 1e-9);
  }
  return percentile(gflops, 0.5);
}

// The kernels on the data of a real 3 s solve, cycling through its steps.
Kernels time_kernels(Solver& solver, const BallbotModel::State& x0, const amc::optcon::AffineGain<10, 3>& lqr) {
  const int steps = std::min(150, solver.capacity());
  solver.solve(x0, steps, lqr);
  const auto& rk4 = solver.dynamics();
  const auto& cost = solver.cost();
  std::vector<Solver::StepData> data(static_cast<std::size_t>(steps));
  std::vector<BallbotModel::State> xs(static_cast<std::size_t>(steps) + 1);
  std::vector<BallbotModel::Input> us(static_cast<std::size_t>(steps));
  amc::model::Rk4Workspace<BallbotModel> ws;
  BallbotModel::State x_next;
  BallbotModel::StateMatrix A;
  BallbotModel::InputMatrix B;
  for (int k = 0; k < steps; ++k) {
    const auto i = static_cast<std::size_t>(k);
    xs[i] = solver.state(k);
    us[i] = solver.input(k);
    rk4.step_with_jacobians(xs[i], us[i], x_next, A, B, ws);
    data[i].A = A;
    data[i].B = B;
    cost.running_gradient(xs[i], us[i], data[i].cost);
  }
  // Four consecutive steps per lane block, as the solve's linearization has them.
  const int blocks = steps / 4;
  std::vector<amc::model::LaneMatrix<10, 1>> lane_x(static_cast<std::size_t>(blocks));
  std::vector<amc::model::LaneMatrix<3, 1>> lane_u(static_cast<std::size_t>(blocks));
  for (int b = 0; b < blocks; ++b) {
    for (int l = 0; l < 4; ++l) {
      lane_x[static_cast<std::size_t>(b)].set_lane(l, xs[static_cast<std::size_t>(4 * b + l)]);
      lane_u[static_cast<std::size_t>(b)].set_lane(l, us[static_cast<std::size_t>(4 * b + l)]);
    }
  }
  amc::model::Rk4LaneWorkspace<BallbotModel> lane_ws;
  amc::model::LaneMatrix<10, 1> lane_x_next;
  amc::model::LaneMatrix<10, 10> lane_A;
  amc::model::LaneMatrix<10, 3> lane_B;
  xs.back() = solver.state(steps);
  amc::optcon::TerminalCostDerivatives<10> terminal;
  cost.terminal_derivatives(xs.back(), terminal);
  Solver::BackwardWorkspace bws;
  double dV1 = 0.0, dV2 = 0.0;
  auto at = [steps](int i) { return static_cast<std::size_t>(i % steps); };

  Kernels k;
  k.rk4_jacobians_scalar_ns = ns_per_call([&](int i) {
    rk4.step_with_jacobians(xs[at(i)], us[at(i)], x_next, A, B, ws);
    keep(x_next);
    keep(A);
    keep(B);
  });
  k.rk4_jacobians_ns = 0.25 * ns_per_call([&](int i) {
    const auto b = static_cast<std::size_t>(i % blocks);
    rk4.step_with_jacobians(lane_x[b], lane_u[b], lane_x_next, lane_A, lane_B, lane_ws);
    keep(lane_x_next);
    keep(lane_A);
    keep(lane_B);
  }, 500);
  amc::optcon::RunningCostGradient<10, 3> expansion;
  k.cost_expansion_ns = ns_per_call([&](int i) {
    cost.running_gradient(xs[at(i)], us[at(i)], expansion);
    expansion.lx *= 0.02;  // the solver scales every part by dt
    expansion.lu *= 0.02;
    expansion.l *= 0.02;
    keep(expansion);
  });
  k.backward_step_ns = ns_per_call([&](int i) {
    const int j = steps - 1 - static_cast<int>(at(i));
    if (j == steps - 1) {
      bws.Vx = terminal.hx;
      bws.Vxx = terminal.hxx;
    }
    Solver::backward_step(data[static_cast<std::size_t>(j)], solver.hessians(), 0.0, bws, dV1, dV2);
    keep(bws);
  });
  BallbotModel::Input u_new;
  std::vector<BallbotModel::State> x_trial(xs);
  k.forward_step_ns = ns_per_call([&](int i) {
    const auto j = at(i);
    double l = Solver::forward_step(rk4, cost, data[j], xs[j], us[j], 1.0, x_trial[j], u_new, x_trial[j + 1]);
    keep(l);
    keep(x_trial[j + 1]);
  });
  return k;
}

// Solves of the longest horizon under a time budget.
struct BudgetRow {
  double budget_ms = 0.0;  // 0: none
  double median_ms = 0.0, p99_ms = 0.0, max_ms = 0.0;
  double mean_iterations = 0.0;
  double cut_share = 0.0;           // solves that ended by the budget
  double cost_excess_median = 0.0;  // J / J_unbudgeted - 1, median over the initial states and repeats
};

// Control-limited solves against unconstrained ones of the same states.
struct LimitRow {
  double limit_nm = 0.0;
  double median_ms = 0.0, p90_ms = 0.0;
  double unconstrained_median_ms = 0.0;  // the solves alternating with these
  double solves_at_limits = 0.0;         // share of solves whose plan has an input at a limit
  double inputs_at_limits_mean = 0.0;    // entries u_k(i) at a limit per solve
  double relaxed_starts = 0.0;           // share that started with an iteration without the limits
  double cost_excess_median = 0.0;       // J / J_unconstrained - 1
  int not_finished = 0;
};

struct Row {
  double horizon_s = 0.0;
  int steps = 0;
  int iterations = 0;
  double median_ms = 0.0;
  double p90_ms = 0.0;
  double rate_hz = 0.0;
  double dynamics = 0.0, backward = 0.0, forward = 0.0, cost = 0.0, rest = 0.0;  // fractions
  double floor_ratio = 0.0;
  int not_finished = 0;  // solves that ended by the regularization limit or a diverged initial rollout
};

std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return f ? a + " " + b + " " + c : std::string("unknown");
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse_options(argc, argv, o)) {
    usage(stderr);
    return 2;
  }
  BallbotModel model;
  amc::optcon::BallbotCost cost = amc::optcon::paper_ballbot_cost(model.parameters().ball_radius);
  if (!o.robot.empty()) {
    try {
      const auto robot = amc::robots::load_robot<amc::robots::BallbotRobot>(o.robot);
      model = robot.model();
      cost = amc::optcon::paper_ballbot_cost(model.parameters().ball_radius);
      const auto goal = robot.goal_state(amc::robots::task_point<amc::robots::BallbotRobot>(0.0, 0.0));
      cost.set_goal(goal);
      cost.set_running_reference(goal, cost.running_input_reference());  // as the MPC leans it
    } catch (const std::exception& e) {
      std::fprintf(stderr, "amc-bench: %s\n", e.what());
      return 2;
    }
  }
  const double dt = 0.02;
  const double r = model.parameters().ball_radius;
  const amc::model::Rk4Discretization<BallbotModel> rk4(model, dt);

  // LQR at the goal, weights from the same cost (lqr_weights_from_cost).
  Eigen::Matrix<double, 10, 10> Q_lqr;
  Eigen::Matrix3d R_lqr;
  amc::optcon::lqr_weights_from_cost(cost, dt, Q_lqr, R_lqr);
  const auto lqr = amc::optcon::discrete_lqr(rk4, cost.goal(), BallbotModel::Input::Zero(), Q_lqr, R_lqr);
  if (!lqr.ok()) {
    std::fprintf(stderr, "amc-bench: LQR failed: %s\n", amc::optcon::to_string(lqr.status));
    return 1;
  }
  const amc::optcon::AffineGain<10, 3> lqr_policy = lqr.affine_gain();

  // Artificial initial states: pushed 0.5-2 m in a random direction, tilted up to 0.1 rad.
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> distance(0.5, 2.0), direction(0.0, 2.0 * M_PI), tilt(-0.1, 0.1),
      rate(-0.2, 0.2);
  std::vector<BallbotModel::State> x0s;
  for (int i = 0; i < o.states; ++i) {
    BallbotModel::State x = cost.goal();
    const double d = distance(rng), a = direction(rng);
    x(BallbotModel::Index::phi_x) += d * std::cos(a) / r;
    x(BallbotModel::Index::phi_y) += d * std::sin(a) / r;
    x(BallbotModel::Index::theta_x) = tilt(rng);
    x(BallbotModel::Index::theta_y) = tilt(rng);
    x(BallbotModel::Index::theta_x_rate) = rate(rng);
    x(BallbotModel::Index::theta_y_rate) = rate(rng);
    x0s.push_back(x);
  }

  int capacity = 0;
  for (double h : o.horizons) capacity = std::max(capacity, static_cast<int>(std::lround(h / dt)));
  amc::optcon::IlqgSettings settings;  // fixed_iterations, 4
  settings.threads = o.threads;
  Solver solver(rk4, cost, capacity, settings);

  const Kernels kernels = time_kernels(solver, x0s.front(), lqr_policy);

  std::vector<Row> rows;
  for (double h : o.horizons) {
    Row row;
    row.horizon_s = h;
    row.steps = static_cast<int>(std::lround(h / dt));
    row.iterations = settings.iterations;
    settings.profile = false;
    solver.set_settings(settings);
    for (const auto& x0 : x0s) solver.solve(x0, row.steps, lqr_policy);  // warm-up
    std::vector<double> ms;
    for (int rep = 0; rep < o.repeats; ++rep) {
      for (const auto& x0 : x0s) {
        const auto start = Clock::now();
        const auto& res = solver.solve(x0, row.steps, lqr_policy);
        ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
        if (rep == 0 && (res.status == amc::optcon::IlqgStatus::regularization_limit ||
                         res.status == amc::optcon::IlqgStatus::initial_rollout_diverged)) {
          ++row.not_finished;
        }
      }
    }
    row.median_ms = percentile(ms, 0.5);
    row.p90_ms = percentile(ms, 0.9);
    row.rate_hz = 1000.0 / row.median_ms;
    row.floor_ratio = row.median_ms * 1e6 / (row.steps * row.iterations * kernels.sum());

    settings.profile = true;
    solver.set_settings(settings);
    amc::optcon::IlqgPhaseTimes sum;
    for (const auto& x0 : x0s) {
      const auto& t = solver.solve(x0, row.steps, lqr_policy).times;
      sum.dynamics += t.dynamics;
      sum.cost += t.cost;
      sum.backward += t.backward;
      sum.forward += t.forward;
      sum.total += t.total;
    }
    row.dynamics = sum.dynamics / sum.total;
    row.backward = sum.backward / sum.total;
    row.forward = sum.forward / sum.total;
    row.cost = sum.cost / sum.total;
    row.rest = 1.0 - row.dynamics - row.backward - row.forward - row.cost;
    rows.push_back(row);
  }

  // Time budgets on the longest horizon: the same solver (its prediction of an
  // iteration's duration carries over, as in the MPC), warmed up per budget.
  const double budget_horizon = *std::max_element(o.horizons.begin(), o.horizons.end());
  const int budget_steps = static_cast<int>(std::lround(budget_horizon / dt));
  std::vector<BudgetRow> budget_rows;
  std::vector<double> unbudgeted_cost;
  // The unbudgeted solve first, as the reference of the others; none without budgets.
  for (const double budget_ms : [&] {
         std::vector<double> b;
         if (o.budgets_ms.empty()) return b;
         b.push_back(0.0);
         b.insert(b.end(), o.budgets_ms.begin(), o.budgets_ms.end());
         return b;
       }()) {
    settings.profile = false;
    settings.max_solve_time_s = budget_ms * 1e-3;
    solver.set_settings(settings);
    for (const auto& x0 : x0s) solver.solve(x0, budget_steps, lqr_policy);  // warm-up
    BudgetRow row;
    row.budget_ms = budget_ms;
    std::vector<double> ms, excess;
    double iterations = 0.0;
    int cut = 0;
    for (int rep = 0; rep < o.repeats; ++rep) {
      for (std::size_t i = 0; i < x0s.size(); ++i) {
        const auto start = Clock::now();
        const auto& res = solver.solve(x0s[i], budget_steps, lqr_policy);
        ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
        iterations += res.iterations;
        cut += res.status == amc::optcon::IlqgStatus::time_budget;
        if (budget_ms == 0.0 && rep == 0) unbudgeted_cost.push_back(res.cost);
        excess.push_back(res.cost / unbudgeted_cost[i] - 1.0);
      }
    }
    row.median_ms = percentile(ms, 0.5);
    row.p99_ms = percentile(ms, 0.99);
    row.max_ms = *std::max_element(ms.begin(), ms.end());
    row.mean_iterations = iterations / static_cast<double>(ms.size());
    row.cut_share = static_cast<double>(cut) / static_cast<double>(ms.size());
    row.cost_excess_median = percentile(excess, 0.5);
    budget_rows.push_back(row);
  }
  settings.max_solve_time_s = 0.0;

  // Torque limits, on the paper's 3 s horizon when it is among the horizons.
  const double limits_horizon =
      std::find(o.horizons.begin(), o.horizons.end(), 3.0) != o.horizons.end() ? 3.0 : budget_horizon;
  const int limits_steps = static_cast<int>(std::lround(limits_horizon / dt));
  std::vector<LimitRow> limit_rows;
  {
    solver.set_settings(settings);
    Solver limited(rk4, cost, capacity, settings);
    for (const double limit : o.limits_nm) {
      limited.set_input_limits(BallbotModel::Input::Constant(-limit), BallbotModel::Input::Constant(limit));
      LimitRow row;
      row.limit_nm = limit;
      for (const auto& x0 : x0s) {  // warm-up
        solver.solve(x0, limits_steps, lqr_policy);
        limited.solve(x0, limits_steps, lqr_policy);
      }
      std::vector<double> ms, free_ms, excess;
      int at_limits = 0, relaxed = 0;
      long inputs_at_limits = 0;
      for (int rep = 0; rep < o.repeats; ++rep) {
        for (const auto& x0 : x0s) {
          auto start = Clock::now();
          const double J_free = solver.solve(x0, limits_steps, lqr_policy).cost;
          free_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
          start = Clock::now();
          const auto& res = limited.solve(x0, limits_steps, lqr_policy);
          ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
          excess.push_back(res.cost / J_free - 1.0);
          at_limits += res.inputs_at_limits > 0;
          inputs_at_limits += res.inputs_at_limits;
          relaxed += res.relaxed_start;
          if (rep == 0 && (res.status == amc::optcon::IlqgStatus::regularization_limit ||
                           res.status == amc::optcon::IlqgStatus::initial_rollout_diverged)) {
            ++row.not_finished;
          }
        }
      }
      const double n = static_cast<double>(ms.size());
      row.median_ms = percentile(ms, 0.5);
      row.p90_ms = percentile(ms, 0.9);
      row.unconstrained_median_ms = percentile(free_ms, 0.5);
      row.solves_at_limits = at_limits / n;
      row.inputs_at_limits_mean = static_cast<double>(inputs_at_limits) / n;
      row.relaxed_starts = relaxed / n;
      row.cost_excess_median = percentile(excess, 0.5);
      limit_rows.push_back(row);
    }
  }

  const KernelFlops flops = count_kernel_flops(model);
  const double peak = measure_peak_gflops();
  struct KernelLine {
    const char* name;
    double ns;
    long flops;
  };
  const KernelLine kernel_lines[] = {
      {"RK4 step + Jacobians, 4 steps at once (per step)", kernels.rk4_jacobians_ns, flops.rk4_jacobians},
      {"RK4 step + Jacobians, one step", kernels.rk4_jacobians_scalar_ns, flops.rk4_jacobians},
      {"backward (Riccati) step", kernels.backward_step_ns, flops.backward_step},
      {"forward step (RK4 step + cost)", kernels.forward_step_ns, flops.forward_step},
      {"cost expansion", kernels.cost_expansion_ns, flops.cost_expansion},
  };

  if (o.json) {
    std::printf("{\"peak_gflops\":%.2f,\"kernels\":[", peak);
    for (std::size_t i = 0; i < std::size(kernel_lines); ++i) {
      const KernelLine& k = kernel_lines[i];
      std::printf("%s{\"kernel\":\"%s\",\"ns\":%.1f,\"flops\":%ld,\"gflops\":%.2f,\"share_of_peak\":%.3f}",
                  i ? "," : "", k.name, k.ns, k.flops, k.flops / k.ns, k.flops / k.ns / peak);
    }
    std::printf("],\"budget_horizon_s\":%g,\"budgets\":[", budget_horizon);
    for (std::size_t i = 0; i < budget_rows.size(); ++i) {
      const BudgetRow& b = budget_rows[i];
      std::printf("%s{\"budget_ms\":%g,\"solve_ms_median\":%.4f,\"solve_ms_p99\":%.4f,\"solve_ms_max\":%.4f,"
                  "\"mean_iterations\":%.2f,\"cut_share\":%.3f,\"cost_excess_median\":%.3e}",
                  i ? "," : "", b.budget_ms, b.median_ms, b.p99_ms, b.max_ms, b.mean_iterations, b.cut_share,
                  b.cost_excess_median);
    }
    std::printf("],\"limits_horizon_s\":%g,\"limits\":[", limits_horizon);
    for (std::size_t i = 0; i < limit_rows.size(); ++i) {
      const LimitRow& l = limit_rows[i];
      std::printf("%s{\"limit_nm\":%g,\"solve_ms_median\":%.4f,\"solve_ms_p90\":%.4f,"
                  "\"unconstrained_solve_ms_median\":%.4f,\"solves_at_limits\":%.3f,\"inputs_at_limits_mean\":%.2f,"
                  "\"relaxed_starts\":%.3f,\"cost_excess_median\":%.3e,\"not_finished\":%d}",
                  i ? "," : "", l.limit_nm, l.median_ms, l.p90_ms, l.unconstrained_median_ms, l.solves_at_limits,
                  l.inputs_at_limits_mean, l.relaxed_starts, l.cost_excess_median, l.not_finished);
    }
    std::printf("],\"rows\":[");
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Row& w = rows[i];
      std::printf(
          "%s{\"horizon_s\":%g,\"steps\":%d,\"iterations\":%d,\"threads\":%d,\"solve_ms_median\":%.4f,"
          "\"solve_ms_p90\":%.4f,\"rate_hz\":%.1f,\"floor_ratio\":%.3f,\"not_finished\":%d,"
          "\"fractions\":{\"dynamics_derivatives\":%.4f,\"backward_pass\":%.4f,\"forward_pass\":%.4f,"
          "\"cost\":%.4f,\"rest\":%.4f}}",
          i ? "," : "", w.horizon_s, w.steps, w.iterations, settings.threads, w.median_ms, w.p90_ms, w.rate_hz, w.floor_ratio,
          w.not_finished, w.dynamics, w.backward, w.forward, w.cost, w.rest);
    }
    std::printf("],\"kernels_ns\":{\"rk4_step_with_jacobians\":%.1f,\"backward_step\":%.1f,\"forward_step\":%.1f},"
                "\"initial_states\":%d,\"repeats\":%d,\"seed\":%u,\"load_average\":\"%s\"}\n",
                kernels.rk4_jacobians_ns, kernels.backward_step_ns, kernels.forward_step_ns, o.states, o.repeats,
                o.seed, load_average().c_str());
    return 0;
  }

  std::printf("amc-bench: iLQG on the ballbot, paper cost, %d iterations, dt %.2f s, RK4, LQR init;\n"
              "%d initial states (seed %u) x %d solves per horizon; %d thread%s; load average %s\n\n",
              settings.iterations, dt, o.states, o.seed, o.repeats, settings.threads, settings.threads == 1 ? "" : "s",
              load_average().c_str());
  std::printf("| horizon (s) | steps | median (ms) | p90 (ms) | rate (Hz) | dyn+deriv | backward | forward+LS |"
              " cost  | rest  | floor_ratio |\n");
  std::printf("|-------------|-------|-------------|----------|-----------|-----------|----------|------------|"
              "-------|-------|-------------|\n");
  for (const Row& w : rows) {
    std::printf("| %11.1f | %5d | %11.3f | %8.3f | %9.0f | %8.1f%% | %7.1f%% | %9.1f%% | %4.1f%% | %4.1f%% | %11.2f |\n",
                w.horizon_s, w.steps, w.median_ms, w.p90_ms, w.rate_hz, 100 * w.dynamics, 100 * w.backward,
                100 * w.forward, 100 * w.cost, 100 * w.rest, w.floor_ratio);
  }
  std::printf("\nfloor_ratio = median solve / (steps x iterations x (RK4 + Jacobians, 4 at once + backward + forward\n"
              "step)) = median / (steps x iterations x %.0f ns). forward+LS includes the initial rollout; the paper's\n"
              "Fig. 6: dynamics and derivatives > 60%%, iLQG itself ~30%%, MPC overhead ~4%%.\n",
              kernels.sum());
  if (settings.threads > 1) {
    std::printf("With %d threads the linearization and the cost expansion run beside the rollouts and the line\n"
                "search's trials (one thread rolls out, the others linearize behind it): their time is in forward+LS.\n",
                settings.threads);
  }
  std::printf("\nkernels (median ns per call; flops: + - * / counted, an FMA as two; peak: %d-wide FMA chains, this core)\n\n",
              amc::model::Lanes::size);
  std::printf("| kernel                                           | ns      | flops | GFLOP/s | share of peak |\n");
  std::printf("|--------------------------------------------------|---------|-------|---------|---------------|\n");
  for (const KernelLine& k : kernel_lines) {
    std::printf("| %-48s | %7.0f | %5ld | %7.2f | %12.1f%% |\n", k.name, k.ns, k.flops, k.flops / k.ns,
                100.0 * k.flops / k.ns / peak);
  }
  std::printf("| peak (FMA loop)                                  |         |       | %7.2f |        100.0%% |\n", peak);
  std::printf("sin/cos per call, not in the flops: RK4 step + Jacobians %ld, forward step %ld\n",
              flops.transcendental_rk4, flops.transcendental_forward);
  if (!budget_rows.empty()) {
    std::printf("\ntime budget (max_solve_time_s) on the %.1f s horizon, %d iterations asked: %zu solves each\n\n",
                budget_horizon, settings.iterations, static_cast<std::size_t>(o.repeats) * x0s.size());
    std::printf("| budget (ms) | median (ms) | p99 (ms) | max (ms) | iterations | cut by budget | cost vs unbudgeted |\n");
    std::printf("|-------------|-------------|----------|----------|------------|---------------|--------------------|\n");
  }
  for (const BudgetRow& b : budget_rows) {
    std::printf("| %11s | %11.3f | %8.3f | %8.3f | %10.2f | %12.0f%% | %+17.2e |\n",
                b.budget_ms > 0.0 ? (std::to_string(b.budget_ms).substr(0, 5)).c_str() : "none", b.median_ms,
                b.p99_ms, b.max_ms, b.mean_iterations, 100.0 * b.cut_share, b.cost_excess_median);
  }
  if (!limit_rows.empty()) {
    std::printf("\ntorque limits |tau_i| <= L on the %.1f s horizon (control-limited iLQG), each solve followed by an\n"
                "unconstrained one of the same state: %zu of each\n\n",
                limits_horizon, static_cast<std::size_t>(o.repeats) * x0s.size());
    std::printf("| L (N m) | median (ms) | p90 (ms) | unconstrained (ms) | ratio | plans at a limit | inputs at limits |"
                " relaxed start | cost vs unconstrained |\n");
    std::printf("|---------|-------------|----------|--------------------|-------|------------------|------------------|"
                "---------------|-----------------------|\n");
  }
  for (const LimitRow& l : limit_rows) {
    std::printf("| %7.2f | %11.3f | %8.3f | %18.3f | %5.2f | %15.0f%% | %16.1f | %12.0f%% | %+21.2e |\n", l.limit_nm,
                l.median_ms, l.p90_ms, l.unconstrained_median_ms, l.median_ms / l.unconstrained_median_ms,
                100.0 * l.solves_at_limits, l.inputs_at_limits_mean, 100.0 * l.relaxed_starts, l.cost_excess_median);
  }
  int not_finished = 0;
  for (const Row& w : rows) not_finished += w.not_finished;
  for (const LimitRow& l : limit_rows) not_finished += l.not_finished;
  if (not_finished > 0) std::printf("warning: %d solves hit the regularization limit or diverged\n", not_finished);
  return 0;
}
