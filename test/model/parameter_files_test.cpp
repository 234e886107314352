// Robot parameter files through the real loaders (amc/model/robot_file.hpp):
// the shipped files equal the struct defaults, every key lands in the field of
// its name, and bad files are refused with "file:line:column: key: problem".
// Which robot a file names is the registry's (test/robots/registry_test.cpp).

#include <catch2/catch.hpp>

#include "config_error.hpp"

#include <array>
#include <string>
#include <utility>

#include "amc/config/error.hpp"
#include "amc/config/reader.hpp"
#include "amc/model/ballbot.hpp"
#include "amc/model/cartpole.hpp"
#include "amc/model/robot_file.hpp"

using amc::config::ConfigError;
using amc::config::TableReader;
using amc::model::BallbotParameters;
using amc::model::CartPoleParameters;

namespace {

// Every field with the key that must fill it, written out independently of
// the loader (which derives its keys from the field names).
const std::array<std::pair<const char*, double BallbotParameters::*>, 12> kBallbotFields{{
    {"ball_radius", &BallbotParameters::ball_radius},
    {"ball_mass", &BallbotParameters::ball_mass},
    {"ball_inertia", &BallbotParameters::ball_inertia},
    {"body_mass", &BallbotParameters::body_mass},
    {"body_com_height", &BallbotParameters::body_com_height},
    {"body_inertia_x", &BallbotParameters::body_inertia_x},
    {"body_inertia_y", &BallbotParameters::body_inertia_y},
    {"body_inertia_z", &BallbotParameters::body_inertia_z},
    {"wheel_radius", &BallbotParameters::wheel_radius},
    {"wheel_zenith_angle_deg", &BallbotParameters::wheel_zenith_angle_deg},
    {"gravity", &BallbotParameters::gravity},
    {"max_motor_torque", &BallbotParameters::max_motor_torque},
}};
// The optional ones (default 0), in [-0.05, 0.05] m.
const std::array<std::pair<const char*, double BallbotParameters::*>, 2> kBallbotOffsetFields{{
    {"body_com_offset_x", &BallbotParameters::body_com_offset_x},
    {"body_com_offset_y", &BallbotParameters::body_com_offset_y},
}};
const std::array<std::pair<const char*, double CartPoleParameters::*>, 5> kCartPoleFields{{
    {"cart_mass", &CartPoleParameters::cart_mass},
    {"pole_mass", &CartPoleParameters::pole_mass},
    {"pole_length", &CartPoleParameters::pole_length},
    {"gravity", &CartPoleParameters::gravity},
    {"max_force", &CartPoleParameters::max_force},
}};
// A field added to a struct must get a key in its file, in robot_file.cpp and here.
static_assert(sizeof(BallbotParameters) == (kBallbotFields.size() + kBallbotOffsetFields.size()) * sizeof(double));
static_assert(sizeof(CartPoleParameters) == kCartPoleFields.size() * sizeof(double));

std::string shipped(const std::string& name) { return std::string(AMC_SOURCE_DIR) + "/config/robots/" + name; }
std::string bad(const std::string& name) { return std::string(AMC_SOURCE_DIR) + "/test/model/bad/" + name; }

using amc::test::error_of;

std::string ballbot_file_error(const std::string& name) {
  return error_of([&] { amc::model::load_ballbot_parameters(bad(name)); });
}

template <class P, std::size_t N>
void require_defaults(const P& loaded, const std::array<std::pair<const char*, double P::*>, N>& fields) {
  const P defaults;
  for (const auto& [key, member] : fields) {
    INFO(key);
    REQUIRE(loaded.*member == defaults.*member);
  }
}

// A table with every key set to a value of its own (0.5, 1.5, 2.5, ...: all
// positive, the zenith angle lands at 9.5 deg), none equal to a default.
template <class P, std::size_t N>
std::string distinct_values_table(const char* table, const std::array<std::pair<const char*, double P::*>, N>& fields) {
  std::string text = std::string("[") + table + "]\n";
  for (std::size_t i = 0; i < N; ++i) text += std::string(fields[i].first) + " = " + std::to_string(0.5 + i) + "\n";
  return text;
}

}  // namespace

