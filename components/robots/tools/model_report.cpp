#include "model_report.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <system_error>

#include <nlohmann/json.hpp>

#include "amc/robots/registry.hpp"

namespace amc::model_tool {

namespace {

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  va_list again;
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, fmt, args);
  va_end(args);
  std::string text(n > 0 ? static_cast<std::size_t>(n) : 0, '\0');
  if (n > 0) std::vsnprintf(text.data(), text.size() + 1, fmt, again);
  va_end(again);
  return text;
}

// "text" for messages. Appended piecewise: GCC 12 warns falsely (-Wrestrict)
// on "\"" + std::string in optimized builds.
std::string quote(std::string_view text) {
  std::string q;
  q.reserve(text.size() + 2);
  q += '"';
  q += text;
  q += '"';
  return q;
}

int text_width(std::span<const std::string_view> texts, int at_least) {
  std::size_t w = static_cast<std::size_t>(at_least);
  for (const std::string_view t : texts) w = std::max(w, t.size());
  return static_cast<int>(w);
}

// The unit of a quantity's time derivative: "rad" -> "rad/s", "m/s" -> "m/s^2", "m/s^2" -> "m/s^3".
std::string rate_unit(std::string_view unit) {
  if (unit.empty()) return "1/s";
  if (unit.ends_with("/s")) return std::string(unit) + "^2";
  const std::size_t power = unit.rfind("/s^");
  if (power != std::string_view::npos) {
    int k = 0;
    const char* digits = unit.data() + power + 3;
    const auto [end, error] = std::from_chars(digits, unit.data() + unit.size(), k);
    if (error == std::errc() && end == unit.data() + unit.size()) {
      return std::string(unit.substr(0, power)) + "/s^" + std::to_string(k + 1);
    }
  }
  return std::string(unit) + "/s";
}

// A comma-separated list of finite doubles (see parse_vector).
std::vector<double> parse_list(const std::string& option, const std::string& text) {
  std::vector<double> values;
  std::size_t start = 0;
  for (int item = 1;; ++item) {
    const std::size_t comma = text.find(',', start);
    std::string_view token = std::string_view(text).substr(start, comma == std::string::npos ? std::string::npos
                                                                                             : comma - start);
    while (!token.empty() && (token.front() == ' ' || token.front() == '\t')) token.remove_prefix(1);
    while (!token.empty() && (token.back() == ' ' || token.back() == '\t')) token.remove_suffix(1);
    const std::string at = option + ": item " + std::to_string(item);
    if (token.empty()) throw UsageError(at + " is empty");
    std::string_view digits = token;
    // from_chars takes '-' but not '+'; allow one '+' in front of an unsigned number.
    if (digits.front() == '+' && digits.size() > 1 && digits[1] != '+' && digits[1] != '-') digits.remove_prefix(1);
    double value = 0.0;
    const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (error == std::errc::result_out_of_range) {
      throw UsageError(at + " " + quote(token) + " is out of the range of a double");
    }
    if (error != std::errc() || end != digits.data() + digits.size()) {
      throw UsageError(at + " " + quote(token) + " is not a number");
    }
    if (!std::isfinite(value)) throw UsageError(at + " " + quote(token) + " is not finite");
    values.push_back(value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return values;
}

// nlohmann writes a double as the shortest text that reads back to it.
using Json = nlohmann::ordered_json;

Json json_vector(const Eigen::VectorXd& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

Json json_matrix(const Eigen::MatrixXd& m) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) a.push_back(json_vector(m.row(i).transpose()));
  return a;
}

template <class Derived>
void require_finite(const Eigen::MatrixBase<Derived>& m, const char* name) {
  if (!m.allFinite()) {
    throw EvaluationError(std::string(name) +
                          " has non-finite entries at this point, which JSON cannot carry "
                          "(run without --json to see them)");
  }
}

void require_finite(const Evaluation& e) {
  require_finite(e.xdot, "xdot");
  require_finite(e.A, "A");
  require_finite(e.B, "B");
}

// Matrices print " %10.4g" (wider for longer column names): four significant
// digits fit a 10-wide field with sign and exponent, so the columns stay
// aligned; --json has every digit.
void plain_matrix(std::string& out, const std::string& title, const Eigen::MatrixXd& m, const RobotSignals& robot,
                  std::span<const std::string_view> columns) {
  const int row_width = text_width(robot.state_names, 9), column_width = text_width(columns, 10);
  out += title;
  out += format("\n  %*s", row_width + 5, "");
  for (const std::string_view c : columns) out += format(" %*.*s", column_width, static_cast<int>(c.size()), c.data());
  out += '\n';
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    const std::string_view name = robot.state_names[static_cast<std::size_t>(i)];
    out += format("  d/dt %-*.*s", row_width, static_cast<int>(name.size()), name.data());
    for (Eigen::Index j = 0; j < m.cols(); ++j) out += format(" %*.4g", column_width, m(i, j));
    out += '\n';
  }
}

