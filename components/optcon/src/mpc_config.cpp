#include "amc/optcon/mpc_config.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace amc::optcon {

namespace {

using config::Length;
using config::TableReader;

// Steps of `seconds` at `dt`, or -1 when it is not a whole number of steps.
int whole_steps(double seconds, double dt) {
  const double n = std::round(seconds / dt);
  if (!(std::abs(n * dt - seconds) <= 1e-9 * std::max(1.0, seconds)) || n > 1e7) return -1;
  return static_cast<int>(n);
}

IlqgSettings read_ilqg(TableReader& r) {
  using config::at_least;
  using config::greater_than;
  using config::in_range;
  IlqgSettings s;
  const std::string mode =
      r.optional<std::string>("mode", "fixed_iterations", config::one_of({"fixed_iterations", "to_convergence"}));
  s.mode = mode == "to_convergence" ? IterationMode::to_convergence : IterationMode::fixed_iterations;
  s.iterations = r.optional<int>("iterations", s.iterations, at_least(1));
  s.max_iterations = r.optional<int>("max_iterations", s.max_iterations, at_least(1));
  s.tolerance = r.optional<double>("tolerance", s.tolerance, at_least(0.0));
  s.mu_initial = r.optional<double>("mu_initial", s.mu_initial, at_least(0.0));
  s.mu_min = r.optional<double>("mu_min", s.mu_min, greater_than(0.0));
  s.mu_max = r.optional<double>("mu_max", s.mu_max, greater_than(s.mu_min));
  s.mu_factor = r.optional<double>("mu_factor", s.mu_factor, greater_than(1.0));
  s.line_search_steps = r.optional<int>("line_search_steps", s.line_search_steps, at_least(1));
  s.line_search_factor = r.optional<double>("line_search_factor", s.line_search_factor,
                                            in_range(0.0, 1.0, config::Bound::exclusive, config::Bound::exclusive));
  s.min_reduction_ratio = r.optional<double>("min_reduction_ratio", s.min_reduction_ratio,
                                             in_range(0.0, 1.0, config::Bound::inclusive, config::Bound::exclusive));
  s.profile = r.optional<bool>("profile", s.profile);
  s.threads = r.optional<int>("threads", s.threads, in_range(1, 64));
  s.max_solve_time_s = r.optional<double>("max_solve_time_s", s.max_solve_time_s, in_range(0.0, 1.0));
  return s;
}

CostConfig read_cost(TableReader& r, int nx, int nu) {
  using config::at_least;
  using config::greater_than;
  const auto n_x = Length::exactly(static_cast<std::size_t>(nx));
  const auto n_u = Length::exactly(static_cast<std::size_t>(nu));
  auto finite = config::satisfies([](double v) { return std::isfinite(v); }, "must be finite");
  CostConfig c;
  c.running_state_weights = r.array<double>("running_state_weights", n_x, at_least(0.0));
  c.running_input_weights = r.array<double>("running_input_weights", n_u, greater_than(0.0));
  c.running_state_reference = r.array<double>("running_state_reference", n_x, finite);
  c.running_input_reference = r.array<double>("running_input_reference", n_u, finite);
  c.terminal_state_weights = r.array<double>("terminal_state_weights", n_x, at_least(0.0));
  c.terminal_scale = r.required<double>("terminal_scale", at_least(0.0), finite);
  c.goal = r.array<double>("goal", n_x, finite);
  return c;
}

PredictionConfig read_prediction(TableReader& r) {
  using config::at_least;
  using config::at_most;
  using config::greater_than;
  PredictionConfig p;
  p.enabled = r.optional<bool>("enabled", p.enabled);
  p.fixed_delay_s = r.optional<double>("fixed_delay_s", p.fixed_delay_s, at_least(0.0), at_most(1.0));
  p.step_s = r.optional<double>("step_s", p.step_s, greater_than(0.0), at_most(1.0));
  return p;
}

}  // namespace

int MpcConfig::steps() const { return whole_steps(horizon, step_length); }
int MpcConfig::capacity() const { return whole_steps(max_horizon, step_length); }

MpcConfig read_mpc_config(TableReader& root, int nx, int nu) {
  using config::greater_than;
  if (nx < 1 || nu < 1) throw std::invalid_argument("read_mpc_config: nx and nu must be positive");
  MpcConfig c;
  {
    TableReader mpc = root.table("mpc");
    c.step_length = mpc.required<double>("step_length", greater_than(0.0), config::at_most(1.0));
    c.horizon = mpc.required<double>("horizon", greater_than(0.0));
    if (whole_steps(c.horizon, c.step_length) < 1) mpc.fail("horizon", "must be a whole number of steps of step_length");
    c.max_horizon = mpc.required<double>("max_horizon", config::at_least(c.horizon));
    if (whole_steps(c.max_horizon, c.step_length) < 1) {
      mpc.fail("max_horizon", "must be a whole number of steps of step_length, at most 1e7 steps");
    }
    c.warm_start = mpc.optional<bool>("warm_start", c.warm_start);
    const std::string initial =
        mpc.optional<std::string>("initial_policy", "lqr", config::one_of({"lqr", "zero"}));
    c.initial_policy = initial == "zero" ? InitialPolicy::zero : InitialPolicy::lqr;
    c.input_limits = mpc.optional<bool>("input_limits", c.input_limits);
  }
  {
    TableReader ilqg = root.table("ilqg");
    c.ilqg = read_ilqg(ilqg);
  }
  {
    TableReader cost = root.table("cost");
    c.cost = read_cost(cost, nx, nu);
  }
  if (auto prediction = root.optional_table("prediction")) {
    c.prediction = read_prediction(*prediction);
  }
  return c;
}

MpcConfig load_mpc_config(const std::filesystem::path& file, int nx, int nu) {
  return config::load_file(file, [&](TableReader& root) { return read_mpc_config(root, nx, nu); });
}

}  // namespace amc::optcon
