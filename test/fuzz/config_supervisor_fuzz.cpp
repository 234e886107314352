// config/supervisor.toml: the watchdog's limits, the adaptation's resolution.
#include <cmath>

#include "amc/supervisor/supervisor_config.hpp"
#include "config_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace amc;
  return fuzz::fuzz_config_file(
      "", data, size, [](const auto& path, const auto&) { return supervisor::load_supervisor_config(path); },
      [](const supervisor::SupervisorConfig& c) {
        const auto& w = c.watchdog;
        fuzz::require(fuzz::finite_positive(w.status_timeout_s) && fuzz::finite_positive(w.solve_budget_ms) &&
                          fuzz::finite_positive(w.max_cost),
                      "a watchdog limit that is not positive");
        fuzz::require(w.liveliness_grace_s >= 0 && std::isfinite(w.liveliness_grace_s),
                      "a liveliness grace that is negative");
        fuzz::require(w.cost_growth_factor > 1 && std::isfinite(w.cost_growth_factor) && w.cost_growth_solves >= 1 &&
                          w.healthy_solves_to_return >= 1,
                      "a divergence rule that cannot be met or always is");
        fuzz::require(c.adaptation.goal_resolution_m >= 0 && std::isfinite(c.adaptation.goal_resolution_m),
                      "a goal resolution that is negative");
        fuzz::require(fuzz::finite_positive(c.status_rate_hz), "a status rate that is not positive");
      });
}
