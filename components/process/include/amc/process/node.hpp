// What every AMC process shell does around its component: DDS settings from
// system.toml, and a ComponentStatus heartbeat (health, detail, counters)
// that the supervisor and amc-monitor watch.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "amc/config/system_config.hpp"
#include "amc/dds/participant.hpp"

namespace amc::process {

dds::Settings dds_settings(const config::SystemConfig& system);

// "/amc_<robot>_<kind>", the names amc-launch cleans up (kind: gains, port).
std::string segment_name(const config::SystemConfig& system, std::string_view kind);

// Publishes ComponentStatus on status/component at most once per period
// (from the shell's main loop, never from an RT thread).
class StatusPublisher {
 public:
  StatusPublisher(dds::Participant& participant, std::string name, double period_s = 0.5);

  void set_health(msg::Health health, std::string_view detail);
  // Up to 32 named values (the IDL bound); a new name beyond that is dropped.
  void set_counter(std::string_view name, double value);
  // Publishes if a period has passed since the last publish (or force). True when it did.
  bool maybe_publish(std::uint64_t now_ns, bool force = false);
  msg::Health health() const { return status_.health(); }

 private:
  dds::Writer<msg::ComponentStatus> writer_;
  msg::ComponentStatus status_;
  std::uint64_t period_ns_;
  std::uint64_t last_ns_ = 0;
  bool published_ = false;
};

}  // namespace amc::process
