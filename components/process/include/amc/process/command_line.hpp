// The command line of an AMC process: named options with a value, flags,
// a generated --help. A process declares what it takes, then parse() either
// returns with every value known or ends the process (0 after --help, 2 with
// the error and the usage on stderr), so a shell's main() stays short.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace amc::process {

inline constexpr int exit_usage = 2;  // bad arguments or a refused configuration

class CommandLine {
 public:
  CommandLine(std::string program, std::string summary);

  // "--name VALUE" (also "--name=VALUE"). A default of nullopt makes it required.
  CommandLine& option(std::string name, std::string metavar, std::string help,
                      std::optional<std::string> default_value);
  // "--name A B ...": exactly `count` values, e.g. --goal X Y.
  CommandLine& option_n(std::string name, int count, std::string metavar, std::string help,
                        std::vector<std::string> default_values);
  // "--name VALUE", any number of times: values() has them all, in order
  // (none when not given).
  CommandLine& option_repeated(std::string name, std::string metavar, std::string help);
  CommandLine& flag(std::string name, std::string help);
  // A required value given without a name, in declaration order among the
  // positionals ("amc-experiment SCENARIO"); get(name) reads it.
  CommandLine& positional(std::string name, std::string help);
  // Free text after the option list (exit status, examples).
  CommandLine& epilog(std::string text);

  // Parses argv; on --help prints usage to stdout and exits 0, on an error
  // prints it with the usage to stderr and exits with exit_usage.
  void parse(int argc, const char* const* argv);
  // The same, throwing std::invalid_argument instead of exiting (tests).
  void parse_or_throw(int argc, const char* const* argv);

  const std::string& get(std::string_view name) const;           // an option's value
  const std::vector<std::string>& values(std::string_view name) const;  // an option_n's values
  double number(std::string_view name, std::size_t index = 0) const;   // throws std::invalid_argument
  bool given(std::string_view name) const;  // on the command line (flags: set)
  bool help_requested() const { return help_; }
  std::string usage() const;

 private:
  struct Entry {
    std::string name, metavar, help;
    int count = 1;  // 0: a flag
    bool required = false;
    bool repeated = false;
    bool positional = false;
    std::vector<std::string> values;
    bool given = false;
  };
  Entry* find(std::string_view name);
  const Entry& at(std::string_view name) const;

  std::string program_, summary_, epilog_;
  std::vector<Entry> entries_;
  bool help_ = false;
};

}  // namespace amc::process
