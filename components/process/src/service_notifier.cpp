#include "amc/process/service_notifier.hpp"

#include <systemd/sd-daemon.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "amc/common/log.hpp"

namespace amc::process {

ServiceNotifier::ServiceNotifier() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  active_ = socket != nullptr && socket[0] != '\0';
  std::uint64_t usec = 0;
  // > 0 only when WATCHDOG_USEC is set and WATCHDOG_PID, if set, is this process.
  const int r = sd_watchdog_enabled(0, &usec);
  if (r < 0) {
    log::warn("the service manager's watchdog setting is unusable (", std::strerror(-r), "): no watchdog");
  } else if (r > 0 && active_) {
    watchdog_timeout_ns_ = usec * 1000;
  }
}

bool ServiceNotifier::send(const char* message) {
  if (!active_) return false;
  const int r = sd_notify(0, message);
  if (r < 0) {
    // Once: a manager that went away must not flood the log from the main loop.
    static bool warned = false;
    if (!warned) log::warn("sd_notify to $NOTIFY_SOCKET failed: ", std::strerror(-r));
    warned = true;
    return false;
  }
  return true;
}

void ServiceNotifier::ready(std::string_view status) {
  if (ready_) return;
  ready_ = true;
  char message[300];
  std::snprintf(message, sizeof message, "READY=1\nSTATUS=%.*s", static_cast<int>(status.size() > 255 ? 255 : status.size()),
                status.data());
  if (send(message)) log::debug("READY=1 sent to the service manager: ", status);
  std::snprintf(last_status_, sizeof last_status_, "%.*s", static_cast<int>(status.size() > 255 ? 255 : status.size()),
                status.data());
}

void ServiceNotifier::status(std::string_view text) {
  const std::size_t n = text.size() > 255 ? 255 : text.size();
  if (std::strlen(last_status_) == n && std::memcmp(last_status_, text.data(), n) == 0) return;
  std::memcpy(last_status_, text.data(), n);
  last_status_[n] = '\0';
  char message[300];
  std::snprintf(message, sizeof message, "STATUS=%s", last_status_);
  send(message);
}

void ServiceNotifier::watchdog(std::uint64_t now_ns) {
  if (watchdog_timeout_ns_ == 0 || !ready_) return;
  if (watchdogs_sent_ > 0 && now_ns - last_watchdog_ns_ < watchdog_period_ns()) return;
  if (send("WATCHDOG=1")) ++watchdogs_sent_;
  last_watchdog_ns_ = now_ns;
}

void ServiceNotifier::stopping() { send("STOPPING=1"); }

}  // namespace amc::process
