// The system-wide settings every process reads first: which robot, which
// DDS domain and QoS profiles, how much to log. Shipped in config/system.toml.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "amc/common/log.hpp"
#include "amc/config/reader.hpp"

namespace amc::config {

struct DdsConfig {
  int domain_id = 0;  // 0..232, the range whose RTPS ports fit in 16 bits
  std::string topic_prefix = "amc";  // topics are named <topic_prefix>/<topic>
  std::filesystem::path profiles_file;  // Fast DDS XML profiles; absolute, exists when loaded
  std::string participant_profile = "amc_loopback";  // participant profile name in that file

  bool operator==(const DdsConfig&) const = default;
};

struct LogConfig {
  amc::log::Level level = amc::log::Level::info;  // what a process passes to log::set_level()

  bool operator==(const LogConfig&) const = default;
};

struct SystemConfig {
  // Names the shared-memory segments (/amc_<robot>_gains) and is the DDS key
  // of every message: [a-z0-9_]+, at most 63 bytes (the IDL bound).
  std::string robot;
  DdsConfig dds;
  LogConfig log;

  bool operator==(const SystemConfig&) const = default;
};

// The keys of system.toml from an open document; finish() is the caller's
// (load_system_config does it), so the settings can also live inside a larger file.
SystemConfig read_system_config(TableReader& root);

// Load and check a system.toml; throws ConfigError and returns nothing on any problem.
SystemConfig load_system_config(const std::filesystem::path& file);

}  // namespace amc::config
