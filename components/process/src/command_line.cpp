#include "amc/process/command_line.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace amc::process {

CommandLine::CommandLine(std::string program, std::string summary)
    : program_(std::move(program)), summary_(std::move(summary)) {}

CommandLine& CommandLine::option(std::string name, std::string metavar, std::string help,
                                 std::optional<std::string> default_value) {
  Entry e{std::move(name), std::move(metavar), std::move(help), 1, !default_value.has_value(), false, false, {}, false};
  if (default_value) e.values.push_back(*default_value);
  entries_.push_back(std::move(e));
  return *this;
}

CommandLine& CommandLine::option_n(std::string name, int count, std::string metavar, std::string help,
                                   std::vector<std::string> default_values) {
  if (count < 1 || default_values.size() != static_cast<std::size_t>(count)) {
    throw std::logic_error("CommandLine::option_n: " + name + " needs count >= 1 and that many defaults");
  }
  entries_.push_back(Entry{std::move(name), std::move(metavar), std::move(help), count, false, false, false,
                           std::move(default_values), false});
  return *this;
}

CommandLine& CommandLine::option_repeated(std::string name, std::string metavar, std::string help) {
  entries_.push_back(Entry{std::move(name), std::move(metavar), std::move(help), 1, false, true, false, {}, false});
  return *this;
}

CommandLine& CommandLine::flag(std::string name, std::string help) {
  entries_.push_back(Entry{std::move(name), "", std::move(help), 0, false, false, false, {}, false});
  return *this;
}

CommandLine& CommandLine::positional(std::string name, std::string help) {
  if (name.starts_with("-")) throw std::logic_error("CommandLine::positional: " + name + " looks like an option");
  entries_.push_back(Entry{std::move(name), "", std::move(help), 1, true, false, true, {}, false});
  return *this;
}

CommandLine& CommandLine::epilog(std::string text) {
  epilog_ = std::move(text);
  return *this;
}

CommandLine::Entry* CommandLine::find(std::string_view name) {
  for (Entry& e : entries_) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

const CommandLine::Entry& CommandLine::at(std::string_view name) const {
  for (const Entry& e : entries_) {
    if (e.name == name) return e;
  }
  throw std::logic_error("CommandLine: no option " + std::string(name) + " declared");
}

void CommandLine::parse_or_throw(int argc, const char* const* argv) {
  for (int i = 1; i < argc; ++i) {
    std::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      help_ = true;
      return;
    }
    std::string_view inline_value;
    bool has_inline = false;
    if (const auto eq = arg.find('='); arg.starts_with("--") && eq != std::string_view::npos) {
      inline_value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      has_inline = true;
    }
    if (!arg.starts_with("-")) {
      Entry* p = nullptr;
      for (Entry& c : entries_) {
        if (c.positional && !c.given) {
          p = &c;
          break;
        }
      }
      if (!p) throw std::invalid_argument("unexpected argument '" + std::string(argv[i]) + "'");
      p->values.assign(1, std::string(arg));
      p->given = true;
      continue;
    }
    Entry* e = find(arg);
    if (!e || e->positional) throw std::invalid_argument("unknown argument '" + std::string(argv[i]) + "'");
    if (e->count == 0) {
      if (has_inline) throw std::invalid_argument(e->name + " takes no value");
      e->given = true;
      continue;
    }
    if (!e->repeated) e->values.clear();  // the last one given counts
    if (has_inline) {
      if (e->count != 1) throw std::invalid_argument(e->name + " takes " + std::to_string(e->count) + " values");
      e->values.emplace_back(inline_value);
    } else {
      for (int k = 0; k < e->count; ++k) {
        if (i + 1 >= argc) {
          throw std::invalid_argument("missing value for " + e->name + " (" + e->metavar + ")");
        }
        e->values.emplace_back(argv[++i]);
      }
    }
    e->given = true;
  }
  for (const Entry& e : entries_) {
    if (e.required && !e.given) {
      throw std::invalid_argument("missing required " + e.name + (e.metavar.empty() ? "" : " " + e.metavar));
    }
  }
}

void CommandLine::parse(int argc, const char* const* argv) {
  try {
    parse_or_throw(argc, argv);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s: %s\n%s", program_.c_str(), e.what(), usage().c_str());
    std::exit(exit_usage);
  }
  if (help_) {
    std::fputs(usage().c_str(), stdout);
    std::exit(0);
  }
}

const std::string& CommandLine::get(std::string_view name) const {
  const Entry& e = at(name);
  if (e.count != 1 || e.repeated) {
    throw std::logic_error("CommandLine::get: " + e.name + " is not a single-value option");
  }
  return e.values.front();
}

const std::vector<std::string>& CommandLine::values(std::string_view name) const { return at(name).values; }

double CommandLine::number(std::string_view name, std::size_t index) const {
  const Entry& e = at(name);
  if (index >= e.values.size()) throw std::logic_error("CommandLine::number: index out of range");
  const std::string& text = e.values[index];
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) {
    throw std::invalid_argument(e.name + ": '" + text + "' is not a finite number");
  }
  return v;
}

bool CommandLine::given(std::string_view name) const { return at(name).given; }

std::string CommandLine::usage() const {
  std::string u = "usage: " + program_;
  for (const Entry& e : entries_) {
    std::string part = e.name;
    if (e.count > 0 && !e.positional) part += " " + e.metavar;  // option_n: the metavar names all values ("X Y")
    u += e.required ? " " + part : " [" + part + "]";
    if (e.repeated) u += "...";
  }
  u += "\n" + summary_ + "\n\n";
  for (const Entry& e : entries_) {
    std::string left = "  " + e.name + (e.metavar.empty() ? "" : " " + e.metavar);
    if (left.size() < 24) left.resize(24, ' ');
    else left += "  ";
    u += left + e.help;
    if (e.count > 0 && !e.required && !e.values.empty()) {
      std::string d;
      for (const std::string& v : e.values) d += (d.empty() ? "" : " ") + v;
      if (!d.empty()) u += " (default: " + d + ")";
    }
    if (e.required) u += " (required)";
    u += "\n";
  }
  u += "  --help                this text\n";
  if (!epilog_.empty()) u += "\n" + epilog_ + (epilog_.ends_with('\n') ? "" : "\n");
  return u;
}

}  // namespace amc::process
