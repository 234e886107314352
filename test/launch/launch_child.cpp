// A component for amc-launch's tests. Options, applied in this order:
//   --fail-first FILE  if FILE does not exist: create it, print "failing on purpose", exit 3
//   --say TEXT         print TEXT as a line on stdout (repeatable)
//   --err TEXT         print TEXT as a line on stderr (repeatable)
//   --partial TEXT     after the ready line, print TEXT on stdout without a newline
//   --ignore-term      ignore SIGTERM (only SIGKILL ends it then)
//   --gains NAME       create a gain-schedule segment NAME and keep it; dying by a
//                      signal leaves it behind with this (then dead) process as writer
//   --exit-after S     exit after S seconds (default: run until a signal ends it)
//   --exit-code N      the exit status then (default 0)
//   --ready-after S    send READY=1 (sd_notify) S seconds after the start
//   --watchdog-for S   send WATCHDOG=1 (as the watchdog asks) for S seconds after READY=1, then hang silently
// Prints "ready pid=<pid>" on stdout once set up.
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

#include "amc/process/realtime.hpp"
#include "amc/process/service_notifier.hpp"
#include "amc/shm/gain_schedule.hpp"

int main(int argc, char** argv) {
  double exit_after = -1, ready_after = -1, watchdog_for = -1;
  int exit_code = 0;
  std::string partial;
  std::unique_ptr<amc::shm::GainScheduleWriter> gains;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const char* value = i + 1 < argc ? argv[i + 1] : "";
    if (arg == "--fail-first") {
      ++i;
      const int fd = ::open(value, O_WRONLY | O_CREAT | O_EXCL, 0600);
      if (fd >= 0) {
        ::close(fd);
        std::printf("failing on purpose\n");
        return 3;
      }
    } else if (arg == "--say") {
      ++i;
      std::printf("%s\n", value);
    } else if (arg == "--err") {
      ++i;
      std::fprintf(stderr, "%s\n", value);
    } else if (arg == "--partial") {
      ++i;
      partial = value;
    } else if (arg == "--ignore-term") {
      ::signal(SIGTERM, SIG_IGN);
    } else if (arg == "--gains") {
      ++i;
      gains = std::make_unique<amc::shm::GainScheduleWriter>(value, amc::shm::GainScheduleGeometry{2, 1, 4},
                                                            amc::shm::Permissions{}, false);
    } else if (arg == "--exit-after") {
      exit_after = std::atof(argv[++i]);
    } else if (arg == "--ready-after") {
      ready_after = std::atof(argv[++i]);
    } else if (arg == "--watchdog-for") {
      watchdog_for = std::atof(argv[++i]);
    } else if (arg == "--exit-code") {
      exit_code = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "test_launch_child: unknown argument %s\n", arg.c_str());
      return 2;
    }
  }
  // Stdout is a pipe: flush so the launcher sees the lines now, not at exit.
  std::printf("ready pid=%d\n%s", static_cast<int>(::getpid()), partial.c_str());
  std::fflush(stdout);
  amc::process::ServiceNotifier service;
  const std::uint64_t start_ns = amc::process::now_ns();
  std::uint64_t ready_ns = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(exit_after);
  while (exit_after < 0 || std::chrono::steady_clock::now() < until) {
    const std::uint64_t now = amc::process::now_ns();
    if (ready_after >= 0 && !service.is_ready() && now - start_ns >= static_cast<std::uint64_t>(ready_after * 1e9)) {
      service.ready("test child up");
      ready_ns = now;
    }
    if (service.is_ready() && (watchdog_for < 0 || now - ready_ns < static_cast<std::uint64_t>(watchdog_for * 1e9))) {
      service.watchdog(now);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::fflush(stdout);
  return exit_code;
}
