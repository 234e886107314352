// systemd units from [launch]: the shared settings come from system.toml,
// the rest from deploy/systemd's templates.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "amc/config/system_config.hpp"
#include "amc/launch/units.hpp"

using namespace amc::launch;
namespace fs = std::filesystem;

namespace {

amc::config::SystemConfig system_from(const std::string& launch_toml) {
  const fs::path file = fs::temp_directory_path() / ("amc_units_test_" + std::to_string(::getpid()) + ".toml");
  {
    std::ofstream out(file);
    out << "robot = \"r2\"\n[dds]\ndomain_id = 3\nprofiles_file = \"" AMC_SOURCE_DIR "/config/dds/profiles.xml\"\n"
        << launch_toml;
  }
  amc::config::SystemConfig c = amc::config::load_system_config(file);
  fs::remove(file);
  return c;
}

const UnitFile& unit(const std::vector<UnitFile>& units, const std::string& name) {
  for (const UnitFile& u : units) {
    if (u.name == name) return u;
  }
  FAIL("no unit " << name);
  throw;
}

bool has_line(const UnitFile& u, const std::string& line) {
  return ("\n" + u.text + "\n").find("\n" + line + "\n") != std::string::npos;
}

const UnitSettings settings{AMC_SOURCE_DIR "/deploy/systemd", "/opt/amc/bin", "/etc/amc/%i"};

}  // namespace

TEST_CASE("each component's unit carries its system.toml settings, in start order", "[launch][units]") {
  const auto units = make_units(system_from(R"(
[launch]
stop_timeout_s = 4
[[launch.component]]
name = "sim"
executable = "amc-sim"
args = ["--system", "{system}", "--config", "{config_dir}/sim.toml", "--label", "50% of it", "$HOME"]
type = "notify"
watchdog_s = 2.5
start_timeout_s = 20
[[launch.component]]
name = "rt"
executable = "/usr/lib/amc/amc-rt-loop"
restart = "always"
restart_delay_s = 0.25
start_limit_burst = 3
start_limit_interval_s = 0
cpu_affinity = [1, 3]
)"),
                                 settings);
  REQUIRE(units.size() == 3);
  const UnitFile& sim = unit(units, "amc-sim@.service");
  CHECK(has_line(sim, "Type=notify"));
  CHECK(has_line(sim, "WatchdogSec=2.5s"));
  CHECK(has_line(sim, "TimeoutStartSec=20s"));
  CHECK(has_line(sim, "TimeoutStopSec=4s"));
  CHECK(has_line(sim, "Restart=on-failure"));
  CHECK(has_line(sim, "RestartSec=0.5s"));
  CHECK(has_line(sim, "StartLimitBurst=5"));
  CHECK(has_line(sim, "StartLimitIntervalSec=10s"));
  CHECK(has_line(sim, "CPUAffinity="));
  CHECK(has_line(sim, "After="));  // first in order: after nothing
  // Specifiers and variables of the arguments are escaped, the config dir's %i is not.
  CHECK(has_line(sim, "ExecStart=/opt/amc/bin/amc-sim --system /etc/amc/%i/system.toml --config "
                      "/etc/amc/%i/sim.toml --label \"50%% of it\" $$HOME"));
  // What amc-launch does after a component ended: the robot's stale segments go.
  CHECK(has_line(sim, "ExecStopPost=/opt/amc/bin/amc-shm clean %i"));
  CHECK(has_line(sim, "User=amc"));  // hardening.conf went in
  CHECK(sim.text.find('@' + std::string("HARDENING@")) == std::string::npos);

  const UnitFile& rt = unit(units, "amc-rt-loop@.service");
  CHECK(has_line(rt, "Type=simple"));
  CHECK(has_line(rt, "WatchdogSec=0s"));
  CHECK(has_line(rt, "Restart=always"));
  CHECK(has_line(rt, "RestartSec=0.25s"));
  CHECK(has_line(rt, "StartLimitBurst=3"));
  CHECK(has_line(rt, "StartLimitIntervalSec=0s"));
  CHECK(has_line(rt, "CPUAffinity=1 3"));
  CHECK(has_line(rt, "After=amc-sim@%i.service"));
  CHECK(has_line(rt, "ExecStart=/usr/lib/amc/amc-rt-loop"));
  CHECK(has_line(rt, "CPUSchedulingPolicy=fifo"));

  const UnitFile& target = unit(units, "amc.target");
  CHECK(has_line(target, "Wants=amc-sim@r2.service amc-rt-loop@r2.service"));
}

