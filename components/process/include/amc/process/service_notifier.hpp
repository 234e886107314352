// The systemd service protocol (sd_notify) from a component's main loop:
// READY=1 once the component can do its job, WATCHDOG=1 while it is healthy,
// STOPPING=1 on the way out. Under systemd (Type=notify, WatchdogSec=) and
// under amc-launch alike: both hand the process NOTIFY_SOCKET, and
// WATCHDOG_USEC when a watchdog is configured. Without NOTIFY_SOCKET every
// call does nothing, so a component started by hand behaves as before.
//
// Only from the shell's main loop, never from an RT thread: sd_notify is a
// system call on a socket.
#pragma once

#include <cstdint>
#include <string_view>

namespace amc::process {

class ServiceNotifier {
 public:
  // Reads NOTIFY_SOCKET and WATCHDOG_USEC (and WATCHDOG_PID, which must be
  // this process when set) once.
  ServiceNotifier();

  // True when a service manager listens (NOTIFY_SOCKET is set).
  bool active() const { return active_; }
  // The interval the manager expects a WATCHDOG=1 within; 0 when no watchdog.
  std::uint64_t watchdog_timeout_ns() const { return watchdog_timeout_ns_; }
  // How often watchdog() sends: half the timeout, as sd_watchdog_enabled(3) advises.
  std::uint64_t watchdog_period_ns() const { return watchdog_timeout_ns_ / 2; }

  // READY=1 with a STATUS= line; only the first call sends.
  void ready(std::string_view status);
  bool is_ready() const { return ready_; }
  // STATUS=... (shown by systemctl status); sent only when it changed.
  void status(std::string_view text);
  // Call on every pass of the main loop while the component is healthy: sends
  // WATCHDOG=1 when a period has passed since the last one. A loop that stalls,
  // or a caller that judges itself unhealthy and stops calling, lets the
  // manager's watchdog expire. Not before ready(): the start has its own timeout.
  void watchdog(std::uint64_t now_ns);
  // STOPPING=1.
  void stopping();

  // WATCHDOG=1 messages sent so far.
  std::uint64_t watchdogs_sent() const { return watchdogs_sent_; }

 private:
  bool send(const char* message);

  bool active_ = false;
  bool ready_ = false;
  std::uint64_t watchdog_timeout_ns_ = 0;
  std::uint64_t last_watchdog_ns_ = 0;
  std::uint64_t watchdogs_sent_ = 0;
  char last_status_[256] = {};
};

}  // namespace amc::process
