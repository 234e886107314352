#include "amc/config/error.hpp"

#include <utility>

namespace amc::config {

namespace {
std::string compose(const std::string& file, int line, int column, const std::string& key,
                    const std::string& problem) {
  // Appends one piece at a time: GCC 12 warns falsely (-Wrestrict) on
  // `":" + std::to_string(n)` in optimized builds.
  std::string text = file;
  if (line > 0) {
    text.append(":").append(std::to_string(line)).append(":").append(std::to_string(column));
  }
  text.append(": ");
  if (!key.empty()) text.append(key).append(": ");
  text.append(problem);
  return text;
}
}  // namespace

ConfigError::ConfigError(std::string file, int line, int column, std::string key,
                         std::string problem)
    : std::runtime_error(compose(file, line, column, key, problem)),
      file_(std::move(file)),
      line_(line),
      column_(column),
      key_(std::move(key)),
      problem_(std::move(problem)) {}

}  // namespace amc::config
