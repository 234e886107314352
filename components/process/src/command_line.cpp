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

// CLI11's usage line as it should read here: a positional of 1 to 3 values
// is "GOAL...", not "GOAL(1x)"; a subcommand is required, not
// "[SUBCOMMAND]" (CLI11 is told at most one: see subcommand()).
class Formatter final : public CLI::Formatter {
 public:
  std::string make_option_usage(const CLI::Option* opt) const override {
    if (opt->get_positional() && opt->get_expected_max() > opt->get_expected_min()) return opt->get_name() + "...";
    return CLI::Formatter::make_option_usage(opt);
  }
  std::string make_usage(const CLI::App* app, std::string name) const override {
    std::string usage = CLI::Formatter::make_usage(app, std::move(name));
    const std::string optional = " [SUBCOMMAND]";
    if (const std::size_t at = usage.rfind(optional); at != std::string::npos) usage.replace(at, optional.size(), " SUBCOMMAND");
    return usage;
  }
};

}  // namespace

CommandLine::CommandLine(std::string program, std::string summary)
    : owned_app_(std::make_unique<CLI::App>(std::move(summary), std::move(program))), app_(owned_app_.get()) {
  app_->formatter(std::make_shared<Formatter>());  // the subcommands take it over
}

CommandLine::CommandLine(CLI::App* subcommand) : app_(subcommand) {}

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

CommandLine& CommandLine::positional_n(std::string name, int min_count, int max_count, std::string help) {
  if (name.starts_with("-") || min_count < 1 || max_count < min_count) {
    throw std::logic_error("CommandLine::positional_n: " + name + " needs a name and 1 <= min_count <= max_count");
  }
  // allow_extra_args: without it CLI11 gives a positional its minimum count
  // of values and no more; the maximum is checked when the results are read.
  CLI::Option* o = app_->add_option(name, CLI::callback_t{}, help, false)
                       ->expected(min_count, max_count)
                       ->allow_extra_args()
                       ->required();
  return add(std::move(name), o, false, {});
}

CommandLine& CommandLine::numeric(double min, double max) { return check_range(min, max, false); }

CommandLine& CommandLine::numeric_above(double min, double max) { return check_range(min, max, true); }

CommandLine& CommandLine::check_range(double min, double max, bool min_excluded) {
  if (entries_.empty() || entries_.back().flag) {
    throw std::logic_error("CommandLine::numeric: no option with a value declared before it");
  }
  constexpr double unbounded = std::numeric_limits<double>::max();
  const bool low = min > -unbounded, high = max < unbounded;
  const std::string range = low && high ? "in " + std::string(min_excluded ? "(" : "[") + number_text(min) + ", " +
                                              number_text(max) + "]"
                            : low       ? (min_excluded ? "> " : ">= ") + number_text(min)
                            : high      ? "<= " + number_text(max)
                                        : "";
  CLI::Option* o = entries_.back().option;
  // The range in the help text, not as CLI11's validator description: that
  // would make the metavar "HZ:NUMBER in [1, 10000]".
  if (!range.empty()) o->description(o->get_description() + " (" + range + ")");
  o->check(CLI::Validator(
      [min, max, min_excluded, range](std::string& text) -> std::string {
        const std::optional<double> v = finite_number(text);
        if (!v) return "'" + text + "' is not a finite number";
        if (*v < min || *v > max || (min_excluded && *v == min)) return "'" + text + "' is not " + range;
        return "";
      },
      ""));
  return *this;
}

CommandLine& CommandLine::epilog(std::string text) {
  app_->footer(std::move(text));
  return *this;
}

CommandLine& CommandLine::subcommand(std::string name, std::string summary) {
  CLI::App* sub = app_->add_subcommand(std::move(name), std::move(summary));
  sub->fallthrough();  // this command line's options after the subcommand: "amc-ctl status --timeout 1"
  // At most one here; none at all is refused after parsing, so that CLI11
  // first names a word that is no subcommand ("not expected: frob").
  app_->require_subcommand(0, 1);
  subcommands_.push_back(std::unique_ptr<CommandLine>(new CommandLine(sub)));
  return *subcommands_.back();
}

std::string CommandLine::subcommand_given() const {
  const std::vector<CLI::App*> given = app_->get_subcommands();
  return given.empty() ? std::string() : given.front()->get_name();
}

const CommandLine& CommandLine::subcommand_named(std::string_view name) const {
  for (const auto& sub : subcommands_) {
    if (sub->app_->get_name() == name) return *sub;
  }
  throw std::logic_error("CommandLine: no subcommand " + std::string(name) + " declared");
}

std::string CommandLine::invoked_name() const {
  const CLI::App* app = app_;
  while (app->get_parent() != nullptr) app = app->get_parent();
  std::string name = app->get_name();
  for (std::vector<CLI::App*> given = app->get_subcommands(); !given.empty(); given = given.front()->get_subcommands()) {
    name += " " + given.front()->get_name();
  }
  return name;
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
    take_values();
  } catch (const CLI::CallForHelp&) {
    help_ = true;
    return;
  } catch (const CLI::ParseError& e) {
    throw std::invalid_argument(e.what());
  }
  if (!subcommands_.empty() && app_->get_subcommands().empty()) {
    std::string names;
    for (std::size_t i = 0; i < subcommands_.size(); ++i) {
      names += (i == 0 ? "" : i + 1 == subcommands_.size() ? " or " : ", ") + subcommands_[i]->app_->get_name();
    }
    throw std::invalid_argument("A subcommand is required: " + names);
  }
}

void CommandLine::take_values() {
  for (Entry& e : entries_) {
    e.values = e.option->count() > 0 ? e.option->reduced_results() : e.defaults;
  }
  for (const auto& sub : subcommands_) sub->take_values();
}

void CommandLine::parse(int argc, const char* const* argv) {
  try {
    parse_or_throw(argc, argv);
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
  if (help_) {
    std::fputs(usage().c_str(), stdout);
    std::exit(0);
  }
}

void CommandLine::fail(const std::string& what) const {
  const std::string name = invoked_name();
  std::fprintf(stderr, "%s: %s\nRun '%s --help' for more information.\n", name.c_str(), what.c_str(), name.c_str());
  std::exit(exit_usage);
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
