#include "amc/mpc/fault_injection.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <utility>

namespace amc::mpc {

namespace {

constexpr const char* kKnown =
    "nan-gains@T[:DURATION], stall@T:DURATION, crash@T, slow-solve@T:FACTOR[:DURATION]";

struct KindInfo {
  std::string_view name;
  FaultKind kind;
  const char* needs;  // after the '@', for the message of a spec that lacks it
  int min_values, max_values;  // after T, separated by ':'
};
constexpr KindInfo kKinds[] = {
    {"nan-gains", FaultKind::nan_gains, "@T[:DURATION]", 0, 1},
    {"stall", FaultKind::stall, "@T:DURATION", 1, 1},
    {"crash", FaultKind::crash, "@T", 0, 0},
    {"slow-solve", FaultKind::slow_solve, "@T:FACTOR[:DURATION]", 1, 2},
};

[[noreturn]] void fail(std::string_view spec, const std::string& what) {
  std::string m(spec);
  m += ": ";
  m += what;
  throw std::invalid_argument(m);
}

bool parse_number(std::string_view text, double& out) {
  const std::string s(text);
  char* end = nullptr;
  errno = 0;
  out = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && errno != ERANGE && std::isfinite(out);
}

std::vector<std::string_view> split(std::string_view text, char sep) {
  std::vector<std::string_view> parts;
  std::size_t begin = 0;
  while (true) {
    const auto at = text.find(sep, begin);
    parts.push_back(text.substr(begin, at == std::string_view::npos ? at : at - begin));
    if (at == std::string_view::npos) return parts;
    begin = at + 1;
  }
}

Fault parse_one(std::string_view spec) {
  const auto at = spec.find('@');
  const std::string_view name = spec.substr(0, at);
  const KindInfo* info = nullptr;
  for (const KindInfo& k : kKinds) {
    if (k.name == name) info = &k;
  }
  if (!info) {
    std::string m = "unknown injection '";
    m += name;
    m += "' (known: ";
    m += kKnown;
    m += ")";
    fail(spec, m);
  }
  std::string needs(info->name);
  needs += " needs ";
  needs += info->needs;
  if (at == std::string_view::npos) fail(spec, needs);
  const std::vector<std::string_view> parts = split(spec.substr(at + 1), ':');
  const int values = static_cast<int>(parts.size()) - 1;
  if (values < info->min_values) fail(spec, needs);
  if (values > info->max_values) fail(spec, info->max_values == 0 ? needs + ", nothing after T" : needs);

  Fault f;
  f.kind = info->kind;
  if (parts[0] == "usr1" || parts[0] == "usr2") {
    f.trigger = parts[0] == "usr1" ? FaultTrigger::usr1 : FaultTrigger::usr2;
  } else if (!parse_number(parts[0], f.at_s) || f.at_s < 0.0) {
    fail(spec, "T must be a number of seconds >= 0, or usr1 or usr2");
  }
  auto duration = [&](std::string_view text) {
    double v = 0.0;
    if (!parse_number(text, v) || !(v > 0.0)) fail(spec, "DURATION must be a number of seconds > 0");
    f.duration_s = v;
  };
  if (f.kind == FaultKind::stall || (f.kind == FaultKind::nan_gains && values == 1)) duration(parts[1]);
  if (f.kind == FaultKind::slow_solve) {
    double v = 0.0;
    if (!parse_number(parts[1], v) || !(v >= 1.0)) fail(spec, "FACTOR must be a number >= 1");
    f.factor = v;
    if (values == 2) duration(parts[2]);
  }
  // A signal may come many times: what it starts must end by itself.
  if (f.trigger != FaultTrigger::time && f.duration_s == 0.0 && f.kind != FaultKind::crash) {
    fail(spec, "a fault armed by a signal needs a DURATION");
  }
  return f;
}

}  // namespace

const char* to_string(FaultKind kind) {
  switch (kind) {
    case FaultKind::nan_gains: return "nan-gains";
    case FaultKind::stall: return "stall";
    case FaultKind::crash: return "crash";
    case FaultKind::slow_solve: return "slow-solve";
  }
  return "unknown";
}

std::vector<Fault> parse_faults(std::string_view specs) {
  std::vector<Fault> out;
  std::size_t begin = 0;
  while (true) {
    const auto comma = specs.find(',', begin);
    const std::string_view one = specs.substr(begin, comma == std::string_view::npos ? comma : comma - begin);
    if (one.empty()) {
      std::string m = "empty injection in '";
      m += specs;
      m += "'";
      throw std::invalid_argument(m);
    }
    out.push_back(parse_one(one));
    if (comma == std::string_view::npos) break;
    begin = comma + 1;
  }
  return out;
}

std::vector<Fault> parse_faults(const std::vector<std::string>& specs) {
  std::vector<Fault> out;
  for (const std::string& s : specs) {
    for (const Fault& f : parse_faults(std::string_view(s))) out.push_back(f);
  }
  return out;
}

std::string describe(const Fault& f) {
  auto number = [](double v) {
    std::string s = std::to_string(v);  // fixed 6 decimals; trim the zeros
    s.erase(s.find_last_not_of('0') + 1);
    if (s.ends_with('.')) s.pop_back();
    return s;
  };
  std::string s = to_string(f.kind);
  s += "@";
  switch (f.trigger) {
    case FaultTrigger::time: s += number(f.at_s); break;
    case FaultTrigger::usr1: s += "usr1"; break;
    case FaultTrigger::usr2: s += "usr2"; break;
  }
  if (f.kind == FaultKind::slow_solve) {
    s += ":";
    s += number(f.factor);
  }
  if (f.duration_s > 0.0) {
    s += ":";
    s += number(f.duration_s);
  }
  return s;
}

const char* fault_injection_help() {
  return "fault injection (off unless --inject is given; T in s after the loop starts, or usr1 / usr2: at each\n"
         "SIGUSR1 / SIGUSR2, when nan-gains and slow-solve need a DURATION):\n"
         "  nan-gains@T[:DURATION]          from T on (for DURATION s), every published schedule's gains are NaN\n"
         "  stall@T:DURATION                at T, stop for DURATION s: no solve, no shared-memory heartbeat, no status\n"
         "  crash@T                         at T, abort(): dies with SIGABRT, no cleanup (the segment stays)\n"
         "  slow-solve@T:FACTOR[:DURATION]  from T on (for DURATION s), each solve takes FACTOR times as long";
}

FaultSchedule::FaultSchedule(std::vector<Fault> faults)
    : faults_(std::move(faults)), reported_(faults_.size(), false), stalled_(faults_.size(), false) {
  start_.reserve(faults_.size());
  for (const Fault& f : faults_) {
    start_.push_back(f.trigger == FaultTrigger::time ? f.at_s : std::numeric_limits<double>::infinity());
  }
}

bool FaultSchedule::uses(FaultTrigger signal) const {
  return std::any_of(faults_.begin(), faults_.end(), [&](const Fault& f) { return f.trigger == signal; });
}

void FaultSchedule::trigger(FaultTrigger signal, double t) {
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (signal == FaultTrigger::time || faults_[i].trigger != signal) continue;
    start_[i] = t;
    reported_[i] = false;
    stalled_[i] = false;
  }
}

