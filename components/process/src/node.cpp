#include "amc/process/node.hpp"

#include <unistd.h>

#include "amc/common/clock.hpp"

#include <cmath>

namespace amc::process {

dds::Settings dds_settings(const config::SystemConfig& system) {
  dds::Settings s;
  s.domain_id = system.dds.domain_id;
  s.robot = system.robot;
  s.topic_prefix = system.dds.topic_prefix;
  s.profiles_file = system.dds.profiles_file;
  s.participant_profile = system.dds.participant_profile;
  s.security.profile = system.dds.security_profile;
  s.security.certs_dir = system.dds.certs_dir;
  return s;
}

void declare_identity(CommandLine& cl) {
  cl.option("--identity", "NAME",
            "with DDS Security ([dds.security] in the system file): act as this identity (its certificate and "
            "permissions in certs_dir) instead of this tool's own",
            "");
}

dds::Settings dds_settings(const config::SystemConfig& system, const CommandLine& cl) {
  dds::Settings s = dds_settings(system);
  s.security.identity = cl.get("--identity");
  return s;
}

std::filesystem::path robot_file(const config::SystemConfig& system, const std::string& option_value) {
  if (!option_value.empty()) return option_value;
  if (!system.robot_file.empty()) return system.robot_file;
  throw std::invalid_argument("no robot file: give --robot FILE or robot_file in the system file");
}

std::string segment_name(const config::SystemConfig& system, std::string_view kind) {
  return "/amc_" + system.robot + "_" + std::string(kind);
}

void declare_clock_offset(CommandLine& cl) {
  cl.option("--clock-offset-s", "S",
            "tests: this process's clock reads S seconds ahead of the host's, as another computer's would", "0")
      .numeric(0, 1e6);  // ahead only: a clock behind by more than the uptime would wrap
}

void apply_clock_offset(const CommandLine& cl) {
  amc::set_clock_offset_ns(std::llround(cl.number("--clock-offset-s") * 1e9));
}

StatusPublisher::StatusPublisher(dds::Participant& participant, std::string name, double period_s)
    : writer_(participant.writer(dds::topics::component_status)),
      period_ns_(static_cast<std::uint64_t>(std::llround(period_s * 1e9))) {
  status_.name(name);
  status_.pid(static_cast<std::uint32_t>(::getpid()));
  status_.health(msg::HEALTH_STARTING);
}

void StatusPublisher::set_health(msg::Health health, std::string_view detail) {
  status_.health(health);
  status_.detail(std::string(detail.substr(0, 255)));
}

void StatusPublisher::set_counter(std::string_view name, double value) {
  for (msg::Counter& c : status_.counters()) {
    if (std::string_view(c.name().c_str()) == name) {
      c.value(value);
      return;
    }
  }
  if (status_.counters().size() >= 32) return;
  msg::Counter c;
  c.name(std::string(name.substr(0, 63)));
  c.value(value);
  status_.counters().push_back(c);
}

void StatusPublisher::set(const dds::ComponentHealth& health) {
  set_health(health.health, health.detail);
  for (const dds::ComponentHealth::Counter& c : health.counters) set_counter(c.name, c.value);
}

void StatusPublisher::publish_stopped(std::uint64_t now_ns) {
  set_health(msg::HEALTH_STOPPING, "stopped");
  maybe_publish(now_ns, true);
}

bool StatusPublisher::maybe_publish(std::uint64_t now_ns, bool force) {
  if (!force && published_ && now_ns - last_ns_ < period_ns_) return false;
  status_.heartbeat(status_.heartbeat() + 1);
  status_.stamp_ns(now_ns);
  writer_.write(status_);
  last_ns_ = now_ns;
  published_ = true;
  return true;
}

}  // namespace amc::process
