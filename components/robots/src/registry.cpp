#include "amc/robots/registry.hpp"

namespace amc::robots::detail {

// The kind of the one registered table of root; throws config::ConfigError for none or several.
std::string robot_kind(config::TableReader& root, std::span<const std::string_view> kinds) {
  auto error_at = [&](std::string_view key, const std::string& problem) -> config::ConfigError {
    try {
      root.fail(key, problem);
    } catch (const config::ConfigError& e) {
      return e;
    }
  };
  auto before = [](const config::ConfigError& a, const config::ConfigError& b) {
    return a.line() != b.line() ? a.line() < b.line() : a.column() < b.column();
  };
  std::string found;
  for (const std::string_view kind : kinds) {
    if (!root.contains(kind)) continue;
    if (found.empty()) {
      found = kind;
      continue;
    }
    // Reported at whichever table comes second in the file: the first one is
    // taken as what the file meant, the second as the extra one.
    const std::string problem = "a robot file describes one robot: [" + found + "] or [" + std::string(kind) +
                                "], not both";
    const config::ConfigError at_found = error_at(found, problem), at_kind = error_at(kind, problem);
    throw before(at_found, at_kind) ? at_kind : at_found;
  }
  if (!found.empty()) return found;
  // None: declaring every name (absent, so nothing is read) lets finish()
  // refuse a misspelt table with "did you mean ...?"; a file with no keys at
  // all gets the general message.
  std::string expected;
  for (const std::string_view kind : kinds) {
    root.optional_table(kind);
    if (!expected.empty()) expected.append(", ");
    expected.append("[").append(kind).append("]");
  }
  root.finish();
  root.fail("expected one robot table (" + expected + "), found none");
}

}  // namespace amc::robots::detail
