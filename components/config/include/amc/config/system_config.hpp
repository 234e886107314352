// The system-wide settings every process reads first: which robot, which
// DDS domain and QoS profiles, how much to log. Shipped in config/system.toml.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "amc/common/log.hpp"
#include "amc/config/reader.hpp"

namespace amc::config {

struct DdsConfig {
  int domain_id = 0;  // 0..232, the range whose RTPS ports fit in 16 bits
  std::string topic_prefix = "amc";  // topics are named <topic_prefix>/<topic>
  std::filesystem::path profiles_file;  // Fast DDS XML profiles; absolute, exists when loaded
  std::string participant_profile = "amc_loopback";  // participant profile name in that file
  // [dds.security]: DDS Security on when security_profile is not empty. That
  // profile's properties (the plugins) are added to the participant profile's;
  // certs_dir (absolute, a folder when loaded) holds the CAs, the governance and
  // every identity's certificate, key and permissions (deploy/amc certs).
  std::string security_profile;
  std::filesystem::path certs_dir;

  bool operator==(const DdsConfig&) const = default;
};

// How the MPC's gain schedules reach the RT loop ([gains]).
enum class GainsTransport {
  shm,  // one host: the MPC writes the shared-memory segment the RT loop reads
  dds,  // two hosts: the MPC publishes mpc/gain_schedule; the RT loop's receiver writes its local segment
};
std::string_view to_string(GainsTransport transport);

struct GainsConfig {
  GainsTransport transport = GainsTransport::shm;
  // dds: the first send_s seconds of each schedule are sent (whole steps,
  // at least two). The RT loop uses a schedule only until it is
  // max_schedule_age_s old (rt_loop.toml), so more steps cross the link for
  // nothing; the receiver says so when the steps end before that age.
  double send_s = 0.16;

  bool operator==(const GainsConfig&) const = default;
};

struct LogConfig {
  amc::log::Level level = amc::log::Level::info;  // what a process passes to log::set_level()

  bool operator==(const LogConfig&) const = default;
};

// What amc-launch does when a component's process ends: systemd's Restart=.
// A failure is a non-zero exit status or death by a signal other than
// SIGHUP, SIGINT, SIGTERM and SIGPIPE (systemd's clean signals).
enum class RestartPolicy { no, on_failure, always };
// "no", "on-failure", "always": as system.toml and systemd's Restart= spell it.
std::string_view to_string(RestartPolicy policy);

// When a started component counts as up, systemd's Type=: "simple" once it
// has run start_delay_s, "notify" once it sent READY=1 (sd_notify).
enum class ServiceType { simple, notify };

// One [[launch.component]] entry: a process amc-launch starts, in file order.
struct LaunchComponentConfig {
  std::string name;  // [a-z0-9_-]+, at most 63 bytes, unique; the output prefix "[name] "
  // As written. A relative path is resolved by amc-launch against its bin
  // dir (--bin-dir, else the directory amc-launch itself lives in), because
  // the binaries are a property of the build or install, not of where this
  // file lies.
  std::filesystem::path executable;
  std::vector<std::string> args;  // argv[1..], passed unchanged (no shell)
  RestartPolicy restart = RestartPolicy::on_failure;
  double restart_delay_s = 0.5;  // after the process ended, before it starts again
  // More than start_limit_burst starts within start_limit_interval_s: amc-launch
  // gives up on the component (systemd's StartLimitBurst/StartLimitIntervalSec);
  // an interval of 0 disables the limit.
  int start_limit_burst = 5;
  double start_limit_interval_s = 10;
  // The next component starts this long after this one started (and only if it
  // is then still running or has ended for good).
  double start_delay_s = 0;
  // systemd's Type=, TimeoutStartSec= (notify: no READY=1 within it is a
  // failed start), WatchdogSec= (0: none; else a WATCHDOG=1 is due within it,
  // or the process gets SIGABRT, then SIGKILL, and counts as failed) and
  // CPUAffinity= (empty: every CPU). The same keys fill the systemd units
  // (amc-launch --units), so the two ways to run AMC share one setting each.
  ServiceType type = ServiceType::simple;
  double start_timeout_s = 10;
  double watchdog_s = 0;
  std::vector<int> cpu_affinity;

  bool operator==(const LaunchComponentConfig&) const = default;
};

// The optional [launch] table: amc-launch's process list.
struct LaunchConfig {
  double stop_timeout_s = 2;  // per component: SIGTERM, then SIGKILL after this long
  std::vector<LaunchComponentConfig> components;

  bool operator==(const LaunchConfig&) const = default;
};

struct SystemConfig {
  // Names the shared-memory segments (/amc_<robot>_gains) and is the DDS key
  // of every message: [a-z0-9_]+, at most 63 bytes (the IDL bound).
  std::string robot;
  // The robot file (config/robots/*.toml: which robot, its parameters) the
  // components load unless told another with --robot; empty: none named.
  std::filesystem::path robot_file;
  DdsConfig dds;
  GainsConfig gains;
  LogConfig log;
  LaunchConfig launch;

  bool operator==(const SystemConfig&) const = default;
};

// The keys of system.toml from an open document; finish() is the caller's
// (load_system_config does it), so the settings can also live inside a larger file.
SystemConfig read_system_config(TableReader& root);

// Load and check a system.toml; throws ConfigError and returns nothing on any problem.
SystemConfig load_system_config(const std::filesystem::path& file);

}  // namespace amc::config
