// config/scenarios/*.toml read as a scenario: duration, goal, pushes.
#include <algorithm>
#include <cmath>

#include "amc/sim/scenario.hpp"
#include "config_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace amc;
  return fuzz::fuzz_config_file(
      "scenarios", data, size, [](const auto& path, const auto&) { return sim::load_scenario(path, 10, 2); },
      [](const sim::Scenario& s) {
        fuzz::require(s.goal_m.size() == 2 && s.goal_m.allFinite(), "a goal of the wrong dimension");
        fuzz::require(s.initial_state.empty() || s.initial_state.size() == 10, "an initial state of the wrong size");
        fuzz::require(std::is_sorted(s.pushes.begin(), s.pushes.end(),
                                     [](const auto& a, const auto& b) { return a.time_s < b.time_s; }),
                      "pushes out of time order");
        for (const auto& p : s.pushes) {
          fuzz::require(std::isfinite(p.time_s) && std::isfinite(p.x) && std::isfinite(p.y) &&
                            std::isfinite(p.duration_s) && p.duration_s >= 0,
                        "a push that is not finite");
        }
      });
}