void plain_jacobians(std::string& out, const RobotSignals& robot, const Evaluation& e) {
  const int nx = static_cast<int>(e.A.rows()), nu = static_cast<int>(e.B.cols());
  out += "\n";
  plain_matrix(out,
               format("A = df/dx (%d x %d): row = d/dt of a state, column = the state it is "
                      "differentiated by; SI units (1/s, 1/s^2, ...)",
                      nx, nx),
               e.A, robot, robot.state_names);
  out += "\n";
  plain_matrix(out, format("B = df/du (%d x %d): column = the input; units of xdot per unit input", nx, nu), e.B,
               robot, robot.input_names);
}

std::string tuple(const Eigen::VectorXd& v) {
  std::string t = "(";
  for (Eigen::Index i = 0; i < v.size(); ++i) t += format(i == 0 ? "%g" : ", %g", v(i));
  return t + ")";
}

template <robots::Robot... Rs>
std::vector<RobotSignals> signals_of_list(robots::RobotList<Rs...>) {
  return {signals_of<Rs>()...};
}

// "  --x (10): a [rad], b [rad/s], ..." wrapped below 100 columns.
std::string signal_help(const char* option, std::span<const std::string_view> names,
                        std::span<const std::string_view> units) {
  const std::string head = format("    %s (%zu): ", option, names.size());
  std::string text = head, line;
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::string item(names[i]);
    item.append(" [").append(units[i]).append(i + 1 < names.size() ? "]," : "]");
    if (!line.empty() && head.size() + line.size() + 1 + item.size() > 100) {
      text += line + "\n" + std::string(head.size(), ' ');
      line.clear();
    }
    line += (line.empty() ? "" : " ") + item;
  }
  return text + line + "\n";
}

}  // namespace

Eigen::VectorXd parse_vector(const std::string& option, const std::string& text, int count, const std::string& what) {
  const std::vector<double> values = parse_list(option, text);
  if (values.size() != static_cast<std::size_t>(count)) {
    throw UsageError(option + ": expected " + std::to_string(count) + " values (" + what + "), got " +
                     std::to_string(values.size()));
  }
  return Eigen::Map<const Eigen::VectorXd>(values.data(), count);
}

std::string name_list(std::span<const std::string_view> names) {
  std::string list;
  for (const std::string_view n : names) {
    if (!list.empty()) list += ',';
    list += n;
  }
  return list;
}

std::vector<std::complex<double>> sorted_eigenvalues(std::span<const std::complex<double>> lambda) {
  std::vector<std::complex<double>> sorted(lambda.begin(), lambda.end());
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });
  return sorted;
}

// Everything goes into one string that main writes at the end, so an error
// never leaves half a report on stdout.
std::string eval_report(const RobotSignals& robot, const std::string& robot_file, const Evaluation& e, bool json) {
  if (json) {
    require_finite(e);
    return Json{{"xdot", json_vector(e.xdot)}, {"A", json_matrix(e.A)}, {"B", json_matrix(e.B)}}.dump() + "\n";
  }
  std::string out = format("%s model from %s: nx = %d, nu = %d, continuous time xdot = f(x, u)\n\n",
                           std::string(robot.kind).c_str(), robot_file.c_str(), static_cast<int>(e.x.size()),
                           static_cast<int>(e.u.size()));
  const int name_width = text_width(robot.state_names, 10), unit_width = text_width(robot.state_units, 7);
  out += format("  %-*s %15s %-*s  %15s\n", name_width, "state", "x", unit_width, "", "xdot = f(x, u)");
  for (std::size_t i = 0; i < robot.state_names.size(); ++i) {
    const std::string_view name = robot.state_names[i], unit = robot.state_units[i];
    const auto k = static_cast<Eigen::Index>(i);
    out += format("  %-*.*s %15.8g %-*.*s  %15.8g %s\n", name_width, static_cast<int>(name.size()), name.data(), e.x(k),
                  unit_width, static_cast<int>(unit.size()), unit.data(), e.xdot(k), rate_unit(unit).c_str());
  }
  const int input_width = text_width(robot.input_names, 10);
  out += format("\n  %-*s %15s\n", input_width, "input", "u");
  for (std::size_t i = 0; i < robot.input_names.size(); ++i) {
    const std::string_view name = robot.input_names[i], unit = robot.input_units[i];
    out += format("  %-*.*s %15.8g %.*s\n", input_width, static_cast<int>(name.size()), name.data(),
                  e.u(static_cast<Eigen::Index>(i)), static_cast<int>(unit.size()), unit.data());
  }
  plain_jacobians(out, robot, e);
  return out;
}

