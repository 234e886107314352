// SystemConfig: the shipped file, good and bad system files.
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>

#include "amc/config/system_config.hpp"
#include "test_support.hpp"

using namespace amc::config;
using amc::config::test::error_of;
using amc::config::test::fixture;

namespace {

std::string system_error(const std::string& name) {
  const std::string path = fixture("bad/" + name);
  return error_of([&] { load_system_config(path); });
}

}  // namespace

TEST_CASE("the shipped config/system.toml loads", "[config][system]") {
  const SystemConfig c = load_system_config(std::string(AMC_SOURCE_DIR) + "/config/system.toml");
  CHECK(c.robot == "rezero");
  CHECK(c.dds.domain_id == 0);
  CHECK(c.dds.topic_prefix == "amc");
  CHECK(c.dds.profiles_file == std::filesystem::path(AMC_SOURCE_DIR) / "config/dds/profiles.xml");
  CHECK(c.dds.participant_profile == "amc_loopback");
  CHECK(c.log.level == amc::log::Level::info);
}

TEST_CASE("a system file with every key set loads exactly", "[config][system]") {
  const SystemConfig c = load_system_config(fixture("good/system.toml"));
  CHECK(c.robot == "rezero_2");
  CHECK(c.dds.domain_id == 42);
  CHECK(c.dds.topic_prefix == "lab/amc");
  // "../../../config/dds/profiles.xml" from test/config/good/, normalized.
  CHECK(c.dds.profiles_file == std::filesystem::path(AMC_SOURCE_DIR) / "config/dds/profiles.xml");
  CHECK(c.dds.participant_profile == "amc_multihost");
  CHECK(c.log.level == amc::log::Level::debug);
}

TEST_CASE("a system file with only the required keys takes the defaults", "[config][system]") {
  const SystemConfig c = load_system_config(fixture("good/system_minimal.toml"));
  CHECK(c.robot == "ballbot");
  CHECK(c.dds.domain_id == 0);
  CHECK(c.dds.topic_prefix == "amc");
  CHECK(c.dds.profiles_file == fixture("good/dds/profiles.xml"));
  CHECK(c.dds.participant_profile == "amc_loopback");
  CHECK(c.log.level == amc::log::Level::info);
}

TEST_CASE("bad system files are refused with position, key and reason", "[config][system]") {
  CHECK(system_error("system_syntax.toml") ==
        fixture("bad/system_syntax.toml") +
            ":4:12: Error while parsing key-value pair: expected value, saw '\\n'");
  CHECK(system_error("system_unknown_key.toml") ==
        fixture("bad/system_unknown_key.toml") + ":6:1: logs: unknown key; did you mean \"log\"?");
  CHECK(system_error("system_unknown_subkey.toml") ==
        fixture("bad/system_unknown_subkey.toml") +
            ":6:15: dds.topic_prefx: unknown key; did you mean \"topic_prefix\"?");
  CHECK(system_error("system_wrong_type.toml") ==
        fixture("bad/system_wrong_type.toml") +
            ":4:13: dds.domain_id: expected an integer, got a string");
  CHECK(system_error("system_out_of_range.toml") ==
        fixture("bad/system_out_of_range.toml") +
            ":4:13: dds.domain_id: must be in [0, 232], got 400");
  CHECK(system_error("system_missing_key.toml") ==
        fixture("bad/system_missing_key.toml") + ":3:1: dds.domain_id: missing required key");
  CHECK(system_error("system_missing_table.toml") ==
        fixture("bad/system_missing_table.toml") + ":1:1: dds: missing required table");
  CHECK(system_error("system_bad_enum.toml") ==
        fixture("bad/system_bad_enum.toml") +
            ":7:9: log.level: must be one of \"debug\", \"info\", \"warn\", \"error\", got \"verbose\"");
  CHECK(system_error("system_robot_name.toml") ==
        fixture("bad/system_robot_name.toml") +
            ":2:9: robot: must contain only a-z, 0-9 and _, got \"Rezero-1\"");
  CHECK(system_error("system_profiles_missing.toml") ==
        fixture("bad/system_profiles_missing.toml") +
            ":5:17: dds.profiles_file: no such file: " + fixture("bad/no_such_profiles.xml"));
}

TEST_CASE("system values outside their character sets and lengths are refused", "[config][system]") {
  auto error = [](const std::string& text) {
    return error_of([&] { load_string(text, "s.toml", read_system_config); });
  };
  CHECK(error("robot = ''\n[dds]\ndomain_id = 0\n") == "s.toml:1:9: robot: must not be empty");
  CHECK(error("robot = '" + std::string(64, 'a') + "'\n[dds]\ndomain_id = 0\n") ==
        "s.toml:1:9: robot: must be at most 63 characters long, got 64");
  CHECK(error("robot = 'r'\n[dds]\ndomain_id = -1\n") ==
        "s.toml:3:13: dds.domain_id: must be in [0, 232], got -1");
  CHECK(error("robot = 'r'\n[dds]\ndomain_id = 0\nprofiles_file = '" AMC_SOURCE_DIR "/config'\n") ==
        "s.toml:4:17: dds.profiles_file: not a regular file: " AMC_SOURCE_DIR "/config");
  CHECK(error("robot = 'r'\n[dds]\ndomain_id = 0\ntopic_prefix = 'a.b'\n") ==
        "s.toml:4:16: dds.topic_prefix: must contain only A-Z, a-z, 0-9, _ and /, got \"a.b\"");
}

TEST_CASE("a refused file leaves the previous configuration as it was", "[config][system]") {
  SystemConfig current = load_system_config(fixture("good/system.toml"));
  const SystemConfig before = current;
  // Only a fully checked value is ever assigned: the bad file's good keys
  // (robot, domain_id) never reach `current`.
  CHECK_THROWS_AS(current = load_system_config(fixture("bad/system_bad_enum.toml")), ConfigError);
  CHECK(current == before);
  CHECK(current.robot == "rezero_2");
}
