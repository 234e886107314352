// config/estimator.toml: the parameter estimator's settings.
#include "amc/estimator/estimator_settings.hpp"
#include "config_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace amc;
  return fuzz::fuzz_config_file(
      "", data, size, [](const auto& path, const auto&) { return estimator::load_estimator_settings(path); },
      [](const estimator::EstimatorSettings& s) {
        fuzz::require(fuzz::finite_positive(s.period_s) && fuzz::finite_positive(s.window_s) &&
                          fuzz::finite_positive(s.update_period_s) && fuzz::finite_positive(s.compare_block_s),
                      "a time that is not positive");
        fuzz::require(s.holdout_fraction > 0 && s.holdout_fraction < 1, "a held-out fraction outside (0, 1)");
        fuzz::require(s.min_fit_s + s.min_holdout_s <= s.window_s, "a window too short for its fit and holdout");
        fuzz::require(s.max_iterations >= 1 && s.outlier_rounds >= 1, "a fit that cannot run");
        for (const auto& p : s.parameters) {
          fuzz::require(!p.name.empty() && fuzz::finite_positive(p.max_std) && p.min_change >= 0,
                        "a parameter limit that is not positive");
        }
      });
}
