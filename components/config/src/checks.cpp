#include "amc/config/checks.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

namespace amc::config {

namespace detail {

std::string format_value(bool value) { return value ? "true" : "false"; }

std::string format_value(std::int64_t value) { return std::to_string(value); }

std::string format_value(std::uint64_t value) { return std::to_string(value); }

std::string format_value(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  // Shortest round-trip form: 0.1 prints as 0.1, not 0.10000000000000001.
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string format_value(std::string_view value) {
  std::string out = "\"";
  for (const char c : value) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\b': out += "\\b"; break;
      case '\t': out += "\\t"; break;
      case '\n': out += "\\n"; break;
      case '\f': out += "\\f"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
          char escape[8];
          std::snprintf(escape, sizeof escape, "\\u%04X", static_cast<unsigned>(c));
          out += escape;
        } else {
          out += c;
        }
    }
  }
  out += '"';
  return out;
}

}  // namespace detail

std::optional<std::string> OneOf::operator()(const std::string& value) const {
  for (const std::string& candidate : allowed) {
    if (candidate == value) return std::nullopt;
  }
  std::string problem = "must be one of ";
  for (std::size_t i = 0; i < allowed.size(); ++i) {
    if (i > 0) problem += ", ";
    problem += detail::format_value(std::string_view(allowed[i]));
  }
  return problem + ", got " + detail::format_value(std::string_view(value));
}

OneOf one_of(std::initializer_list<std::string_view> allowed) {
  OneOf check;
  for (const std::string_view name : allowed) check.allowed.emplace_back(name);
  return check;
}

std::optional<std::string> MaxLength::operator()(const std::string& value) const {
  if (value.size() <= max) return std::nullopt;
  return "must be at most " + std::to_string(max) + " characters long, got " +
         std::to_string(value.size());
}

namespace {
std::string elements(std::size_t n) {
  return std::to_string(n) + (n == 1 ? " element" : " elements");
}
}  // namespace

std::optional<std::string> Length::operator()(std::size_t count) const {
  if (count >= min && count <= max) return std::nullopt;
  const std::string got = ", got " + std::to_string(count);
  if (min == max) return "must have " + elements(min) + got;
  if (max == std::numeric_limits<std::size_t>::max()) return "must have at least " + elements(min) + got;
  if (min == 0) return "must have at most " + elements(max) + got;
  return "must have " + std::to_string(min) + " to " + elements(max) + got;
}

}  // namespace amc::config