std::string linearize_report(const RobotSignals& robot, const std::string& robot_file, const Evaluation& e,
                             const LinearAnalysis& a, bool json) {
  const int nx = static_cast<int>(e.x.size());
  const int rank = a.controllability.rank;
  const double ratio = a.controllability.singular_value_ratio;
  if (json) {
    require_finite(e);
    Json eigenvalues = Json::array();
    for (const std::complex<double>& l : a.eigenvalues) eigenvalues.push_back({l.real(), l.imag()});
    return Json{{"x", json_vector(e.x)},
                {"u", json_vector(e.u)},
                {"xdot", json_vector(e.xdot)},
                {"A", json_matrix(e.A)},
                {"B", json_matrix(e.B)},
                {"eigenvalues", std::move(eigenvalues)},
                {"controllability_rank", rank},
                {"rank_tolerance", kRankTolerance},
                {"singular_value_ratio", ratio}}
               .dump() +
           "\n";
  }
  std::string out = format("%s model from %s: linearization at its goal state with its equilibrium input\n",
                           std::string(robot.kind).c_str(), robot_file.c_str());
  out += format("  x = %s, u = %s\n", tuple(e.x).c_str(), tuple(e.u).c_str());
  out += format("  max |f(x, u)| = %.3g (equilibrium residual)\n", e.xdot.cwiseAbs().maxCoeff());
  plain_jacobians(out, robot, e);
  out += "\neigenvalues of A (1/s), by real part:\n";
  for (const auto& l : a.eigenvalues) {
    if (l.imag() == 0.0) out += format("  %+14.6g\n", l.real());
    else out += format("  %+14.6g %+.6gi\n", l.real(), l.imag());
  }
  out += format("\ncontrollability: rank [B AB ... A^%d B] = %d of %d (%s)\n", nx - 1, rank, nx,
                rank == nx ? "controllable" : "NOT controllable");
  out += format("  columns scaled to unit norm; rank counts singular values > %g x the largest\n", kRankTolerance);
  out += format("  smallest/largest singular value = %.3g\n", ratio);
  return out;
}

std::string tool_help() {
  const auto& kinds = robots::RegisteredRobots::kinds;
  std::string tables;
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    tables += i == 0 ? "" : (i + 1 == kinds.size() ? " or " : ", ");
    tables.append("[").append(kinds[i]).append("]");  // piecewise: see quote()
  }
  return "usage: amc-model COMMAND [OPTIONS]\n"
         "Evaluate a robot model from its robot file (config/robots/*.toml); the file's\n"
         "table, " + tables + ", picks the robot and with it the dimensions.\n"
         "\n"
         "commands:\n"
         "  eval       xdot = f(x, u) and the exact continuous-time Jacobians A = df/dx, B = df/du\n"
         "  linearize  A and B at the robot's goal state and equilibrium input, eigenvalues of A,\n"
         "             controllability rank\n"
         "\n"
         "'amc-model COMMAND --help' lists a command's options.\n"
         "exit status: 0 done; 1 non-finite results with --json (JSON has no inf/nan);\n"
         "             2 bad usage or input (one line 'amc-model: ...' on stderr)\n";
}

std::string eval_epilog() {
  std::string text = "The state and input of each robot, in order [unit]:\n";
  for (const RobotSignals& r : signals_of_list(robots::RegisteredRobots{})) {
    text += "  " + std::string(r.kind) + "\n";
    text += signal_help("--x", r.state_names, r.state_units);
    text += signal_help("--u", r.input_names, r.input_units);
  }
  return text +
         "Numbers are decimal or exponent notation and finite; spaces around items are\n"
         "ignored. Options may also be written --x=LIST.\n"
         "exit status: 0 done; 1 non-finite results with --json; 2 bad usage or input";
}

std::string linearize_epilog() {
  return format(
      "The rank counts singular values above %g times the largest, with every column\n"
      "scaled to unit norm first (the powers of A grow like |lambda|^k; scaling keeps the rank).\n"
      "exit status: 0 done; 1 non-finite results with --json; 2 bad usage or input",
      kRankTolerance);
}

}  // namespace amc::model_tool
