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
  int states = 16;     // initial states
  int repeats = 8;     // timed solves per initial state and horizon
  unsigned seed = 1;   // of the initial states
  bool json = false;
  int threads = 1;     // of the linearization (IlqgSettings::threads)
  std::string robot;   // a ballbot robot file; empty: the model's built-in Rezero
};

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: amc-bench [--json] [--horizons 0.5,1,2,3,4,5] [--states N] [--repeats N] [--seed N]\n"
               "                 [--threads N]\n"
               "  iLQG speed test of Neunert et al. (Sec. V-C, V-F): ballbot, paper cost, 4 iterations,\n"
               "  0.02 s RK4 steps, LQR initialization, seeded initial states 0.5-2 m from the goal.\n"
               "  --json       print {\"rows\":[...],\"kernels_ns\":{...}} instead of a table\n"
               "  --horizons   comma-separated horizons in seconds (multiples of 0.02)\n"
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
    } else if (arg == "--horizons") {
      const char* v = value();
      if (!v) return false;
      o.horizons.clear();
      std::stringstream list(v);
      std::string item;
      while (std::getline(list, item, ',')) {
        char* end = nullptr;
        const double h = std::strtod(item.c_str(), &end);
        if (end == item.c_str() || *end != '\0' || !(h >= 0.02) || h > 60.0) return false;
        o.horizons.push_back(h);
      }
      if (o.horizons.empty()) return false;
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
  double rk4_jacobians_ns = 0.0;
  double backward_step_ns = 0.0;
  double forward_step_ns = 0.0;
  double sum() const { return rk4_jacobians_ns + backward_step_ns + forward_step_ns; }
};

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
  for (int k = 0; k < steps; ++k) {
    const auto i = static_cast<std::size_t>(k);
    xs[i] = solver.state(k);
    us[i] = solver.input(k);
    rk4.step_with_jacobians(xs[i], us[i], x_next, data[i].A, data[i].B, ws);
    cost.running_derivatives(xs[i], us[i], data[i].cost);
  }
  xs.back() = solver.state(steps);
  amc::optcon::TerminalCostDerivatives<10> terminal;
  cost.terminal_derivatives(xs.back(), terminal);
  Solver::BackwardWorkspace bws;
  double dV1 = 0.0, dV2 = 0.0;
  auto at = [steps](int i) { return static_cast<std::size_t>(i % steps); };

  Kernels k;
  k.rk4_jacobians_ns = ns_per_call([&](int i) {
    rk4.step_with_jacobians(xs[at(i)], us[at(i)], x_next, data[at(i)].A, data[at(i)].B, ws);
    keep(x_next);
    keep(data[at(i)]);
  });
  k.backward_step_ns = ns_per_call([&](int i) {
    const int j = steps - 1 - static_cast<int>(at(i));
    if (j == steps - 1) {
      bws.Vx = terminal.hx;
      bws.Vxx = terminal.hxx;
    }
    Solver::backward_step(data[static_cast<std::size_t>(j)], 0.0, bws, dV1, dV2);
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

  if (o.json) {
    std::printf("{\"rows\":[");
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
  std::printf("\nkernels (ns per step, median): RK4 step + Jacobians %.0f, backward step %.0f, forward step %.0f; "
              "sum %.0f\n",
              kernels.rk4_jacobians_ns, kernels.backward_step_ns, kernels.forward_step_ns, kernels.sum());
  std::printf("floor_ratio = median solve / (steps x iterations x kernel sum). forward+LS includes the initial\n"
              "rollout; the paper's Fig. 6: dynamics and derivatives > 60%%, iLQG itself ~30%%, MPC overhead ~4%%.\n");
  int not_finished = 0;
  for (const Row& w : rows) not_finished += w.not_finished;
  if (not_finished > 0) std::printf("warning: %d solves hit the regularization limit or diverged\n", not_finished);
  return 0;
}
