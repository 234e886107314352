// amc-launch's logic: start the components in order, restart the ones that
// fail, give up on one that keeps failing, stop them all in reverse order.
//
// The Launcher knows no signals, no real clock and no fork(): the shell
// (main.cpp) feeds it the time, the processes that ended and stop requests,
// and it acts through a ProcessSpawner. So a fake spawner and a fake clock
// drive it in tests exactly as the real ones do in amc-launch.
//
//   Launcher l(plan, spawner);
//   l.start(now);
//   loop: wait until l.next_deadline() or an event, then
//         l.on_exit(pid, status, now) | l.request_stop(now);  l.advance(now);
//   until l.done(); return l.exit_code();
//
// Policies, as systemd has them for Restart=, StartLimitBurst= and
// StartLimitIntervalSec=:
// - a failure is a non-zero exit status or death by a signal other than
//   SIGHUP, SIGINT, SIGTERM and SIGPIPE; "on-failure" restarts only those,
//   "always" restarts every ending, "no" none;
// - a start that would be the (burst+1)-th within the interval is refused:
//   the launcher gives up on that component, logs it, and keeps the others
//   running (systemd fails just that unit). For AMC that keeps the RT loop
//   and its LQR fallback holding the robot when the MPC crash-loops; the
//   exit code then reports the failure when the launcher ends.
// - start order: the next component starts once the current one is ready
//   (or ended for good). Ready is, as systemd's Type=: "simple", still running
//   start_delay after its start; "notify", it sent READY=1 (sd_notify) — no
//   READY=1 within start_timeout is a failed start.
// - watchdog (WatchdogSec=): a component with one must send WATCHDOG=1 at
//   least every `watchdog`, counted from READY=1 (from its start for
//   "simple"); when one is late it gets SIGABRT, then SIGKILL after
//   stop_timeout, and its end counts as a failure (restarted by its policy).
// - stop: components are stopped one at a time, last started first: SIGTERM,
//   then SIGKILL after stop_timeout, then the next. SIGABRT and SIGTERM are
//   followed by SIGCONT, as systemd does, so a stopped process acts on them
//   at once. A second stop request
//   sends SIGKILL to everything still alive at once.
#pragma once

#include <chrono>
#include <cstddef>
#include <deque>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "amc/config/system_config.hpp"

namespace amc::launch {

using Clock = std::chrono::steady_clock;
using TimePoint = Clock::time_point;
using Duration = Clock::duration;

// One process to run, with every path resolved (see plan.hpp).
struct ComponentSpec {
  std::string name;
  std::filesystem::path executable;
  std::vector<std::string> args;
  config::RestartPolicy restart = config::RestartPolicy::on_failure;
  Duration restart_delay = std::chrono::milliseconds(500);
  Duration start_delay{};
  int start_limit_burst = 5;
  Duration start_limit_interval = std::chrono::seconds(10);  // zero: no limit
  bool notify = false;                                     // ready at READY=1, not after start_delay
  Duration start_timeout = std::chrono::seconds(10);       // notify: READY=1 due within this
  Duration watchdog{};                                     // zero: no watchdog
  std::vector<int> cpu_affinity;                           // empty: every CPU
};

struct LaunchPlan {
  std::vector<ComponentSpec> components;  // in start order
  Duration stop_timeout = std::chrono::seconds(2);
};

// How a process ended, from waitpid()'s status.
struct ExitStatus {
  bool signaled = false;
  int value = 0;  // the exit code, or the signal number when signaled

