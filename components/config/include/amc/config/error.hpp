// The one error every configuration loader throws.
#pragma once

#include <stdexcept>
#include <string>

namespace amc::config {

// A refused configuration. what() is "file:line:column: key: problem" so an
// editor or a terminal can jump to the offending value. Parts that do not
// apply are left out: a file that cannot be read has no line (line() == 0),
// a syntax error belongs to no key (key() is empty).
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, int line, int column, std::string key, std::string problem);

  const std::string& file() const noexcept { return file_; }
  int line() const noexcept { return line_; }      // 1-based; 0 when there is no position
  int column() const noexcept { return column_; }  // 1-based; 0 when there is no position
  const std::string& key() const noexcept { return key_; }  // full dotted key, e.g. "dds.domain_id"
  const std::string& problem() const noexcept { return problem_; }

 private:
  std::string file_;
  int line_;
  int column_;
  std::string key_;
  std::string problem_;
};

}  // namespace amc::config
