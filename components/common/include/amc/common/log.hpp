// Levelled, timestamped, component-named log lines on stderr.
//
//   2026-12-13T01:50:07.123Z amc-mpc    INFO  solve took 1.21 ms
//
// Each line goes out in one write(2), so lines of concurrent threads and of
// the processes under amc-launch never interleave. Formatting allocates:
// never call this from the RT tick (the RT loop hands its events to a
// non-RT thread, which logs them).
#pragma once

#include <chrono>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

namespace amc::log {

enum class Level { debug = 0, info = 1, warn = 2, error = 3 };

// The process-wide component name shown on every line ("amc-mpc").
void set_component(std::string_view name);
void set_level(Level level);
Level level();
inline bool enabled(Level l) { return static_cast<int>(l) >= static_cast<int>(level()); }

// "debug" | "info" | "warn" | "error"; nullopt for anything else.
std::optional<Level> parse_level(std::string_view text);
std::string_view to_string(Level level);

// Writes one finished line (a newline is added).
void write_line(Level level, std::string_view message);

// "2026-12-15T06:24:12.627Z": the form every line starts with (UTC, ms).
std::string utc_stamp(std::chrono::system_clock::time_point t);

// The text of a line made of args, formatted as every line is (operator<<):
// for the functions that describe a component's doings to its shell's log.
template <class... Args>
std::string text(const Args&... args) {
  std::ostringstream out;
  (out << ... << args);
  return out.str();
}

template <class... Args>
void message(Level l, const Args&... args) {
  if (!enabled(l)) return;
  write_line(l, text(args...));
}

template <class... Args> void debug(const Args&... args) { message(Level::debug, args...); }
template <class... Args> void info(const Args&... args) { message(Level::info, args...); }
template <class... Args> void warn(const Args&... args) { message(Level::warn, args...); }
template <class... Args> void error(const Args&... args) { message(Level::error, args...); }

}  // namespace amc::log
