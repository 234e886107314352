// The simulated plant: the robot the simulator integrates. By default the
// robot of the robot file the controllers use; a plant file (amc-sim
// --plant-robot, an experiment's plant_robot) gives it parameters of its
// own -- a plant that is not what the MPC believes. It must describe the
// same kind of robot: what the sim publishes (dimensions, units) is the
// robot file's.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "amc/robots/registry.hpp"

namespace amc::sim {

// "the plant's robot file FILE describes a cartpole, not a ballbot as the
// robot file does" when plant_kind is not robot_kind, else "".
std::string plant_kind_mismatch(const std::filesystem::path& plant_file, std::string_view plant_kind,
                                std::string_view robot_kind);

// Throws std::invalid_argument (plant_kind_mismatch) when plant_file, if
// given, describes another kind of robot than robot_kind; config::ConfigError
// when it names no robot.
void check_plant_kind(std::string_view robot_kind, const std::filesystem::path& plant_file);

// The robot file's robot for an empty plant_file, else plant_file's robot.
// Throws as check_plant_kind, and config::ConfigError for a bad file.
template <robots::Robot R>
R load_plant(const R& robot, const std::filesystem::path& plant_file) {
  if (plant_file.empty()) return robot;
  check_plant_kind(R::kind, plant_file);
  return robots::load_robot<R>(plant_file);
}

// Whether the plant comes from a file other than the robot file (the same
// file named twice, by another path too, is not other).
bool plant_differs(const std::filesystem::path& robot_file, const std::filesystem::path& plant_file);

// What integrates the plant: the robot's own model (RK4, Simulator), or
// MuJoCo on the MJCF model the plant's robot file names (mujoco_plant.hpp).
enum class PlantEngineKind { model, mujoco };
// "model", "mujoco"; throws std::invalid_argument "'x' is neither model nor mujoco" for anything else.
PlantEngineKind plant_engine_from_string(std::string_view name);
std::string_view to_string(PlantEngineKind kind);

// "; the plant from FILE, not the robot file" when it differs, else "": for start-up lines.
std::string describe_plant(const std::filesystem::path& robot_file, const std::filesystem::path& plant_file);

}  // namespace amc::sim
