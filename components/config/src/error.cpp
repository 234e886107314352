#include "amc/config/error.hpp"

#include <utility>

namespace amc::config {

namespace {
std::string compose(const std::string& file, int line, int column, const std::string& key,
                    const std::string& problem) {
  std::string text = file;
  if (line > 0) text += ":" + std::to_string(line) + ":" + std::to_string(column);
  text += ": ";
  if (!key.empty()) text += key + ": ";
  text += problem;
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
