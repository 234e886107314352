#include "amc/config/system_config.hpp"

#include <algorithm>
#include <cstddef>
#include <utility>
#include <system_error>

namespace amc::config {

namespace {

bool is_robot_name(const std::string& name) {
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

bool is_topic_prefix(const std::string& prefix) {
  return std::all_of(prefix.begin(), prefix.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           c == '_' || c == '/';
  });
}

bool is_component_name(const std::string& name) {
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

// execv() ends every string at its first NUL, so a NUL would silently cut it.
bool has_no_nul(const std::string& text) { return text.find('\0') == std::string::npos; }

// Durations stay finite and below an hour (a day for the rate-limit window):
// larger values are typos, and infinity would overflow the clock arithmetic.
constexpr double max_delay_s = 3600;
constexpr double max_interval_s = 86400;

RestartPolicy parse_restart(const std::string& text) {
  if (text == "no") return RestartPolicy::no;
  if (text == "always") return RestartPolicy::always;
  return RestartPolicy::on_failure;  // one_of() admitted only these three
}

LaunchComponentConfig read_launch_component(TableReader& entry) {
  LaunchComponentConfig c;
  c.name = entry.required<std::string>("name", non_empty(), max_length(63),
                                       satisfies(is_component_name, "must contain only a-z, 0-9, _ and -"));
  c.executable = entry.required<std::string>(
      "executable", non_empty(), satisfies(has_no_nul, "must not contain a NUL character"));
  c.args = entry.optional_array<std::string>("args", {}, Length::any(),
                                             satisfies(has_no_nul, "must not contain a NUL character"));
  c.restart = parse_restart(
      entry.optional<std::string>("restart", "on-failure", one_of({"no", "on-failure", "always"})));
  c.restart_delay_s = entry.optional<double>("restart_delay_s", 0.5, in_range(0.0, max_delay_s));
  c.start_limit_burst = entry.optional<int>("start_limit_burst", 5, at_least(1));
  c.start_limit_interval_s =
      entry.optional<double>("start_limit_interval_s", 10.0, in_range(0.0, max_interval_s));
  c.start_delay_s = entry.optional<double>("start_delay_s", 0.0, in_range(0.0, max_delay_s));
  c.type = entry.optional<std::string>("type", "simple", one_of({"simple", "notify"})) == "notify"
               ? ServiceType::notify
               : ServiceType::simple;
  c.start_timeout_s = entry.optional<double>("start_timeout_s", 10.0,
                                             in_range(0.0, max_delay_s, Bound::exclusive, Bound::inclusive));
  // systemd counts WatchdogSec= in microseconds; below a millisecond is a typo.
  c.watchdog_s = entry.optional<double>("watchdog_s", 0.0, in_range(0.0, max_delay_s));
  if (c.watchdog_s > 0 && c.watchdog_s < 0.001) entry.fail("watchdog_s", "must be 0 (no watchdog) or at least 0.001 s");
  c.cpu_affinity = entry.optional_array<int>("cpu_affinity", {}, Length::any(), in_range(0, 1023));
  return c;
}

LaunchConfig read_launch(TableReader& launch) {
  LaunchConfig config;
  config.stop_timeout_s = launch.optional<double>(
      "stop_timeout_s", 2.0, in_range(0.0, max_delay_s, Bound::exclusive, Bound::inclusive));
  std::vector<TableReader> entries = launch.optional_tables("component");
  for (std::size_t i = 0; i < entries.size(); ++i) {
    LaunchComponentConfig c = read_launch_component(entries[i]);
    for (std::size_t j = 0; j < i; ++j) {
      if (config.components[j].name == c.name) {
        entries[i].fail("name", "duplicate component name, already used by " + entries[j].key_path());
      }
    }
    config.components.push_back(std::move(c));
  }
  return config;
}

}  // namespace

std::string_view to_string(GainsTransport transport) {
  return transport == GainsTransport::dds ? "dds" : "shm";
}

std::string_view to_string(RestartPolicy policy) {
  switch (policy) {
    case RestartPolicy::no: return "no";
    case RestartPolicy::on_failure: return "on-failure";
    case RestartPolicy::always: return "always";
  }
  return "no";
}

SystemConfig read_system_config(TableReader& root) {
  SystemConfig config;
  // non_empty() first: the character check passes an empty string.
  config.robot = root.required<std::string>(
      "robot", non_empty(), max_length(63),
      satisfies(is_robot_name, "must contain only a-z, 0-9 and _"));
  if (const auto file = root.maybe<std::string>("robot_file", non_empty())) {
    config.robot_file = root.resolve(*file);
    if (!std::filesystem::is_regular_file(config.robot_file)) root.fail("robot_file", "no such file: " + config.robot_file.string());
  }

  TableReader dds = root.table("dds");
  // Fast DDS derives UDP ports from the domain id; above 232 they pass 65535.
  config.dds.domain_id = dds.required<int>("domain_id", in_range(0, 232));
  config.dds.topic_prefix = dds.optional<std::string>(
      "topic_prefix", "amc", non_empty(),
      satisfies(is_topic_prefix, "must contain only A-Z, a-z, 0-9, _ and /"));
  config.dds.profiles_file =
      dds.resolve(dds.optional<std::string>("profiles_file", "dds/profiles.xml", non_empty()));
  // Checked here so a wrong path is refused at its line, not later by Fast DDS's XML loader.
  std::error_code ec;
  const auto status = std::filesystem::status(config.dds.profiles_file, ec);
  if (!std::filesystem::exists(status)) {
    dds.fail("profiles_file", "no such file: " + config.dds.profiles_file.string());
  }
  if (!std::filesystem::is_regular_file(status)) {
    dds.fail("profiles_file", "not a regular file: " + config.dds.profiles_file.string());
  }
  config.dds.participant_profile =
      dds.optional<std::string>("participant_profile", "amc_loopback", non_empty());
  if (std::optional<TableReader> security = dds.optional_table("security")) {
    config.dds.security_profile = security->optional<std::string>("profile", "amc_secure", non_empty());
    config.dds.certs_dir = security->resolve(security->required<std::string>("certs_dir", non_empty()));
    if (!std::filesystem::is_directory(config.dds.certs_dir, ec)) {
      security->fail("certs_dir", "no such folder: " + config.dds.certs_dir.string() +
                                      " (deploy/amc certs DIR makes one)");
    }
  }

  if (std::optional<TableReader> gains = root.optional_table("gains")) {
    config.gains.transport = gains->optional<std::string>("transport", "shm", one_of({"shm", "dds"})) == "dds"
                                 ? GainsTransport::dds
                                 : GainsTransport::shm;
    config.gains.send_s = gains->optional<double>("send_s", 0.16, in_range(0.0, 60.0, Bound::exclusive, Bound::inclusive));
  }

  if (std::optional<TableReader> log_table = root.optional_table("log")) {
    const std::string level =
        log_table->optional<std::string>("level", "info", one_of({"debug", "info", "warn", "error"}));
    config.log.level = *amc::log::parse_level(level);  // one_of() admitted only names it knows
  }

  if (std::optional<TableReader> launch = root.optional_table("launch")) {
    config.launch = read_launch(*launch);
  }
  return config;
}

SystemConfig load_system_config(const std::filesystem::path& file) {
  return load_file(file, read_system_config);
}

}  // namespace amc::config
