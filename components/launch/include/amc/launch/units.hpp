// systemd units from the same [launch] table amc-launch runs: the settings
// both have (Type=, TimeoutStartSec=, WatchdogSec=, Restart=, RestartSec=,
// StartLimitBurst=, StartLimitIntervalSec=, TimeoutStopSec=, CPUAffinity=,
// ExecStart= and the start order as After=; ExecStopPost= runs amc-shm clean,
// the cleanup amc-launch does itself) come from system.toml; what only
// systemd has (binding, scheduling, the sandbox, the user) from the
// hand-written templates in deploy/systemd/.
//
// Each component becomes the instanced unit "<executable>@.service" (from
// the template "<executable>@.service.in"), instanced by robot name, plus
// "amc.target" that wants the robot's instances. In a template, @SERVICE@
// and @HARDENING@ stand for service.conf and hardening.conf, then @Type@,
// @ExecStart@, ... for the component's values, @After@ for the units started
// before it, @ConfigDir@ for config_dir and, in amc.target.in, @Wants@.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "amc/config/system_config.hpp"

namespace amc::launch {

struct UnitSettings {
  std::filesystem::path templates;  // deploy/systemd
  std::filesystem::path bin_dir;    // where ExecStart= finds relative executables (absolute)
  // The configuration directory as the units name it, "%i" for the robot:
  // "/etc/amc/%i". {config_dir} in the arguments becomes it, {system} its
  // system.toml. No whitespace, quotes, '$', '\' or '%' other than "%i".
  std::string config_dir;
};

struct UnitFile {
  std::string name;  // "amc-mpc@.service", "amc.target"
  std::string text;
};

// Throws std::runtime_error naming the template or the component at fault
// (a missing template, a placeholder left unfilled, an unusable config_dir).
std::vector<UnitFile> make_units(const config::SystemConfig& system, const UnitSettings& settings);

// Writes the unit into dir (created if missing) and returns its path;
// throws std::runtime_error "FILE: cannot write: why".
std::filesystem::path write_unit_file(const UnitFile& unit, const std::filesystem::path& dir);

// One ExecStart= word: '%' and '$' doubled, quoted when it holds blanks or quotes.
std::string unit_word(const std::string& word);

}  // namespace amc::launch
