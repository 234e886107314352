#include "amc/common/log.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <mutex>

namespace amc::log {
namespace {

std::atomic<int> g_level{static_cast<int>(Level::info)};
std::mutex g_name_mutex;  // guards g_component; set once at start, read per line
std::string g_component = "amc";

}  // namespace

void set_component(std::string_view name) {
  std::lock_guard lock(g_name_mutex);
  g_component = std::string(name);
}

void set_level(Level l) { g_level.store(static_cast<int>(l), std::memory_order_relaxed); }

Level level() { return static_cast<Level>(g_level.load(std::memory_order_relaxed)); }

std::optional<Level> parse_level(std::string_view text) {
  if (text == "debug") return Level::debug;
  if (text == "info") return Level::info;
  if (text == "warn") return Level::warn;
  if (text == "error") return Level::error;
  return std::nullopt;
}

std::string_view to_string(Level l) {
  switch (l) {
    case Level::debug: return "DEBUG";
    case Level::info: return "INFO";
    case Level::warn: return "WARN";
    case Level::error: return "ERROR";
  }
  return "?";
}

std::string utc_stamp(std::chrono::system_clock::time_point t) {
  using namespace std::chrono;
  const std::time_t secs = system_clock::to_time_t(time_point_cast<seconds>(t));
  const auto millis = duration_cast<milliseconds>(t.time_since_epoch()).count() % 1000;
  std::tm utc{};
  gmtime_r(&secs, &utc);
  char stamp[64];
  std::snprintf(stamp, sizeof stamp, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", utc.tm_year + 1900, utc.tm_mon + 1,
                utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec, static_cast<int>(millis));
  return stamp;
}

void write_line(Level l, std::string_view message) {
  const std::string stamp = utc_stamp(std::chrono::system_clock::now());
  std::string component;
  {
    std::lock_guard lock(g_name_mutex);
    component = g_component;
  }
  char prefix[160];
  const int n = std::snprintf(prefix, sizeof prefix, "%s %-14s %-5s ", stamp.c_str(), component.c_str(),
                              std::string(to_string(l)).c_str());
  std::string line(prefix, n > 0 ? static_cast<size_t>(n) : 0);
  line.append(message);
  line.push_back('\n');
  // One write per line; retry on EINTR and short writes.
  const char* p = line.data();
  size_t left = line.size();
  while (left > 0) {
    const ssize_t w = ::write(STDERR_FILENO, p, left);
    if (w < 0) {
      if (errno == EINTR) continue;
      return;
    }
    p += w;
    left -= static_cast<size_t>(w);
  }
}

}  // namespace amc::log
