// config/supervisor.toml: the watchdog's limits and the adaptation's
// resolution. Every key is checked; a bad file is refused with its position.
#pragma once

#include <filesystem>

#include "amc/config/reader.hpp"
#include "amc/supervisor/adaptation.hpp"
#include "amc/supervisor/watchdog.hpp"

namespace amc::supervisor {

struct SupervisorConfig {
  WatchdogSettings watchdog;
  Adaptation::Settings adaptation;
  double status_rate_hz = 2;  // ComponentStatus heartbeat
};

SupervisorConfig read_supervisor_config(config::TableReader& root);
SupervisorConfig load_supervisor_config(const std::filesystem::path& file);

}  // namespace amc::supervisor
