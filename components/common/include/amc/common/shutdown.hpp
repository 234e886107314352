// SIGINT/SIGTERM as a clean-shutdown request that the main loop can poll or
// wait on. Processes install it first thing, then leave main normally so
// every destructor runs (DDS participants remove their shared-memory files).
#pragma once

#include <chrono>

namespace amc {

class ShutdownSignal {
 public:
  // Installs the handlers for SIGINT and SIGTERM (once per process).
  static void install();
  // True once a signal arrived (or request() was called).
  static bool requested();
  // Sleeps until a shutdown is requested or the timeout passes; returns requested().
  static bool wait_for(std::chrono::nanoseconds timeout);
  // Asks for shutdown from inside the process, as the signal would.
  static void request();
  // The signal that asked (0 when none or request()).
  static int signal_number();
};

}  // namespace amc
