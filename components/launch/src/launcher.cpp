#include "amc/launch/launcher.hpp"

#include <signal.h>
#include <string.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "amc/common/log.hpp"

namespace amc::launch {

namespace {

double seconds(Duration d) { return std::chrono::duration<double>(d).count(); }


bool is_shell_safe(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
         std::string_view("_@%+=:,./-").find(c) != std::string_view::npos;
}

std::string quote(const std::string& word) {
  if (!word.empty() && std::all_of(word.begin(), word.end(), is_shell_safe)) return word;
  std::string out = "'";
  for (const char c : word) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

}  // namespace

ExitStatus ExitStatus::from_wait_status(int status) {
  if (WIFSIGNALED(status)) return killed(WTERMSIG(status));
  return exited(WEXITSTATUS(status));
}

bool ExitStatus::clean() const {
  if (!signaled) return value == 0;
  return value == SIGHUP || value == SIGINT || value == SIGTERM || value == SIGPIPE;
}

std::string ExitStatus::describe() const {
  if (!signaled) return "exit status " + std::to_string(value);
  std::string text = "signal " + std::to_string(value);
  if (const char* abbrev = sigabbrev_np(value)) text.append(" (SIG").append(abbrev).append(")");
  return text;
}

std::string seconds_text(Duration d) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", std::chrono::duration<double>(d).count());
  return buf;
}

std::string command_line(const ComponentSpec& spec) {
  std::string line = quote(spec.executable.string());
  for (const std::string& arg : spec.args) line.append(" ").append(quote(arg));
  return line;
}

std::string_view to_string(Launcher::State state) {
  switch (state) {
    case Launcher::State::pending: return "pending";
    case Launcher::State::starting: return "starting";
    case Launcher::State::running: return "running";
    case Launcher::State::restart_wait: return "restart_wait";
    case Launcher::State::aborting: return "aborting";
    case Launcher::State::stopping: return "stopping";
    case Launcher::State::killing: return "killing";
    case Launcher::State::exited: return "exited";
    case Launcher::State::gave_up: return "gave_up";
    case Launcher::State::stopped: return "stopped";
  }
  return "?";
}

Launcher::Launcher(LaunchPlan plan, ProcessSpawner& spawner)
    : stop_timeout_(plan.stop_timeout), spawner_(spawner) {
  components_.reserve(plan.components.size());
  for (ComponentSpec& spec : plan.components) {
    Component c;
    c.spec = std::move(spec);
    components_.push_back(std::move(c));
  }
}

bool Launcher::alive(const Component& c) const {
  return c.state == State::starting || c.state == State::running || c.state == State::aborting ||
         c.state == State::stopping || c.state == State::killing;
}

bool Launcher::ready(const Component& c, TimePoint now) const {
  if (c.state != State::starting) return false;
  return c.spec.notify ? c.ready_sent : now - c.started_at >= c.spec.start_delay;
}

void Launcher::start(TimePoint now) {
  if (started_) return;
  started_ = true;
  amc::log::info("starting ", components_.size(), " component", components_.size() == 1 ? "" : "s",
                 " in order");
  advance(now);
}

void Launcher::try_start(Component& c, TimePoint now) {
  const ComponentSpec& spec = c.spec;
  if (spec.start_limit_interval > Duration::zero()) {
    while (!c.recent_starts.empty() && now - c.recent_starts.front() >= spec.start_limit_interval) {
      c.recent_starts.pop_front();
    }
    if (c.recent_starts.size() >= static_cast<std::size_t>(spec.start_limit_burst)) {
      c.state = State::gave_up;
      c.failed = true;
      amc::log::error("giving up on ", spec.name, ": it started ", c.recent_starts.size(), " times within ",
                      seconds(spec.start_limit_interval), " s (start_limit_burst = ", spec.start_limit_burst,
                      "); the other components keep running");
      return;
    }
    c.recent_starts.push_back(now);
  }
  ++c.starts;
  const ProcessSpawner::Result result = spawner_.spawn(spec);
  if (result.pid <= 0) {
    amc::log::error("cannot start ", spec.name, ": ", result.error);
    c.last_exit.reset();
    ended(c, now, true);
    return;
  }
  c.pid = result.pid;
  c.state = State::starting;
  c.started_at = now;
  c.ready_sent = false;
  c.status.clear();
  // "simple": the watchdog runs from the start; "notify": from READY=1.
  c.watchdog_armed = c.spec.watchdog > Duration::zero() && !c.spec.notify;
  c.watchdog_at = now + c.spec.watchdog;
  amc::log::info("started ", spec.name, " (pid ", c.pid, "): ", command_line(spec));
}

void Launcher::ended(Component& c, TimePoint now, bool failure) {
  const ComponentSpec& spec = c.spec;
  const bool restart = spec.restart == config::RestartPolicy::always ||
                       (spec.restart == config::RestartPolicy::on_failure && failure);
  if (restart) {
    c.state = State::restart_wait;
    c.restart_at = now + spec.restart_delay;
    amc::log::info("restarting ", spec.name, " in ", seconds(spec.restart_delay), " s (restart = ",
                   config::to_string(spec.restart), ")");
    return;
  }
  c.state = State::exited;
  c.failed = failure;
  if (failure) {
    amc::log::error(spec.name, " failed and is not restarted (restart = ", config::to_string(spec.restart), ")");
  } else {
    amc::log::info(spec.name, " ended cleanly and is not restarted (restart = ", config::to_string(spec.restart), ")");
  }
}

bool Launcher::on_exit(int pid, ExitStatus status, TimePoint now) {
  const auto it = std::find_if(components_.begin(), components_.end(),
                               [&](const Component& c) { return alive(c) && c.pid == pid; });
  if (it == components_.end()) return false;
  Component& c = *it;
  // SIGABRT for a watchdog is a failure whatever the process made of it.
  const bool forced = c.state == State::aborting || (c.state == State::killing && !stop_requested_);
  c.pid = -1;
  c.last_exit = status;
  c.watchdog_armed = false;
  if (stop_requested_) {
    c.state = State::stopped;
    amc::log::info(c.spec.name, " (pid ", pid, ") stopped: ", status.describe());
    stop_next(now);
    return true;
  }
  if (status.clean() && !forced) {
    amc::log::info(c.spec.name, " (pid ", pid, ") ended: ", status.describe());
  } else {
    amc::log::warn(c.spec.name, " (pid ", pid, ") failed: ", status.describe());
  }
  ended(c, now, forced || !status.clean());
  advance(now);
  return true;
}

bool Launcher::on_notify(int pid, std::string_view message, TimePoint now) {
  const auto it = std::find_if(components_.begin(), components_.end(), [&](const Component& c) {
    return c.pid == pid && (c.state == State::starting || c.state == State::running);
  });
  if (it == components_.end()) return false;
  Component& c = *it;
  while (!message.empty()) {
    const std::size_t end = message.find('\n');
    const std::string_view line = message.substr(0, end);
    message = end == std::string_view::npos ? std::string_view() : message.substr(end + 1);
    if (line.starts_with("STATUS=")) {
      c.status = std::string(line.substr(7));
    } else if (line == "READY=1" && c.state == State::starting && !c.ready_sent) {
      c.ready_sent = true;
      if (c.spec.watchdog > Duration::zero()) {
        c.watchdog_armed = true;
        c.watchdog_at = now + c.spec.watchdog;
      }
      amc::log::info(c.spec.name, " (pid ", pid, ") ready after ", seconds(now - c.started_at), " s");
    } else if (line == "WATCHDOG=1" && c.watchdog_armed) {
      c.watchdog_at = now + c.spec.watchdog;
    } else if (line == "WATCHDOG=trigger" && c.spec.watchdog > Duration::zero()) {
      c.watchdog_armed = true;
      c.watchdog_at = now;  // the process asks for its own watchdog action
    } else if (line == "STOPPING=1") {
      amc::log::debug(c.spec.name, " (pid ", pid, ") is stopping");
    }
  }
  // READY=1 may let the start sequence go on; the caller's advance() does it.
  return true;
}

void Launcher::abort(Component& c, TimePoint now, const std::string& why) {
  ++c.watchdog_expiries;
  amc::log::error(c.spec.name, " (pid ", c.pid, "): ", why, ": SIGABRT, SIGKILL after ", seconds(stop_timeout_), " s");
  // SIGCONT after it, as systemd does: a stopped process acts on SIGABRT (a hung one is often stopped)
  // instead of waiting for the SIGKILL.
  spawner_.signal(c.pid, SIGABRT);
  spawner_.signal(c.pid, SIGCONT);
  c.state = State::aborting;
  c.watchdog_armed = false;
  c.kill_at = now + stop_timeout_;
}

void Launcher::request_stop(TimePoint now) {
  if (stop_requested_) {
    // Asked again: whoever asks twice does not want to wait for the timeouts.
    for (Component& c : components_) {
      if (alive(c) && c.state != State::killing) {
        amc::log::warn("stop requested again: killing ", c.spec.name, " (pid ", c.pid, ")");
        spawner_.signal(c.pid, SIGKILL);
        c.state = State::killing;
      }
    }
    return;
  }
  stop_requested_ = true;
  amc::log::info("stop requested: stopping the components in reverse order");
  for (Component& c : components_) {
    if (c.state == State::pending || c.state == State::restart_wait) c.state = State::stopped;
  }
  stop_next(now);
}

void Launcher::stop_next(TimePoint now) {
  // One at a time, so a component never outlives one started after it.
  for (const Component& c : components_) {
    if (c.state == State::stopping || c.state == State::killing || c.state == State::aborting) return;
  }
  for (auto it = components_.rbegin(); it != components_.rend(); ++it) {
    Component& c = *it;
    if (c.state != State::starting && c.state != State::running) continue;
    amc::log::info("stopping ", c.spec.name, " (pid ", c.pid, "): SIGTERM, SIGKILL after ",
                   seconds(stop_timeout_), " s");
    spawner_.signal(c.pid, SIGTERM);
    spawner_.signal(c.pid, SIGCONT);  // as systemd does: a stopped process can act on SIGTERM
    c.state = State::stopping;
    c.kill_at = now + stop_timeout_;
    return;
  }
  if (started_ && done()) amc::log::info("all components stopped");
}

void Launcher::advance(TimePoint now) {
  if (!started_) return;
  for (Component& c : components_) {
    if (c.state == State::aborting && now >= c.kill_at) {
      amc::log::warn(c.spec.name, " (pid ", c.pid, ") still there ", seconds(stop_timeout_), " s after SIGABRT: SIGKILL");
      spawner_.signal(c.pid, SIGKILL);
      c.state = State::killing;
    }
  }
  if (stop_requested_) {
    for (Component& c : components_) {
      if (c.state == State::stopping && now >= c.kill_at) {
        amc::log::warn(c.spec.name, " (pid ", c.pid, ") did not stop within ", seconds(stop_timeout_),
                       " s of SIGTERM: SIGKILL");
        spawner_.signal(c.pid, SIGKILL);
        c.state = State::killing;
      }
    }
    return;
  }
  for (Component& c : components_) {
    if ((c.state == State::starting || c.state == State::running) && c.watchdog_armed && now >= c.watchdog_at) {
      abort(c, now, "watchdog expired (no WATCHDOG=1 for " + seconds_text(c.spec.watchdog) + ")");
      continue;
    }
    if (c.state == State::starting && c.spec.notify && !c.ready_sent && now - c.started_at >= c.spec.start_timeout) {
      abort(c, now, "no READY=1 within start_timeout_s = " + seconds_text(c.spec.start_timeout));
      continue;
    }
    if (c.state == State::restart_wait && now >= c.restart_at) try_start(c, now);
    if (ready(c, now)) c.state = State::running;
  }
  advance_sequence(now);
}

void Launcher::advance_sequence(TimePoint now) {
  while (next_to_start_ < components_.size()) {
    Component& c = components_[next_to_start_];
    if (c.state == State::pending) try_start(c, now);
    if (ready(c, now)) c.state = State::running;
    // Ready, or ended for good: the next may start. Otherwise (starting, or
    // waiting for a restart) the order holds.
    if (c.state == State::running || c.state == State::exited || c.state == State::gave_up) {
      ++next_to_start_;
      continue;
    }
    break;
  }
}

std::optional<TimePoint> Launcher::next_deadline() const {
  std::optional<TimePoint> next;
  auto consider = [&](TimePoint t) {
    if (!next || t < *next) next = t;
  };
  if (!started_) return next;
  for (const Component& c : components_) {
    switch (c.state) {
      case State::restart_wait: consider(c.restart_at); break;
      case State::starting:
        consider(c.started_at + (c.spec.notify ? c.spec.start_timeout : c.spec.start_delay));
        if (c.watchdog_armed) consider(c.watchdog_at);
        break;
      case State::running:
        if (c.watchdog_armed) consider(c.watchdog_at);
        break;
      case State::aborting:
      case State::stopping: consider(c.kill_at); break;
      default: break;
    }
  }
  return next;
}

bool Launcher::done() const {
  if (!started_) return false;
  for (const Component& c : components_) {
    if (alive(c) || c.state == State::restart_wait || c.state == State::pending) return false;
  }
  return true;
}

int Launcher::exit_code() const {
  for (const Component& c : components_) {
    if (c.failed) return 1;
  }
  return 0;
}

const Launcher::Component& Launcher::component(std::string_view name) const {
  for (const Component& c : components_) {
    if (c.spec.name == name) return c;
  }
  throw std::out_of_range("no component named " + std::string(name));
}

}  // namespace amc::launch
