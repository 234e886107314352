#include "amc/config/system_config.hpp"

#include <algorithm>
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

}  // namespace

SystemConfig read_system_config(TableReader& root) {
  SystemConfig config;
  // non_empty() first: the character check passes an empty string.
  config.robot = root.required<std::string>(
      "robot", non_empty(), max_length(63),
      satisfies(is_robot_name, "must contain only a-z, 0-9 and _"));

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

  if (std::optional<TableReader> log_table = root.optional_table("log")) {
    const std::string level =
        log_table->optional<std::string>("level", "info", one_of({"debug", "info", "warn", "error"}));
    config.log.level = *amc::log::parse_level(level);  // one_of() admitted only names it knows
  }
  return config;
}

SystemConfig load_system_config(const std::filesystem::path& file) {
  return load_file(file, read_system_config);
}

}  // namespace amc::config
