#include "amc/monitor/command_support.hpp"

#include <cstdio>
#include <exception>

#include "amc/common/log.hpp"
#include "amc/process/node.hpp"
#include "amc/process/realtime.hpp"

namespace amc::monitor {

void add_system_option(process::CommandLine& cl) {
  cl.option("--system", "FILE", "system configuration (robot, DDS domain, topic prefix, QoS profiles)",
            "config/system.toml");
  process::declare_identity(cl);
}

std::optional<config::SystemConfig> load_system(const process::CommandLine& cl) {
  try {
    config::SystemConfig system = config::load_system_config(cl.get("--system"));
    log::set_level(system.log.level);
    return system;
  } catch (const std::exception& e) {
    log::error(e.what());
    return std::nullopt;
  }
}

const TopicEntry* topic_or_complain(std::string_view name, const config::SystemConfig& system) {
  const TopicEntry* t = find_topic(name, system.dds.topic_prefix);
  if (t == nullptr) {
    std::fprintf(stderr, "amc-monitor: unknown topic '%.*s'; the AMC topics (below the prefix '%s/'): %s\n",
                 static_cast<int>(name.size()), name.data(), system.dds.topic_prefix.c_str(),
                 known_topic_names().c_str());
  }
  return t;
}

std::uint64_t end_after(double duration_s) {
  return duration_s > 0 ? process::now_ns() + static_cast<std::uint64_t>(duration_s * 1e9) : 0;
}

bool past(std::uint64_t end_ns) { return end_ns != 0 && process::now_ns() >= end_ns; }

}  // namespace amc::monitor
