#include "amc/sim/plant.hpp"

#include <system_error>

namespace amc::sim {

bool plant_differs(const std::filesystem::path& robot_file, const std::filesystem::path& plant_file) {
  if (plant_file.empty()) return false;
  std::error_code ec;
  const bool same = std::filesystem::equivalent(robot_file, plant_file, ec);
  return ec || !same;  // a file that cannot be compared is named: loading it says what is wrong
}

std::string describe_plant(const std::filesystem::path& robot_file, const std::filesystem::path& plant_file) {
  if (!plant_differs(robot_file, plant_file)) return "";
  return "; the plant from " + plant_file.string() + ", not the robot file";
}

}  // namespace amc::sim
