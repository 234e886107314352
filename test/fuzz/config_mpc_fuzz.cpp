// config/mpc.toml: the horizon, iLQG settings, the cost. What the loader
// takes must make a cost and a solver of the ballbot's dimensions.
#include "amc/optcon/mpc_config.hpp"
#include "config_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace amc;
  return fuzz::fuzz_config_file(
      "", data, size, [](const auto& path, const auto&) { return optcon::load_mpc_config(path, 10, 3); },
      [](const optcon::MpcConfig& c) {
        fuzz::require(fuzz::finite_positive(c.step_length) && fuzz::finite_positive(c.horizon),
                      "a step or horizon that is not positive");
        fuzz::require(c.steps() >= 1 && c.steps() <= c.capacity(), "a horizon beyond the solver's capacity");
        optcon::QuadraticCost<10, 3> cost;
        optcon::apply_cost_config(c.cost, cost);  // throws std::invalid_argument on wrong dimensions
        optcon::validate(c.ilqg);                 // throws std::invalid_argument on bad settings
      });
}
