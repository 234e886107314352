// SystemConfig: the shipped file, good and bad system files.
#include <filesystem>
#include <string>
#include <vector>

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
  // The embedded default: the simulated robot, the RT loop, the MPC, the supervisor, the estimator, in that order.
  CHECK(c.launch.stop_timeout_s == 2);
  REQUIRE(c.launch.components.size() == 5);
  const char* names[] = {"sim", "rt_loop", "mpc", "supervisor", "estimator"};
  const char* executables[] = {"amc-sim", "amc-rt-loop", "amc-mpc", "amc-supervisor", "amc-estimator"};
  for (std::size_t i = 0; i < 5; ++i) {
    const LaunchComponentConfig& component = c.launch.components[i];
    CHECK(component.name == names[i]);
    CHECK(component.executable == executables[i]);
    REQUIRE(component.args.size() >= 2);
    CHECK(component.args[0] == "--system");
    CHECK(component.args[1] == "{system}");  // every component reads the file amc-launch was given
    CHECK(component.restart == RestartPolicy::on_failure);
  }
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
  // No [launch] table: nothing to launch, the stop timeout at its default.
  CHECK(c.launch.stop_timeout_s == 2.0);
  CHECK(c.launch.components.empty());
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

TEST_CASE("a [launch] table loads every key exactly, and defaults for the rest", "[config][system][launch]") {
  const SystemConfig c = load_system_config(fixture("good/system_launch.toml"));
  CHECK(c.launch.stop_timeout_s == 3.5);
  REQUIRE(c.launch.components.size() == 2);
  const LaunchComponentConfig& sim = c.launch.components[0];
  CHECK(sim.name == "sim-1");
  CHECK(sim.executable == "/opt/amc/bin/amc-sim");
  CHECK(sim.args == std::vector<std::string>{"--robot", "ballbot", ""});
  CHECK(sim.restart == RestartPolicy::always);
  CHECK(sim.restart_delay_s == 0.25);
  CHECK(sim.start_limit_burst == 3);
  CHECK(sim.start_limit_interval_s == 0.0);
  CHECK(sim.start_delay_s == 1.0);
  CHECK(sim.type == ServiceType::notify);
  CHECK(sim.start_timeout_s == 20.0);
  CHECK(sim.watchdog_s == 1.5);
  CHECK(sim.cpu_affinity == std::vector<int>{2, 3});
  const LaunchComponentConfig& rt = c.launch.components[1];
  CHECK(rt.name == "rt_loop");
  // Kept as written: amc-launch resolves it against its bin dir, not this file's directory.
  CHECK(rt.executable == "amc-rt-loop");
  CHECK(rt.args.empty());
  CHECK(rt.restart == RestartPolicy::on_failure);
  CHECK(rt.restart_delay_s == 0.5);
  CHECK(rt.start_limit_burst == 5);
  CHECK(rt.start_limit_interval_s == 10.0);
  CHECK(rt.start_delay_s == 0.0);
  CHECK(rt.type == ServiceType::simple);
  CHECK(rt.start_timeout_s == 10.0);
  CHECK(rt.watchdog_s == 0.0);
  CHECK(rt.cpu_affinity.empty());
}

TEST_CASE("an empty [launch] table takes the defaults", "[config][system][launch]") {
  const SystemConfig c = load_string("robot = 'r'\n[dds]\ndomain_id = 0\nprofiles_file = '" AMC_SOURCE_DIR
                                     "/config/dds/profiles.xml'\n[launch]\n",
                                     "s.toml", read_system_config);
  CHECK(c.launch == LaunchConfig{});
  CHECK(c.launch.stop_timeout_s == 2.0);
}

TEST_CASE("bad [launch] tables are refused with position, key and reason", "[config][system][launch]") {
  CHECK(system_error("launch_name.toml") ==
        fixture("bad/launch_name.toml") +
            ":7:8: launch.component[0].name: must contain only a-z, 0-9, _ and -, got \"Sim\"");
  CHECK(system_error("launch_duplicate.toml") ==
        fixture("bad/launch_duplicate.toml") +
            ":16:8: launch.component[2].name: duplicate component name, already used by launch.component[0]");
  CHECK(system_error("launch_restart.toml") ==
        fixture("bad/launch_restart.toml") +
            ":9:11: launch.component[0].restart: must be one of \"no\", \"on-failure\", \"always\", got "
            "\"on-abnormal\"");
  CHECK(system_error("launch_burst.toml") ==
        fixture("bad/launch_burst.toml") + ":9:21: launch.component[0].start_limit_burst: must be >= 1, got 0");
  CHECK(system_error("launch_stop_timeout.toml") ==
        fixture("bad/launch_stop_timeout.toml") + ":7:18: launch.stop_timeout_s: must be in (0, 3600], got 0");
  // The first entry lacking it is named, at its [[launch.component]] header.
  CHECK(system_error("launch_missing_executable.toml") ==
        fixture("bad/launch_missing_executable.toml") +
            ":6:1: launch.component[0].executable: missing required key");
  CHECK(system_error("launch_unknown_key.toml") ==
        fixture("bad/launch_unknown_key.toml") +
            ":9:17: launch.component[0].restart_delay: unknown key; did you mean \"restart_delay_s\"?");
  CHECK(system_error("launch_args_type.toml") ==
        fixture("bad/launch_args_type.toml") +
            ":9:19: launch.component[0].args[1]: expected a string, got an integer");
  CHECK(system_error("launch_component_table.toml") ==
        fixture("bad/launch_component_table.toml") +
            ":6:1: launch.component: expected an array of tables, got a table");
}

