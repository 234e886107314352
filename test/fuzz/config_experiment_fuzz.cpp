// config/scenarios/*.toml read as an experiment for amc-experiment: the
// scenario plus the task, controller and sweep it runs with.
#include "amc/experiment/experiment_file.hpp"
#include "config_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace amc;
  return fuzz::fuzz_config_file(
      "scenarios", data, size,
      [](const auto& path, const auto& config_dir) {
        return experiment::load_experiment_file(path, config_dir, config_dir / "robots/rezero.toml");
      },
      [](const experiment::ExperimentFile& e) {
        fuzz::require(!e.robot_file.empty() && !e.task_file.empty(), "an experiment without a robot or task");
      });
}
