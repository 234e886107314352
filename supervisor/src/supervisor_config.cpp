#include "amc/supervisor/supervisor_config.hpp"

namespace amc::supervisor {

SupervisorConfig read_supervisor_config(config::TableReader& root) {
  using config::greater_than;
  using config::in_range;
  SupervisorConfig c;
  if (std::optional<config::TableReader> t = root.optional_table("watchdog")) {
    WatchdogSettings& w = c.watchdog;
    w.status_timeout_s = t->optional<double>("status_timeout_s", w.status_timeout_s, in_range(0.001, 10.0));
    w.liveliness_grace_s = t->optional<double>("liveliness_grace_s", w.liveliness_grace_s, in_range(0.0, 10.0));
    w.solve_budget_ms = t->optional<double>("solve_budget_ms", w.solve_budget_ms, in_range(0.01, 10000.0));
    w.max_cost = t->optional<double>("max_cost", w.max_cost, greater_than(0.0));
    w.cost_growth_factor = t->optional<double>("cost_growth_factor", w.cost_growth_factor, greater_than(1.0));
    w.cost_growth_solves = t->optional<int>("cost_growth_solves", w.cost_growth_solves, in_range(1, 100000));
    w.healthy_solves_to_return =
        t->optional<int>("healthy_solves_to_return", w.healthy_solves_to_return, in_range(1, 100000));
  }
  if (std::optional<config::TableReader> t = root.optional_table("adaptation")) {
    c.adaptation.goal_resolution_m =
        t->optional<double>("goal_resolution_m", c.adaptation.goal_resolution_m, in_range(0.0, 1.0));
  }
  if (std::optional<config::TableReader> t = root.optional_table("supervisor")) {
    c.status_rate_hz = t->optional<double>("status_rate_hz", c.status_rate_hz, in_range(0.1, 100.0));
  }
  return c;
}

SupervisorConfig load_supervisor_config(const std::filesystem::path& file) {
  return config::load_file(file, read_supervisor_config);
}

}  // namespace amc::supervisor