TEST_CASE("config/robots/rezero.toml loads and equals the BallbotParameters defaults", "[model][config]") {
  require_defaults(amc::model::load_ballbot_parameters(shipped("rezero.toml")), kBallbotFields);
  require_defaults(amc::model::load_ballbot_parameters(shipped("rezero.toml")), kBallbotOffsetFields);
}

TEST_CASE("config/robots/cartpole.toml loads and equals the CartPoleParameters defaults", "[model][config]") {
  require_defaults(amc::model::load_cartpole_parameters(shipped("cartpole.toml")), kCartPoleFields);
}

TEST_CASE("every key of a robot table fills the field of its name", "[model][config]") {
  // Equal-to-default checks cannot see a field the loader forgets to assign;
  // distinct values can, and also a key read into the wrong field.
  const BallbotParameters b = amc::config::load_string(
      distinct_values_table("ballbot", kBallbotFields), "ballbot.toml", [](TableReader& root) {
        TableReader table = root.table("ballbot");
        return amc::model::read_ballbot_parameters(table);
      });
  for (std::size_t i = 0; i < kBallbotFields.size(); ++i) {
    INFO(kBallbotFields[i].first);
    REQUIRE(b.*kBallbotFields[i].second == 0.5 + static_cast<double>(i));
  }
  // The offsets are optional: left out, they are 0; given, each lands in its field.
  for (const auto& [key, member] : kBallbotOffsetFields) REQUIRE(b.*member == 0.0);
  const BallbotParameters o = amc::config::load_string(
      distinct_values_table("ballbot", kBallbotFields) + "body_com_offset_x = 0.007\nbody_com_offset_y = -0.011\n",
      "ballbot.toml", [](TableReader& root) {
        TableReader table = root.table("ballbot");
        return amc::model::read_ballbot_parameters(table);
      });
  CHECK(o.body_com_offset_x == 0.007);
  CHECK(o.body_com_offset_y == -0.011);
  CHECK(o.body_com_height == b.body_com_height);
  const CartPoleParameters c = amc::config::load_string(
      distinct_values_table("cartpole", kCartPoleFields), "cartpole.toml", [](TableReader& root) {
        TableReader table = root.table("cartpole");
        return amc::model::read_cartpole_parameters(table);
      });
  for (std::size_t i = 0; i < kCartPoleFields.size(); ++i) {
    INFO(kCartPoleFields[i].first);
    REQUIRE(c.*kCartPoleFields[i].second == 0.5 + static_cast<double>(i));
  }
}

TEST_CASE("a robot table can sit inside a larger file", "[model][config]") {
  // read_*_parameters refuses unknown keys of its own table only, so the
  // keys of the surrounding document stay the caller's to read.
  const std::string text = "[experiment]\nname = \"push\"\n\n" + distinct_values_table("ballbot", kBallbotFields);
  const auto [name, p] = amc::config::load_string(text, "experiment.toml", [](TableReader& root) {
    TableReader table = root.table("ballbot");
    BallbotParameters parameters = amc::model::read_ballbot_parameters(table);
    return std::pair{root.table("experiment").required<std::string>("name"), parameters};
  });
  CHECK(name == "push");
  CHECK(p.ball_radius == 0.5);
  // ...and what nobody reads is still refused by the caller's finish().
  CHECK(error_of([&] {
          amc::config::load_string(text, "experiment.toml", [](TableReader& root) {
            TableReader table = root.table("ballbot");
            return amc::model::read_ballbot_parameters(table);
          });
        }) == "experiment.toml:1:1: experiment: unknown key");  // the unread table as a whole
}

TEST_CASE("bad robot files are refused with position, key and reason", "[model][config]") {
  CHECK(ballbot_file_error("ballbot_unknown_key.toml") ==
        bad("ballbot_unknown_key.toml") + ":6:12: ballbot.body_mas: unknown key; did you mean \"body_mass\"?");
  CHECK(ballbot_file_error("ballbot_negative_mass.toml") ==
        bad("ballbot_negative_mass.toml") + ":4:13: ballbot.ball_mass: must be > 0, got -2.65");
  CHECK(ballbot_file_error("ballbot_missing_key.toml") ==
        bad("ballbot_missing_key.toml") + ":2:1: ballbot.gravity: missing required key");
  CHECK(ballbot_file_error("ballbot_zenith_range.toml") ==
        bad("ballbot_zenith_range.toml") + ":12:26: ballbot.wheel_zenith_angle_deg: must be in (0, 90), got 90");
  CHECK(ballbot_file_error("ballbot_wrong_type.toml") ==
        bad("ballbot_wrong_type.toml") +
            ":6:13: ballbot.body_mass: expected a floating-point number, got a string");
  CHECK(ballbot_file_error("ballbot_stray_key.toml") == bad("ballbot_stray_key.toml") + ":2:9: robot: unknown key");
  CHECK(error_of([] { amc::model::load_cartpole_parameters(bad("cartpole_infinite_length.toml")); }) ==
        bad("cartpole_infinite_length.toml") + ":5:15: cartpole.pole_length: must be finite, got inf");
}

