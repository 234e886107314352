// From the [launch] table of system.toml to the processes amc-launch runs.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "amc/config/system_config.hpp"
#include "amc/launch/launcher.hpp"

namespace amc::launch {

// The configuration without the components named (amc-launch --without
// NAME: an optional component, e.g. the estimator, left out of one run);
// the others keep their order. Throws std::invalid_argument for a name that
// is none of the configuration's components, naming those.
config::LaunchConfig without_components(config::LaunchConfig config, const std::vector<std::string>& names);

// Converts the durations and resolves each executable: an absolute path is
// taken as it is, a relative one ("amc-sim", "../libexec/x") is relative to
// bin_dir. bin_dir is the directory of the binaries (--bin-dir, else
// amc-launch's own directory), not the config file's: one system.toml then
// serves a build tree and an installation alike.
//
// In the arguments, "{system}" becomes the absolute path of the system
// configuration being launched (system_file) and "{config_dir}" its
// directory, so every component reads the same file the launcher read and
// finds the files beside it, wherever it is started from.
LaunchPlan make_plan(const config::LaunchConfig& config, const std::filesystem::path& bin_dir,
                     const std::filesystem::path& system_file = {});

// What keeps the plan from starting, one line per problem
// ("sim: /opt/amc/bin/amc-sim: no such file"); empty when every executable
// is a regular file this user may execute.
std::vector<std::string> check_executables(const LaunchPlan& plan);

// What --dry-run prints: a line naming the configuration, the robot and the
// bin dir, then per component in start order its command line, restart
// policy, start limit, when the next one starts, its watchdog and CPUs;
// last the stop.
std::string plan_text(const std::string& config_file, const std::string& robot, const std::filesystem::path& bin_dir,
                      const LaunchPlan& plan);

// Every `what` in s replaced by `with` (for {system}, {config_dir}, @Key@).
void replace_all(std::string& s, std::string_view what, std::string_view with);

// The directory holding the running executable (/proc/self/exe).
std::filesystem::path own_directory();

}  // namespace amc::launch
