#include "amc/sim/plant.hpp"

#include <stdexcept>
#include <system_error>

namespace amc::sim {

std::string plant_kind_mismatch(const std::filesystem::path& plant_file, std::string_view plant_kind,
                                std::string_view robot_kind) {
  if (plant_kind == robot_kind) return "";
  return "the plant's robot file " + plant_file.string() + " describes a " + std::string(plant_kind) + ", not a " +
         std::string(robot_kind) + " as the robot file does";
}

void check_plant_kind(std::string_view robot_kind, const std::filesystem::path& plant_file) {
  if (plant_file.empty()) return;
  const std::string problem = plant_kind_mismatch(plant_file, robots::robot_kind(plant_file), robot_kind);
  if (!problem.empty()) throw std::invalid_argument(problem);
}

bool plant_differs(const std::filesystem::path& robot_file, const std::filesystem::path& plant_file) {
  if (plant_file.empty()) return false;
  std::error_code ec;
  const bool same = std::filesystem::equivalent(robot_file, plant_file, ec);
  return ec || !same;  // a file that cannot be compared is named: loading it says what is wrong
}

PlantEngineKind plant_engine_from_string(std::string_view name) {
  if (name == "model") return PlantEngineKind::model;
  if (name == "mujoco") return PlantEngineKind::mujoco;
  throw std::invalid_argument("'" + std::string(name) + "' is neither model nor mujoco");
}

std::string_view to_string(PlantEngineKind kind) { return kind == PlantEngineKind::mujoco ? "mujoco" : "model"; }

std::string describe_plant(const std::filesystem::path& robot_file, const std::filesystem::path& plant_file) {
  if (!plant_differs(robot_file, plant_file)) return "";
  return "; the plant from " + plant_file.string() + ", not the robot file";
}

}  // namespace amc::sim
