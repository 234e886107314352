// The command line of an AMC process, parsed by CLI11: named options with a
// value, flags, positionals, subcommands and CLI11's --help. A process
// declares what it takes, then parse() either returns with every value known
// or ends the process (0 after --help; exit_usage after a one-line error and
// a hint to use --help), so a shell's main() stays short. CLI11 stays out of
// this header: only command_line.cpp includes it.
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace amc::process {

inline constexpr int exit_usage = 2;  // bad arguments or a refused configuration

class CommandLine {
 public:
  CommandLine(std::string program, std::string summary);
  CommandLine(CommandLine&&) noexcept;
  CommandLine& operator=(CommandLine&&) noexcept;
  ~CommandLine();

  // "--name VALUE" (also "--name=VALUE"); the last one given counts. A
  // default of nullopt makes it required; "" reads as "none" and is not shown.
  CommandLine& option(std::string name, std::string metavar, std::string help,
                      std::optional<std::string> default_value);
  // "--name A B ...": exactly `count` values, e.g. --goal X Y.
  CommandLine& option_n(std::string name, int count, std::string metavar, std::string help,
                        std::vector<std::string> default_values);
  // "--name VALUE", any number of times, each VALUE also a comma-separated
  // list: values() has them all, in order (none when not given).
  CommandLine& option_repeated(std::string name, std::string metavar, std::string help);
  CommandLine& flag(std::string name, std::string help);
  // A required value given without a name, in declaration order among the
  // positionals ("amc-experiment SCENARIO"); get(name) reads it.
  CommandLine& positional(std::string name, std::string help);
  // A positional of min_count to max_count values ("amc-ctl goal X [Y [Z]]");
  // values(name) has them.
  CommandLine& positional_n(std::string name, int min_count, int max_count, std::string help);
  // The option declared last takes finite numbers in [min, max] only: parse()
  // refuses anything else, so number() on it cannot throw.
  CommandLine& numeric(double min = -std::numeric_limits<double>::max(),
                       double max = std::numeric_limits<double>::max());
  // The same for (min, max]: a duration, a rate, a speed factor.
  CommandLine& numeric_above(double min, double max = std::numeric_limits<double>::max());
  // Free text after the option list (exit status, examples).
  CommandLine& epilog(std::string text);

  // A subcommand ("amc-ctl goal 1 0.5") with its own options, positionals
  // and --help ("amc-ctl goal --help"); declare them on the CommandLine this
  // returns, which lives as long as this one, and parse() the program's.
  // Once one is declared, parse() requires exactly one of them on the
  // command line. The program's own options may come before the
  // subcommand or after it.
  CommandLine& subcommand(std::string name, std::string summary);
  // After parsing: the subcommand given ("goal"), "" when none was.
  std::string subcommand_given() const;
  // The subcommand declared as `name` (its values after parsing).
  const CommandLine& subcommand_named(std::string_view name) const;

  // Parses argv; on --help prints usage to stdout and exits 0, on an error
  // prints it and a hint to use --help to stderr and exits with exit_usage.
  void parse(int argc, const char* const* argv);
  // The same, throwing std::invalid_argument (CLI11's message) instead of
  // exiting; after --help, help_requested() is true (tests).
  void parse_or_throw(int argc, const char* const* argv);
  // Ends the process as parse() does on a bad argument, for what only the
  // program can judge (a value that needs another): "PROGRAM: what", the
  // hint, exit status exit_usage. On a subcommand, PROGRAM names it too.
  [[noreturn]] void fail(const std::string& what) const;

  const std::string& get(std::string_view name) const;           // an option's value
  const std::vector<std::string>& values(std::string_view name) const;  // option_n's, positional_n's, ...
  double number(std::string_view name, std::size_t index = 0) const;   // throws std::invalid_argument
  bool given(std::string_view name) const;  // on the command line (flags: set)
  bool help_requested() const { return help_; }
  // The --help text; after parsing, the given subcommand's.
  std::string usage() const;

 private:
  explicit CommandLine(CLI::App* subcommand);  // owned by its parent's App
  struct Entry {
    std::string name;
    CLI::Option* option;  // owned by app_
    bool single;          // get() applies: one value, not repeated
    bool flag;
    std::vector<std::string> defaults, values;
  };
  CommandLine& add(std::string name, CLI::Option* option, bool single, std::vector<std::string> defaults);
  CommandLine& check_range(double min, double max, bool min_excluded);
  const Entry& at(std::string_view name) const;
  void take_values();
  // "amc-ctl goal": the program and the subcommands given (after a failed parse too).
  std::string invoked_name() const;

  std::unique_ptr<CLI::App> owned_app_;  // the program's; on the heap: CLI::App cannot move, a CommandLine can
  CLI::App* app_;                        // owned_app_, or a subcommand owned by its parent
  std::vector<Entry> entries_;
  std::vector<std::unique_ptr<CommandLine>> subcommands_;  // on the heap: subcommand() hands out references
  bool help_ = false;
};

}  // namespace amc::process
