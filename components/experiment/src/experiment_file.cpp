#include "amc/experiment/experiment_file.hpp"

#include <cmath>
#include <stdexcept>

#include "amc/config/reader.hpp"
#include "amc/robots/registry.hpp"
#include "amc/sim/plant.hpp"

namespace amc::experiment {

const char* to_string(Controller c) {
  switch (c) {
    case Controller::mpc: return "mpc";
    case Controller::lqr: return "lqr";
    case Controller::plain_lqr: return "plain_lqr";
  }
  return "?";
}

Controller controller_from_string(const std::string& s) {
  if (s == "mpc") return Controller::mpc;
  if (s == "lqr") return Controller::lqr;
  if (s == "plain_lqr" || s == "plain-lqr") return Controller::plain_lqr;
  throw std::invalid_argument("controller '" + s + "' is not mpc, lqr or plain_lqr");
}

ExperimentFile load_experiment_file(const std::filesystem::path& file, const std::filesystem::path& config_dir,
                                    const std::filesystem::path& default_robot_file) {
  return config::load_file(file, [&](config::TableReader& root) {
    ExperimentFile e;
    e.file = file;
    config::TableReader x = root.table("experiment");
    // The robot first: its dimensions shape the scenario.
    e.robot_file = x.contains("robot") ? x.resolve(x.required<std::string>("robot", config::non_empty()))
                                       : default_robot_file;
    e.robot = robots::load_description(e.robot_file);
    if (x.contains("plant_robot")) {
      e.plant_robot_file = x.resolve(x.required<std::string>("plant_robot", config::non_empty()));
      const std::string problem =
          sim::plant_kind_mismatch(e.plant_robot_file, robots::robot_kind(e.plant_robot_file), e.robot->kind());
      if (!problem.empty()) x.fail("plant_robot", problem);
    }
    e.scenario = sim::read_scenario(root, e.robot->nx(), e.robot->task_dim());
    const std::string task = x.required<std::string>("task", config::non_empty());
    e.task_file = x.resolve(task);
    e.controller = controller_from_string(
        x.optional<std::string>("controller", "mpc", config::one_of({"mpc", "lqr", "plain_lqr"})));
    auto named = [&](const char* key) {
      const std::string given = x.optional<std::string>(key, "");
      return given.empty() ? config_dir / (std::string(key) + ".toml") : x.resolve(given);
    };
    e.mpc_file = named("mpc");
    e.sim_file = named("sim");
    e.rt_loop_file = named("rt_loop");
    e.supervisor_file = named("supervisor");
    // The estimator's settings: the file's, else the config folder's when it
    // has one (the cart-pole's and the quadrotor's have none: nothing to estimate).
    e.estimator_file = named("estimator");
    if (!x.contains("estimator") && !std::filesystem::exists(e.estimator_file)) e.estimator_file.clear();
    if (auto sweep = root.optional_table("sweep")) {
      const auto positive = config::satisfies([](double v) { return std::isfinite(v) && v > 0.0; },
                                              "must be a finite distance > 0");
      e.sweep.distances_m = sweep->array<double>("distances_m", config::Length::at_least(1), positive);
      for (const std::string& c : sweep->array<std::string>("controllers", config::Length::at_least(1),
                                                            config::one_of({"mpc", "lqr", "plain_lqr"}))) {
        e.sweep.controllers.push_back(controller_from_string(c));
      }
    }
    return e;
  });
}

}  // namespace amc::experiment
