// amc-launch: starts the components of config/system.toml's [launch] table,
// relays their output as "[name] line", restarts the ones that fail and, on
// SIGINT, SIGTERM or SIGHUP, stops them in reverse order (launcher.hpp,
// supervision.hpp); or writes the same plan as systemd units (units.hpp).
// This file reads the command line and the configuration and picks one.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "amc/common/log.hpp"
#include "amc/config/system_config.hpp"
#include "amc/launch/plan.hpp"
#include "amc/launch/supervision.hpp"
#include "amc/launch/units.hpp"
#include "amc/process/command_line.hpp"

namespace {

using namespace amc;
using namespace amc::launch;
namespace fs = std::filesystem;
using process::exit_usage;  // bad arguments, a refused configuration, nothing that can start

void declare(process::CommandLine& cl) {
  cl.option("--config", "FILE", "the system configuration", "config/system.toml")
      .option("--bin-dir", "DIR", "where relative executables are found (default: the directory of amc-launch)", "")
      .flag("--dry-run", "print what would start, in order, and exit")
      .option_repeated("--without", "NAME",
                       "leave component NAME out (repeatable), e.g. the optional estimator; for --units too")
      .option("--units", "DIR", "write FILE's components as <executable>@.service and amc.target into DIR, and exit", "")
      .option("--unit-templates", "DIR", "the unit templates for --units (deploy/systemd)", "")
      .option("--unit-config-dir", "PATH", "{config_dir} in the units, e.g. /etc/amc/%i (%i: the robot's instance)", "")
      .epilog("exit status: 0 after a requested stop or when every component ended cleanly;\n"
              "             1 when it gave up on a component (start limit) or one with restart = \"no\" failed;\n"
              "             2 for bad arguments, a refused configuration or an executable that is missing.");
}

int write_units(const config::SystemConfig& config, const fs::path& bin_dir, const process::CommandLine& cl) {
  if (config.launch.components.empty()) {
    log::error("no [[launch.component]] entries: no units to write");
    return exit_usage;
  }
  std::vector<UnitFile> units;
  try {
    units = make_units(config, {cl.get("--unit-templates"), bin_dir, cl.get("--unit-config-dir")});
  } catch (const std::exception& e) {
    log::error(e.what());
    return exit_usage;
  }
  try {
    for (const UnitFile& u : units) std::printf("%s\n", write_unit_file(u, cl.get("--units")).c_str());
  } catch (const std::exception& e) {
    log::error(e.what());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  ensure_standard_fds();
  log::set_component("amc-launch");
  process::CommandLine cl(
      "amc-launch",
      "Starts the components listed in FILE's [[launch.component]] entries in order, prefixes their output lines\n"
      "with [name], restarts those that fail (restart, restart_delay_s, start_limit_burst, start_limit_interval_s)\n"
      "and on SIGINT, SIGTERM or SIGHUP stops them in reverse order: SIGTERM, then SIGKILL after stop_timeout_s.\n"
      "A second signal kills at once. Then it removes the robot's shared-memory segments whose writers are gone.\n"
      "Like systemd it hands each child NOTIFY_SOCKET (and WATCHDOG_USEC with watchdog_s): a type = \"notify\"\n"
      "component is up at its READY=1, and one whose WATCHDOG=1 is late is aborted (SIGABRT, SIGKILL after\n"
      "stop_timeout_s) and restarted by its policy. With --units it writes the plan as systemd units instead.");
  declare(cl);
  cl.parse(argc, argv);
  const bool units = cl.given("--units") || cl.given("--unit-templates") || cl.given("--unit-config-dir");
  if (units && (cl.get("--units").empty() || cl.get("--unit-templates").empty() || cl.get("--unit-config-dir").empty())) {
    cl.fail("--units, --unit-templates and --unit-config-dir go together");
  }
  const std::string& config_file = cl.get("--config");
  const fs::path bin_dir =
      fs::absolute(cl.get("--bin-dir").empty() ? own_directory() : fs::path(cl.get("--bin-dir"))).lexically_normal();

  config::SystemConfig config;
  try {
    config = config::load_system_config(config_file);
  } catch (const config::ConfigError& e) {
    log::error(e.what());
    return exit_usage;
  }
  log::set_level(config.log.level);
  try {
    config.launch = without_components(std::move(config.launch), cl.values("--without"));
  } catch (const std::invalid_argument& e) {
    log::error(config_file, ": ", e.what());
    return exit_usage;
  }
  for (const std::string& name : cl.values("--without")) log::info("leaving out ", name, " (--without)");
  if (units) return write_units(config, bin_dir, cl);
  const LaunchPlan plan = make_plan(config.launch, bin_dir, config_file);
  if (plan.components.empty()) {
    log::error(config_file, ": no [[launch.component]] entries: nothing to launch");
    return exit_usage;
  }
  const std::vector<std::string> problems = check_executables(plan);
  const bool dry_run = cl.given("--dry-run");
  if (dry_run) std::fputs(plan_text(config_file, config.robot, bin_dir, plan).c_str(), stdout);
  for (const std::string& p : problems) log::error(p, " (executables resolve against ", bin_dir.string(), ")");
  if (!problems.empty()) return exit_usage;
  if (dry_run) return 0;
  try {
    return supervise(plan, config.robot);
  } catch (const std::exception& e) {  // its signals or notify socket could not be set up
    log::error(e.what());
    return exit_usage;
  }
}
