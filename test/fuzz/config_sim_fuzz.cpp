// config/sim.toml: the plant's integration step, noise, seed.
#include <cmath>

#include "amc/sim/simulator.hpp"
#include "config_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace amc;
  return fuzz::fuzz_config_file(
      "", data, size, [](const auto& path, const auto&) { return sim::load_sim_config(path); },
      [](const sim::SimConfig& c) {
        fuzz::require(fuzz::finite_positive(c.step_s), "a step that is not positive");
        fuzz::require(fuzz::finite_positive(c.true_state_rate_hz), "a ground-truth rate that is not positive");
        for (double s : c.input_noise_sigma) fuzz::require(s >= 0 && std::isfinite(s), "a negative noise sigma");
        fuzz::require(std::isfinite(c.fall_tilt_rad), "a fall tilt that is not finite");
        const auto& l = c.push_limits;
        fuzz::require(fuzz::finite_positive(l.body_rate_rad_s) && fuzz::finite_positive(l.force_n) &&
                          fuzz::finite_positive(l.force_duration_s) && fuzz::finite_positive(l.place_m),
                      "a push limit that is not positive");
      });
}
