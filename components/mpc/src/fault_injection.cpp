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

constexpr const char* kKnown = "nan-gains@T, stall@T:DURATION, crash@T, slow-solve@T:FACTOR";

struct KindInfo {
  std::string_view name;
  FaultKind kind;
  const char* second;  // the name of the value after ':', nullptr when there is none
};
constexpr KindInfo kKinds[] = {
    {"nan-gains", FaultKind::nan_gains, nullptr},
    {"stall", FaultKind::stall, "DURATION"},
    {"crash", FaultKind::crash, nullptr},
    {"slow-solve", FaultKind::slow_solve, "FACTOR"},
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
  needs += info->second ? " needs @T:" : " needs @T";
  if (info->second) needs += info->second;
  if (at == std::string_view::npos) fail(spec, needs);
  const std::string_view rest = spec.substr(at + 1);
  const auto colon = rest.find(':');
  if (info->second && colon == std::string_view::npos) fail(spec, needs);
  if (!info->second && colon != std::string_view::npos) fail(spec, needs + ", nothing after T");

  Fault f;
  f.kind = info->kind;
  if (!parse_number(rest.substr(0, colon), f.at_s) || f.at_s < 0.0) {
    fail(spec, "T must be a number of seconds >= 0");
  }
  if (info->second) {
    double v = 0.0;
    const bool number = parse_number(rest.substr(colon + 1), v);
    if (f.kind == FaultKind::stall) {
      if (!number || !(v > 0.0)) fail(spec, "DURATION must be a number of seconds > 0");
      f.duration_s = v;
    } else {
      if (!number || !(v >= 1.0)) fail(spec, "FACTOR must be a number >= 1");
      f.factor = v;
    }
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
  s += number(f.at_s);
  if (f.kind == FaultKind::stall) {
    s += ":";
    s += number(f.duration_s);
  } else if (f.kind == FaultKind::slow_solve) {
    s += ":";
    s += number(f.factor);
  }
  return s;
}

const char* fault_injection_help() {
  return "fault injection (off unless --inject is given; T in s after the loop starts):\n"
         "  nan-gains@T          from T on, every published schedule's gains are NaN (continuously)\n"
         "  stall@T:DURATION     at T, stop for DURATION s: no solve, no shared-memory heartbeat, no status\n"
         "  crash@T              at T, abort(): dies with SIGABRT, no cleanup (the segment stays)\n"
         "  slow-solve@T:FACTOR  from T on, each solve takes FACTOR times as long (sleeps the rest)";
}

FaultSchedule::FaultSchedule(std::vector<Fault> faults)
    : faults_(std::move(faults)), reported_(faults_.size(), false), stalled_(faults_.size(), false) {}

void FaultSchedule::fired(double t, std::vector<int>& out) {
  out.clear();
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (!reported_[i] && t >= faults_[i].at_s) {
      reported_[i] = true;
      out.push_back(static_cast<int>(i));
    }
  }
}

bool FaultSchedule::nan_gains(double t) const {
  for (const Fault& f : faults_) {
    if (f.kind == FaultKind::nan_gains && t >= f.at_s) return true;
  }
  return false;
}

bool FaultSchedule::crash(double t) const {
  for (const Fault& f : faults_) {
    if (f.kind == FaultKind::crash && t >= f.at_s) return true;
  }
  return false;
}

double FaultSchedule::take_stall(double t) {
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    if (faults_[i].kind == FaultKind::stall && !stalled_[i] && t >= faults_[i].at_s) {
      stalled_[i] = true;
      return faults_[i].at_s + faults_[i].duration_s;
    }
  }
  return -1.0;
}

double FaultSchedule::slow_factor(double t) const {
  double factor = 1.0;
  for (const Fault& f : faults_) {
    if (f.kind == FaultKind::slow_solve && t >= f.at_s) factor *= f.factor;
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
