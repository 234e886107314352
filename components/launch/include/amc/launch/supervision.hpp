// amc-launch's run of a plan: the Launcher (launcher.hpp) wired to the
// operating system. One poll loop waits for the signals (through a
// signalfd, so they cannot interrupt anything else), the children's output
// pipes and the notify socket, feeds the Launcher what happened with the
// time, and reaps the children; at the end it removes the robot's stale
// shared-memory segments.
#pragma once

#include <string>

#include "amc/launch/launcher.hpp"

namespace amc::launch {

// Opens /dev/null on whichever of stdin, stdout and stderr is closed, so
// that a pipe to a child never lands on one of them. First thing in main().
void ensure_standard_fds();

// Starts the plan's components and supervises them until the Launcher is
// done (a stop on SIGINT, SIGTERM or SIGHUP, or nothing left to run), then
// removes the robot's stale segments; returns the Launcher's exit code. Throws
// std::system_error when it cannot set up its signals or notify socket
// (before anything started).
int supervise(const LaunchPlan& plan, const std::string& robot);

}  // namespace amc::launch