bool FaultSchedule::active(std::size_t i, double t) const {
  return t >= start_[i] && (faults_[i].duration_s <= 0.0 || t < start_[i] + faults_[i].duration_s);
}

void FaultSchedule::fired(double t, std::vector<int>& out) {
  out.clear();
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (!reported_[i] && t >= start_[i]) {
      reported_[i] = true;
      out.push_back(static_cast<int>(i));
    }
  }
}

bool FaultSchedule::nan_gains(double t) const {
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (faults_[i].kind == FaultKind::nan_gains && active(i, t)) return true;
  }
  return false;
}

bool FaultSchedule::crash(double t) const {
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (faults_[i].kind == FaultKind::crash && t >= start_[i]) return true;
  }
  return false;
}

double FaultSchedule::take_stall(double t) {
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (faults_[i].kind == FaultKind::stall && !stalled_[i] && t >= start_[i]) {
      stalled_[i] = true;
      return start_[i] + faults_[i].duration_s;
    }
  }
  return -1.0;
}

double FaultSchedule::slow_factor(double t) const {
  double factor = 1.0;
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (faults_[i].kind == FaultKind::slow_solve && active(i, t)) factor *= faults_[i].factor;
  }
  return factor;
}

FaultInjector::FaultInjector(std::vector<Fault> faults, std::size_t gains_size)
    : schedule_(std::move(faults)) {
  // Only when asked for: a schedule's gains are many values.
  if (!schedule_.empty()) nan_.assign(gains_size, std::numeric_limits<double>::quiet_NaN());
}

std::vector<std::string> FaultInjector::armed() const {
  std::vector<std::string> lines;
  for (const Fault& f : schedule_.faults()) lines.push_back("fault injection armed: " + describe(f));
  return lines;
}

std::vector<std::string> FaultInjector::announce(double t) {
  std::vector<std::string> lines;
  schedule_.fired(t, fired_);
  for (const int i : fired_) {
    lines.push_back("*** FAULT INJECTED: " + describe(schedule_.faults()[static_cast<std::size_t>(i)]) + " ***");
  }
  return lines;
}

double FaultInjector::take_stall(double t) {
  const double end = schedule_.take_stall(t);
  return end < 0.0 ? -1.0 : std::max(0.0, end - t);
}

std::uint64_t FaultInjector::extra_solve_ns(double t, std::uint64_t solve_ns) const {
  const double factor = schedule_.slow_factor(t);
  return factor > 1.0 ? static_cast<std::uint64_t>((factor - 1.0) * static_cast<double>(solve_ns)) : 0;
}

}  // namespace amc::mpc
