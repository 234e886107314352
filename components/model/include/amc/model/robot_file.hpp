#pragma once

// Robot parameter files (config/robots/*.toml) read into the model parameter
// structs through amc_config, so a wrong file is refused with
// "file:line:column: key: what is wrong" before any model is built.
//
// A robot file holds exactly one robot table, named after its robot (the
// robot registry, components/robots/.../registry.hpp, picks the robot by it),
// and may hold the tables of kPlantTables, which the plants that need them
// read ([mujoco]: the robot's MuJoCo model, components/sim/.../mujoco_plant.hpp);
// the readers here fill two robots' parameters from theirs:
//   [ballbot]   the keys of BallbotParameters  (config/robots/rezero.toml)
//   [cartpole]  the keys of CartPoleParameters (config/robots/cartpole.toml)
// Every key is required (a parameter file that silently falls back to the
// Rezero defaults would hide a typo) except the ballbot's body CoM offset
// (default 0: the CoM on the body axis, as most files have it), every key is
// checked, and keys no field reads are refused -- before missing keys are, so
// a misspelt key is reported with "did you mean ...?" rather than as the key
// it replaces being missing.

#include <array>
#include <filesystem>
#include <string_view>

#include "amc/config/reader.hpp"
#include "amc/model/ballbot.hpp"
#include "amc/model/cartpole.hpp"

namespace amc::model {

// The keys of an open [ballbot] / [cartpole] table; finish() is the caller's,
// so the parameters can also sit inside a larger file.
//   masses, lengths, inertias, gravity, torque/force limits: finite and > 0
//   wheel_zenith_angle_deg: in (0, 90) -- at 0 the three wheel axes d_i lie in
//     the horizontal plane and cannot turn the body about z, at 90 they all
//     coincide with z; in between the wheel Jacobian (det ~ cos^2(a) sin(a))
//     is regular, so the three torques reach all three body rotations.
//   body_com_offset_x, body_com_offset_y: optional, default 0, in
//     [-kMaxBodyComOffset_m, kMaxBodyComOffset_m] (so finite)
inline constexpr double kMaxBodyComOffset_m = 0.05;
BallbotParameters read_ballbot_parameters(amc::config::TableReader& ballbot_table);
CartPoleParameters read_cartpole_parameters(amc::config::TableReader& cartpole_table);

// The tables of a robot file that are not the robot's: its plants read them.
inline constexpr std::array<std::string_view, 1> kPlantTables{"mujoco"};
// Makes them known to root's finish(), their contents left to their readers.
void leave_plant_tables(amc::config::TableReader& root);

// A file with a [ballbot] (resp. [cartpole]) table and the plant tables.
// Throws amc::config::ConfigError.
BallbotParameters load_ballbot_parameters(const std::filesystem::path& file);
CartPoleParameters load_cartpole_parameters(const std::filesystem::path& file);

}  // namespace amc::model
