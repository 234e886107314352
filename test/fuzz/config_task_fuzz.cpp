// config/tasks/*.toml: goals, the horizon law, cost scales. What the loader
// takes must start an adaptation layer for the ballbot's MPC.
#include "amc/supervisor/adaptation.hpp"
#include "amc/supervisor/task.hpp"
#include "config_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace amc;
  static const supervisor::MpcLimits limits{0.02, 5.0, 10, 3, 2};
  return fuzz::fuzz_config_file(
      "tasks", data, size, [](const auto& path, const auto&) { return supervisor::load_task(path, limits); },
      [](const supervisor::Task& task) {
        supervisor::Adaptation adaptation(task, limits);  // throws std::invalid_argument on a task it cannot run
        fuzz::require(!supervisor::describe(task).empty(), "a task that cannot be described");
      });
}
