// The component's end of sd_notify against amc-launch's end: READY=1 once,
// WATCHDOG=1 at half the manager's interval, nothing without NOTIFY_SOCKET,
// and the sender's pid on every message.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "amc/launch/notify_socket.hpp"
#include "amc/process/service_notifier.hpp"

using amc::launch::NotifySocket;
using amc::process::ServiceNotifier;

namespace {

// Sets the variables for the scope; restores the unset state after.
struct Environment {
  Environment(const std::string& socket, const char* watchdog_usec, const char* watchdog_pid = nullptr) {
    ::setenv("NOTIFY_SOCKET", socket.c_str(), 1);
    if (watchdog_usec) ::setenv("WATCHDOG_USEC", watchdog_usec, 1);
    if (watchdog_pid) ::setenv("WATCHDOG_PID", watchdog_pid, 1);
  }
  ~Environment() {
    ::unsetenv("NOTIFY_SOCKET");
    ::unsetenv("WATCHDOG_USEC");
    ::unsetenv("WATCHDOG_PID");
  }
};

std::vector<std::string> received(NotifySocket& socket) {
  std::vector<std::string> texts;
  NotifySocket::Message m;
  while (socket.receive(m)) {
    CHECK(m.pid == ::getpid());
    texts.push_back(m.text);
  }
  return texts;
}

constexpr std::uint64_t ms = 1'000'000;

}  // namespace

TEST_CASE("READY=1 once with its status, then WATCHDOG=1 every half interval while called", "[process][notify]") {
  NotifySocket socket;
  Environment env(socket.address(), "1000000");
  ServiceNotifier n;
  REQUIRE(n.active());
  REQUIRE(n.watchdog_timeout_ns() == 1000 * ms);
  CHECK(n.watchdog_period_ns() == 500 * ms);

  n.watchdog(0);  // before READY=1: the start timeout applies, not the watchdog
  CHECK(received(socket).empty());
  n.ready("solving");
  n.ready("again");  // only the first
  CHECK(received(socket) == std::vector<std::string>{"READY=1\nSTATUS=solving"});

  const std::uint64_t t0 = 1000 * ms;
  n.watchdog(t0);             // the first at once
  n.watchdog(t0 + 100 * ms);  // too soon
  n.watchdog(t0 + 499 * ms);
  n.watchdog(t0 + 500 * ms);
  n.watchdog(t0 + 900 * ms);
  n.watchdog(t0 + 1000 * ms);
  CHECK(received(socket) == std::vector<std::string>{"WATCHDOG=1", "WATCHDOG=1", "WATCHDOG=1"});
  CHECK(n.watchdogs_sent() == 3);

  n.status("degraded");
  n.status("degraded");  // unchanged: not sent again
  n.stopping();
  CHECK(received(socket) == std::vector<std::string>{"STATUS=degraded", "STOPPING=1"});
}

TEST_CASE("without WATCHDOG_USEC, or with another process's WATCHDOG_PID, no watchdog", "[process][notify]") {
  NotifySocket socket;
  SECTION("no WATCHDOG_USEC") {
    Environment env(socket.address(), nullptr);
    ServiceNotifier n;
    CHECK(n.active());
    CHECK(n.watchdog_timeout_ns() == 0);
    n.ready("up");
    n.watchdog(0);
    n.watchdog(10'000 * ms);
  }
  SECTION("WATCHDOG_PID of the parent") {
    Environment env(socket.address(), "1000000", std::to_string(::getppid()).c_str());
    ServiceNotifier n;
    CHECK(n.watchdog_timeout_ns() == 0);
    n.ready("up");
    n.watchdog(0);
  }
  CHECK(received(socket) == std::vector<std::string>{"READY=1\nSTATUS=up"});
}

TEST_CASE("without NOTIFY_SOCKET the notifier is silent and harmless", "[process][notify]") {
  ::unsetenv("NOTIFY_SOCKET");
  ServiceNotifier n;
  CHECK_FALSE(n.active());
  n.ready("up");
  n.watchdog(0);
  n.stopping();
  CHECK(n.is_ready());
  CHECK(n.watchdogs_sent() == 0);
}