  static ExitStatus exited(int code) { return {false, code}; }
  static ExitStatus killed(int signal) { return {true, signal}; }
  static ExitStatus from_wait_status(int status);
  // systemd's "clean": exit code 0, or SIGHUP, SIGINT, SIGTERM or SIGPIPE.
  bool clean() const;
  // "exit status 3", "signal 11 (SIGSEGV)".
  std::string describe() const;
  bool operator==(const ExitStatus&) const = default;
};

// What the Launcher needs from the operating system.
class ProcessSpawner {
 public:
  struct Result {
    int pid = -1;       // > 0 when the process runs
    std::string error;  // why it could not be started, when pid <= 0
  };
  virtual ~ProcessSpawner() = default;
  virtual Result spawn(const ComponentSpec& spec) = 0;
  // Sends sig to the process (and whatever else it put in its process group).
  virtual void signal(int pid, int sig) = 0;
};

class Launcher {
 public:
  enum class State {
    pending,         // not started yet: waits for its turn in the start order
    starting,        // running, not yet ready (start_delay not over)
    running,         // running and ready
    restart_wait,    // ended, starts again at restart_at
    aborting,        // its watchdog or start timeout expired: SIGABRT sent, SIGKILL at kill_at
    stopping,        // SIGTERM sent, SIGKILL at kill_at
    killing,         // SIGKILL sent, waiting for it to be reaped
    exited,          // ended and not restarted by its policy
    gave_up,         // the start limit was hit
    stopped          // ended on a stop request (or never started before one)
  };

  struct Component {
    ComponentSpec spec;
    State state = State::pending;
    int pid = -1;                        // while a process runs
    int starts = 0;                      // processes started so far
    std::deque<TimePoint> recent_starts; // within start_limit_interval, for the burst limit
    TimePoint started_at{};
    TimePoint restart_at{};
    TimePoint kill_at{};
    TimePoint watchdog_at{};             // a WATCHDOG=1 is due before this (when armed)
    bool watchdog_armed = false;
    bool ready_sent = false;             // READY=1 from the current process
    int watchdog_expiries = 0;           // its watchdog or start timeout expired (over all its processes)
    std::string status;                  // its last STATUS=
    std::optional<ExitStatus> last_exit;
    bool failed = false;                 // ended for good in failure: gave up or restart = "no"
  };

  Launcher(LaunchPlan plan, ProcessSpawner& spawner);

  // Begins the start sequence.
  void start(TimePoint now);
  // A process ended. False when the pid is none of the components' (nothing changes).
  bool on_exit(int pid, ExitStatus status, TimePoint now);
  // A notify message (sd_notify's "READY=1\nSTATUS=..." lines) from a process.
  // False when the pid is none of the running components' (it is ignored, as
  // systemd's NotifyAccess=main ignores other senders).
  bool on_notify(int pid, std::string_view message, TimePoint now);
  // SIGINT/SIGTERM: stop everything in reverse order. A second call kills what is left.
  void request_stop(TimePoint now);
  // Does what is due at `now`: next start, restarts, SIGKILL after the stop timeout.
  void advance(TimePoint now);
  // When advance() must be called next even if nothing else happens; nullopt: only on an event.
  std::optional<TimePoint> next_deadline() const;

  // True once no process runs and none will be started again.
  bool done() const;
  bool stop_requested() const { return stop_requested_; }
  // 0 when every component that ended for good did so cleanly (a stop request
  // is clean); 1 when the launcher gave up on one, or one with restart = "no"
  // failed.
  int exit_code() const;

  const std::vector<Component>& components() const { return components_; }
  const Component& component(std::string_view name) const;  // throws std::out_of_range

 private:
  bool alive(const Component& c) const;
  bool ready(const Component& c, TimePoint now) const;
  void try_start(Component& c, TimePoint now);
  void ended(Component& c, TimePoint now, bool failure);
  void abort(Component& c, TimePoint now, const std::string& why);
  void advance_sequence(TimePoint now);
  void stop_next(TimePoint now);

  std::vector<Component> components_;
  Duration stop_timeout_;
  ProcessSpawner& spawner_;
  std::size_t next_to_start_ = 0;  // the start sequence's position
  bool started_ = false;
  bool stop_requested_ = false;
};

std::string_view to_string(Launcher::State state);

// The command as a shell would take it back ("/bin/x --name 'a b'"), for
// logs and --dry-run; nothing runs it through a shell.
std::string command_line(const ComponentSpec& spec);

// "0.5 s", "10 s": a duration for the log.
std::string seconds_text(Duration d);

}  // namespace amc::launch