TEST_CASE("[launch] values outside their ranges and character sets are refused", "[config][system][launch]") {
  const std::string head = "robot = 'r'\n[dds]\ndomain_id = 0\nprofiles_file = '" AMC_SOURCE_DIR
                           "/config/dds/profiles.xml'\n";
  auto error = [&](const std::string& text) {
    return error_of([&] { load_string(head + text, "s.toml", read_system_config); });
  };
  const std::string entry = "[[launch.component]]\nname = 'sim'\nexecutable = 'amc-sim'\n";
  CHECK(error("[launch]\nstop_timeout_s = inf\n") == "s.toml:6:18: launch.stop_timeout_s: must be in (0, 3600], got inf");
  CHECK(error("[launch]\nstop_timeout_s = -1\n") == "s.toml:6:18: launch.stop_timeout_s: must be in (0, 3600], got -1");
  CHECK(error(entry + "restart_delay_s = -0.1\n") ==
        "s.toml:8:19: launch.component[0].restart_delay_s: must be in [0, 3600], got -0.1");
  CHECK(error(entry + "start_delay_s = 3600.5\n") ==
        "s.toml:8:17: launch.component[0].start_delay_s: must be in [0, 3600], got 3600.5");
  CHECK(error(entry + "start_limit_interval_s = -inf\n") ==
        "s.toml:8:26: launch.component[0].start_limit_interval_s: must be in [0, 86400], got -inf");
  CHECK(error(entry + "type = 'forking'\n") ==
        "s.toml:8:8: launch.component[0].type: must be one of \"simple\", \"notify\", got \"forking\"");
  CHECK(error(entry + "watchdog_s = 0.0005\n") ==
        "s.toml:8:14: launch.component[0].watchdog_s: must be 0 (no watchdog) or at least 0.001 s");
  CHECK(error(entry + "start_timeout_s = 0\n") ==
        "s.toml:8:19: launch.component[0].start_timeout_s: must be in (0, 3600], got 0");
  CHECK(error(entry + "cpu_affinity = [0, 1024]\n") ==
        "s.toml:8:20: launch.component[0].cpu_affinity[1]: must be in [0, 1023], got 1024");
  CHECK(error(entry + "start_limit_burst = 1.5\n") ==
        "s.toml:8:21: launch.component[0].start_limit_burst: expected an integer, got a floating-point number");
  CHECK(error("[[launch.component]]\nname = ''\nexecutable = 'x'\n") ==
        "s.toml:6:8: launch.component[0].name: must not be empty");
  CHECK(error("[[launch.component]]\nname = '" + std::string(64, 'a') + "'\nexecutable = 'x'\n") ==
        "s.toml:6:8: launch.component[0].name: must be at most 63 characters long, got 64");
  CHECK(error("[[launch.component]]\nname = 'a.b'\nexecutable = 'x'\n") ==
        "s.toml:6:8: launch.component[0].name: must contain only a-z, 0-9, _ and -, got \"a.b\"");
  CHECK(error("[[launch.component]]\nname = 'sim'\nexecutable = ''\n") ==
        "s.toml:7:14: launch.component[0].executable: must not be empty");
  CHECK(error("[[launch.component]]\nname = 'sim'\nexecutable = \"a\\u0000b\"\n") ==
        "s.toml:7:14: launch.component[0].executable: must not contain a NUL character, got \"a\\u0000b\"");
  CHECK(error(entry + "args = ['ok', \"x\\u0000\"]\n") ==
        "s.toml:8:15: launch.component[0].args[1]: must not contain a NUL character, got \"x\\u0000\"");
  CHECK(error(entry + "args = 'one string'\n") ==
        "s.toml:8:8: launch.component[0].args: expected an array, got a string");
  CHECK(error_of([] {
          load_string("robot = 'r'\nlaunch = 3\n[dds]\ndomain_id = 0\nprofiles_file = '" AMC_SOURCE_DIR
                    "/config/dds/profiles.xml'\n",
                    "s.toml", read_system_config);
        }) == "s.toml:2:10: launch: expected a table, got an integer");
}

TEST_CASE("the dds.security table names a profile and a certs folder that exists", "[config][system]") {
  auto load = [](const std::string& text) { return load_string(text, AMC_SOURCE_DIR "/config/s.toml", read_system_config); };
  auto error = [&](const std::string& text) { return error_of([&] { load(text); }); };
  const std::string head = "robot = 'r'\n[dds]\ndomain_id = 0\n";
  CHECK(load(head).dds.security_profile.empty());  // no table: no security
  const SystemConfig c = load(head + "[dds.security]\ncerts_dir = 'dds'\n");
  CHECK(c.dds.security_profile == "amc_secure");
  CHECK(c.dds.certs_dir == std::filesystem::path(AMC_SOURCE_DIR) / "config/dds");  // relative to the file
  CHECK(error(head + "[dds.security]\ncerts_dir = 'no_such_certs'\n") ==
        AMC_SOURCE_DIR "/config/s.toml:5:13: dds.security.certs_dir: no such folder: " AMC_SOURCE_DIR
                       "/config/no_such_certs (deploy/amc certs DIR makes one)");
  CHECK(error(head + "[dds.security]\nprofile = 'amc_secure'\n") ==
        AMC_SOURCE_DIR "/config/s.toml:4:1: dds.security.certs_dir: missing required key");
}
