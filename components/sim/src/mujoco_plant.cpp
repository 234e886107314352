#include "amc/sim/mujoco_plant.hpp"

#include <array>
#include <stdexcept>

#include "amc/config/reader.hpp"
#include "amc/model/robot_file.hpp"
#include "amc/robots/registry.hpp"

namespace amc::sim {

std::filesystem::path mujoco_model_file(const std::filesystem::path& robot_file) {
  return config::load_file(robot_file, [](config::TableReader& root) {
    for (const std::string_view kind : robots::RegisteredRobots::kinds) root.leave_to_others(kind);
    model::leave_plant_tables(root);
    std::optional<config::TableReader> table = root.optional_table("mujoco");
    if (!table) {
      root.fail("the robot file names no MuJoCo model: add [mujoco] with model = \"FILE.xml\" (relative to it)");
    }
    const std::filesystem::path file = table->resolve(table->required<std::string>("model", config::non_empty()));
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) table->fail("model", "no such file: " + file.string());
    table->finish();
    return file;
  });
}

MujocoModel::MujocoModel(const std::filesystem::path& file) : file_(file) {
  std::array<char, 1000> error{};
  model_ = mj_loadXML(file.c_str(), nullptr, error.data(), static_cast<int>(error.size()));
  if (!model_) throw std::invalid_argument(file.string() + ": MuJoCo: " + error.data());
  data_ = mj_makeData(model_);
  if (!data_) {
    mj_deleteModel(model_);
    throw std::runtime_error(file.string() + ": MuJoCo could not make the model's data");
  }
}

MujocoModel::~MujocoModel() {
  mj_deleteData(data_);
  mj_deleteModel(model_);
}

bool MujocoModel::take_bad_numbers() {
  const int seen = data_->warning[mjWARN_BADQPOS].number + data_->warning[mjWARN_BADQVEL].number +
                   data_->warning[mjWARN_BADQACC].number + data_->warning[mjWARN_BADCTRL].number;
  const bool news = seen != bad_seen_;
  bad_seen_ = seen;
  return news;
}

std::string mujoco_version() { return std::string("MuJoCo ") + mj_versionString(); }

}  // namespace amc::sim