TEST_CASE("the typed loaders refuse the other model's file and the zenith angle's ends", "[model][config]") {
  CHECK(error_of([] { amc::model::load_ballbot_parameters(shipped("cartpole.toml")); }) ==
        shipped("cartpole.toml") + ":1:1: ballbot: missing required table");
  CHECK(error_of([] { amc::model::load_cartpole_parameters(shipped("rezero.toml")); }) ==
        shipped("rezero.toml") + ":1:1: cartpole: missing required table");
  CHECK(error_of([] { amc::model::load_ballbot_parameters(bad("no_such_file.toml")); }) ==
        bad("no_such_file.toml") + ": cannot open file: No such file or directory");
  // The open range (0, 90): both ends refused, values just inside accepted.
  auto with_zenith = [](const std::string& value) {
    std::string text = distinct_values_table("ballbot", kBallbotFields);
    const std::string key = "wheel_zenith_angle_deg = ";
    const std::size_t at = text.find(key) + key.size();
    text.replace(at, text.find('\n', at) - at, value);
    return amc::config::load_string(text, "zenith.toml", [](TableReader& root) {
      TableReader table = root.table("ballbot");
      return amc::model::read_ballbot_parameters(table);
    });
  };
  CHECK(error_of([&] { with_zenith("0.0"); }) ==
        "zenith.toml:11:26: ballbot.wheel_zenith_angle_deg: must be in (0, 90), got 0");
  CHECK(with_zenith("0.5").wheel_zenith_angle_deg == 0.5);
  CHECK(with_zenith("89.5").wheel_zenith_angle_deg == 89.5);
}

TEST_CASE("the ballbot's CoM offsets are finite and at most 5 cm, refused with their position", "[model][config]") {
  // Line 14: the table's header and its 12 required keys come first.
  auto with_offset = [](const std::string& line) {
    return amc::config::load_string(distinct_values_table("ballbot", kBallbotFields) + line + "\n", "offset.toml",
                                    [](TableReader& root) {
                                      TableReader table = root.table("ballbot");
                                      return amc::model::read_ballbot_parameters(table);
                                    });
  };
  CHECK(with_offset("body_com_offset_x = 0.05").body_com_offset_x == 0.05);
  CHECK(with_offset("body_com_offset_y = -0.05").body_com_offset_y == -0.05);
  CHECK(error_of([&] { with_offset("body_com_offset_x = 0.0501"); }) ==
        "offset.toml:14:21: ballbot.body_com_offset_x: must be in [-0.05, 0.05], got 0.0501");
  CHECK(error_of([&] { with_offset("body_com_offset_y = -0.06"); }) ==
        "offset.toml:14:21: ballbot.body_com_offset_y: must be in [-0.05, 0.05], got -0.06");
  CHECK(error_of([&] { with_offset("body_com_offset_y = nan"); }) ==
        "offset.toml:14:21: ballbot.body_com_offset_y: must be a number, got nan");
  CHECK(error_of([&] { with_offset("body_com_offset_x = inf"); }) ==
        "offset.toml:14:21: ballbot.body_com_offset_x: must be in [-0.05, 0.05], got inf");
  CHECK(error_of([&] { with_offset("body_com_offset_x = \"5 mm\""); }) ==
        "offset.toml:14:21: ballbot.body_com_offset_x: expected a floating-point number, got a string");
  CHECK(error_of([&] { with_offset("body_com_ofset_x = 0.01"); }) ==
        "offset.toml:14:20: ballbot.body_com_ofset_x: unknown key; did you mean \"body_com_offset_x\"?");
}