TEST_CASE("units are refused for a missing template, two components of one executable, a bad config dir",
          "[launch][units]") {
  const std::string one = "[launch]\n[[launch.component]]\nname = \"a\"\nexecutable = \"amc-sim\"\n";
  SECTION("no template for the executable") {
    const auto c = system_from("[launch]\n[[launch.component]]\nname = \"x\"\nexecutable = \"my-driver\"\n");
    CHECK_THROWS_WITH(make_units(c, settings), Catch::Contains("my-driver@.service.in"));
  }
  SECTION("the same executable twice") {
    const auto c = system_from(one + "[[launch.component]]\nname = \"b\"\nexecutable = \"amc-sim\"\n");
    CHECK_THROWS_WITH(make_units(c, settings), Catch::Contains("one unit per executable"));
  }
  SECTION("a config dir with a blank") {
    CHECK_THROWS_WITH(make_units(system_from(one), {settings.templates, "/opt/amc/bin", "/etc/my amc/%i"}),
                      Catch::Contains("no blanks"));
  }
  SECTION("a relative config dir") {
    CHECK_THROWS_WITH(make_units(system_from(one), {settings.templates, "/opt/amc/bin", "etc/amc/%i"}),
                      Catch::Contains("absolute"));
  }
}

TEST_CASE("unit words: escaped and quoted as systemd splits ExecStart=", "[launch][units]") {
  CHECK(unit_word("plain-word_1.toml") == "plain-word_1.toml");
  CHECK(unit_word("") == "\"\"");
  CHECK(unit_word("a b") == "\"a b\"");
  CHECK(unit_word("100%") == "100%%");
  CHECK(unit_word("$X") == "$$X");
  CHECK(unit_word("say \"hi\"") == "\"say \\\"hi\\\"\"");
  CHECK(unit_word("a\\b") == "\"a\\\\b\"");
  CHECK(unit_word(";") == "\";\"");
}

TEST_CASE("the shipped system.toml: a unit for every component, the optional estimator's last and binding to none",
          "[launch][units]") {
  const auto system = amc::config::load_system_config(AMC_SOURCE_DIR "/config/system.toml");
  const auto units = make_units(system, settings);
  REQUIRE(units.size() == system.launch.components.size() + 1);
  for (const char* name : {"amc-sim@.service", "amc-rt-loop@.service", "amc-mpc@.service", "amc-supervisor@.service",
                           "amc-estimator@.service", "amc.target"}) {
    CHECK(unit(units, name).text.size() > 0);
  }
  const UnitFile& estimator = unit(units, "amc-estimator@.service");
  CHECK(has_line(estimator, "Type=notify"));
  CHECK(has_line(estimator, "WatchdogSec=10s"));
  CHECK(has_line(estimator, "After=amc-sim@%i.service amc-rt-loop@%i.service amc-mpc@%i.service "
                            "amc-supervisor@%i.service"));
  CHECK(has_line(estimator, "ExecStart=/opt/amc/bin/amc-estimator --system /etc/amc/%i/system.toml --config "
                            "/etc/amc/%i/estimator.toml --robot /etc/amc/%i/robots/rezero.toml"));
  for (const char* binding : {"Requires=", "BindsTo=", "Wants="}) {
    CHECK(estimator.text.find(std::string("\n") + binding) == std::string::npos);
  }
  // Nothing needs it: no other unit names it but the target.
  for (const UnitFile& u : units) {
    if (u.name != "amc-estimator@.service" && u.name != "amc.target") {
      CHECK(u.text.find("amc-estimator@") == std::string::npos);
    }
  }
  CHECK(unit(units, "amc.target").text.find("amc-estimator@rezero.service") != std::string::npos);
}
