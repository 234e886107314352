#include "amc/process/command_line.hpp"

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <utility>

namespace amc::process {

namespace {

// All of `text` is one finite number (strtod's syntax).
std::optional<double> finite_number(const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string joined(const std::vector<std::string>& values) {
  std::string s;
  for (const std::string& v : values) s += (s.empty() ? "" : " ") + v;
  return s;
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

CommandLine::CommandLine(std::string program, std::string summary)
    : app_(std::make_unique<CLI::App>(std::move(summary), std::move(program))) {}

CommandLine::CommandLine(CommandLine&&) noexcept = default;
CommandLine& CommandLine::operator=(CommandLine&&) noexcept = default;
CommandLine::~CommandLine() = default;

CommandLine& CommandLine::add(std::string name, CLI::Option* option, bool single, std::vector<std::string> defaults) {
  entries_.push_back(Entry{std::move(name), option, single, false, defaults, defaults});
  return *this;
}

CommandLine& CommandLine::option(std::string name, std::string metavar, std::string help,
                                 std::optional<std::string> default_value) {
  // The values are read from the Option after parse(), so no target variable;
  // add_option(name, help) with a non-const string would take help for one.
  CLI::Option* o = app_->add_option(name, CLI::callback_t{}, help, false)
                       ->type_name(metavar)
                       ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  if (!default_value) o->required();
  else if (!default_value->empty()) o->default_str(*default_value);
  return add(std::move(name), o, true, {default_value.value_or("")});
}

CommandLine& CommandLine::option_n(std::string name, int count, std::string metavar, std::string help,
                                   std::vector<std::string> default_values) {
  if (count < 1 || default_values.size() != static_cast<std::size_t>(count)) {
    throw std::logic_error("CommandLine::option_n: " + name + " needs count >= 1 and that many defaults");
  }
  // type_size, not expected(count): CLI11 accepts fewer than `expected` values
  // at the end of argv, never fewer than a type's size. option_text: CLI11
  // would show "X Y=0 0 x 2"; the metavar already names every value.
  CLI::Option* o = app_->add_option(name, CLI::callback_t{}, help, false)
                       ->type_name(metavar)
                       ->type_size(count)
                       ->expected(1)
                       ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast)
                       ->option_text(metavar + "=" + joined(default_values));
  return add(std::move(name), o, false, std::move(default_values));
}

CommandLine& CommandLine::option_repeated(std::string name, std::string metavar, std::string help) {
  CLI::Option* o = app_->add_option(name, CLI::callback_t{}, help, false)
                       ->type_name(metavar)
                       ->expected(1)
                       ->delimiter(',')
                       ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
                       ->option_text(metavar + " ...");
  return add(std::move(name), o, false, {});
}

CommandLine& CommandLine::flag(std::string name, std::string help) {
  // std::as_const: CLI11 takes a non-const string for the flag's target, not its
  // help. disable_flag_override: no "--flag=false", a flag is given or not.
  add(name, app_->add_flag(name, std::as_const(help))->disable_flag_override(), false, {});
  entries_.back().flag = true;
  return *this;
}

CommandLine& CommandLine::positional(std::string name, std::string help) {
  if (name.starts_with("-")) throw std::logic_error("CommandLine::positional: " + name + " looks like an option");
  return add(name, app_->add_option(name, CLI::callback_t{}, help, false)->required(), true, {""});
}

CommandLine& CommandLine::numeric(double min, double max) {
  if (entries_.empty() || entries_.back().flag) {
    throw std::logic_error("CommandLine::numeric: no option with a value declared before it");
  }
  constexpr double unbounded = std::numeric_limits<double>::max();
  const bool low = min > -unbounded, high = max < unbounded;
  const std::string range = low && high ? "in [" + number_text(min) + ", " + number_text(max) + "]"
                            : low       ? ">= " + number_text(min)
                            : high      ? "<= " + number_text(max)
                                        : "";
  CLI::Option* o = entries_.back().option;
  // The range in the help text, not as CLI11's validator description: that
  // would make the metavar "HZ:NUMBER in [1, 10000]".
  if (!range.empty()) o->description(o->get_description() + " (" + range + ")");
  o->check(CLI::Validator(
      [min, max, range](std::string& text) -> std::string {
        const std::optional<double> v = finite_number(text);
        if (!v) return "'" + text + "' is not a finite number";
        if (*v < min || *v > max) return "'" + text + "' is not " + range;
        return "";
      },
      ""));
  return *this;
}

CommandLine& CommandLine::epilog(std::string text) {
  app_->footer(std::move(text));
  return *this;
}

const CommandLine::Entry& CommandLine::at(std::string_view name) const {
  for (const Entry& e : entries_) {
    if (e.name == name) return e;
  }
  throw std::logic_error("CommandLine: no option " + std::string(name) + " declared");
}

void CommandLine::parse_or_throw(int argc, const char* const* argv) {
  help_ = false;
  try {
    app_->parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    help_ = true;
    return;
  } catch (const CLI::ParseError& e) {
    throw std::invalid_argument(e.what());
  }
  for (Entry& e : entries_) {
    e.values = e.option->count() > 0 ? e.option->reduced_results() : e.defaults;
  }
}

void CommandLine::parse(int argc, const char* const* argv) {
  try {
    parse_or_throw(argc, argv);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s: %s\nRun with --help for more information.\n", app_->get_name().c_str(), e.what());
    std::exit(exit_usage);
  }
  if (help_) {
    std::fputs(usage().c_str(), stdout);
    std::exit(0);
  }
}

const std::string& CommandLine::get(std::string_view name) const {
  const Entry& e = at(name);
  if (!e.single) throw std::logic_error("CommandLine::get: " + e.name + " is not a single-value option");
  return e.values.front();
}

const std::vector<std::string>& CommandLine::values(std::string_view name) const { return at(name).values; }

double CommandLine::number(std::string_view name, std::size_t index) const {
  const Entry& e = at(name);
  if (index >= e.values.size()) throw std::logic_error("CommandLine::number: index out of range");
  const std::optional<double> v = finite_number(e.values[index]);
  if (!v) throw std::invalid_argument(e.name + ": '" + e.values[index] + "' is not a finite number");
  return *v;
}

bool CommandLine::given(std::string_view name) const { return at(name).option->count() > 0; }

std::string CommandLine::usage() const { return app_->help(); }

}  // namespace amc::process
