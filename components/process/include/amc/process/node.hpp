// What every AMC process shell does around its component: DDS settings from
// system.toml, and a ComponentStatus heartbeat (health, detail, counters)
// that the supervisor and amc-monitor watch.
#pragma once

#include <chrono>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "amc/common/log.hpp"
#include "amc/common/shutdown.hpp"
#include "amc/config/error.hpp"
#include "amc/config/system_config.hpp"
#include "amc/dds/component_health.hpp"
#include "amc/dds/participant.hpp"
#include "amc/process/command_line.hpp"

namespace amc::process {

dds::Settings dds_settings(const config::SystemConfig& system);
// A tool's (amc-ctl, amc-monitor): with DDS Security, as the identity of its
// --identity option (declare_identity) instead of its own.
void declare_identity(CommandLine& cl);
dds::Settings dds_settings(const config::SystemConfig& system, const CommandLine& cl);

// Runs a component's body and turns what it throws into the exit status
// every AMC process has: a refused configuration or argument
// (config::ConfigError, std::invalid_argument) is logged and exits 2
// (exit_usage), anything else that stops it 1. The body returns the status
// of a normal end.
template <class Body>
int run_component(Body&& body) {
  try {
    return body();
  } catch (const config::ConfigError& e) {
    log::error(e.what());
    return exit_usage;
  } catch (const std::invalid_argument& e) {
    log::error(e.what());
    return exit_usage;
  } catch (const std::exception& e) {
    log::error(e.what());
    return 1;
  }
}

// The robot file a component loads: --robot's value when given, else the
// system file's robot_file. Throws std::invalid_argument when neither names one.
std::filesystem::path robot_file(const config::SystemConfig& system, const std::string& option_value);

// "/amc_<robot>_<kind>", the names amc-launch cleans up (kind: gains, port).
std::string segment_name(const config::SystemConfig& system, std::string_view kind);

// --clock-offset-s S for a process of the planning host (amc-mpc,
// amc-supervisor, amc-estimator): its clock reads S seconds ahead of the
// host's CLOCK_MONOTONIC (amc/common/clock.hpp), as another computer's
// would, for tests that prove nothing assumes the hosts' clocks agree.
void declare_clock_offset(CommandLine& cl);
// Applies it; call right after parse(), before any clock is read.
void apply_clock_offset(const CommandLine& cl);

// make()'s value once it stops throwing Error: for a segment whose other
// side may not have created it yet. Up to `retries` more tries, `interval`
// apart; a default (empty) value when a shutdown is requested meanwhile;
// the last Error when no try succeeded.
template <class Error, class Make>
auto retry(int retries, std::chrono::nanoseconds interval, Make&& make) -> decltype(make()) {
  for (int attempt = 0;; ++attempt) {
    try {
      return make();
    } catch (const Error&) {
      if (attempt >= retries || ShutdownSignal::wait_for(interval)) {
        if (ShutdownSignal::requested()) return {};
        throw;
      }
    }
  }
}

// Publishes ComponentStatus on status/component at most once per period
// (from the shell's main loop, never from an RT thread).
class StatusPublisher {
 public:
  StatusPublisher(dds::Participant& participant, std::string name, double period_s = 0.5);

  void set_health(msg::Health health, std::string_view detail);
  // Up to 32 named values (the IDL bound); a new name beyond that is dropped.
  void set_counter(std::string_view name, double value);
  // What a node says of itself: its health, detail and counters.
  void set(const dds::ComponentHealth& health);
  // Publishes if a period has passed since the last publish (or force). True when it did.
  bool maybe_publish(std::uint64_t now_ns, bool force = false);
  // The last heartbeat, at once: HEALTH_STOPPING, "stopped".
  void publish_stopped(std::uint64_t now_ns);
  msg::Health health() const { return status_.health(); }

 private:
  dds::Writer<msg::ComponentStatus> writer_;
  msg::ComponentStatus status_;
  std::uint64_t period_ns_;
  std::uint64_t last_ns_ = 0;
  bool published_ = false;
};

}  // namespace amc::process
