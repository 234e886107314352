// amc-model: look at a robot model through its parameter file.
//   amc-model eval --robot FILE --x LIST [--u LIST] [--json]
//       xdot = f(x, u) and the exact continuous-time Jacobians A = df/dx, B = df/du
//   amc-model linearize --robot FILE [--json]
//       A and B at the upright equilibrium, the eigenvalues of A, the controllability rank
// The robot file's top-level table ([ballbot] or [cartpole]) picks the model,
// and with it the dimensions and names. Exit status: 0 done, 1 the model gave
// non-finite numbers that --json cannot carry, 2 bad usage or input (one
// line "amc-model: ..." on stderr, nothing on stdout).
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <complex>
#include <cstdarg>
#include <cstdio>
#include <exception>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <variant>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "amc/config/error.hpp"
#include "amc/model/ballbot.hpp"
#include "amc/model/cartpole.hpp"
#include "amc/model/linear_analysis.hpp"
#include "amc/model/robot_file.hpp"

namespace {

using amc::model::BallbotModel;
using amc::model::CartPoleModel;

// Bad command line or bad input: exit status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// The model evaluated to something the requested output cannot represent: exit status 1.
struct EvaluationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Relative rank tolerance of the controllability matrix (columns scaled to
// unit norm): singular values below 1e-10 of the largest count as zero. The
// scaled matrix has entries of order one, so rounding leaves ~1e-15 in a
// truly rank-deficient direction (the ballbot restricted to tilt-plane
// torques, structurally unable to reach yaw, stays below 1e-12 in
// test_ballbot.cpp), while the shipped robots' smallest/largest ratios are
// 0.11 (Rezero) and 0.21 (cart-pole): 1e-10 leaves wide margins both ways.
constexpr double kRankTolerance = 1e-10;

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

// ---------------------------------------------------------------------------
// What the output calls each model's signals.

struct Signal {
  const char* name;
  const char* unit;       // of the value
  const char* rate_unit;  // of its time derivative (states only)
};

template <class Model>
struct Description;

template <>
struct Description<BallbotModel> {
  static constexpr const char* model = "ballbot";
  // BallbotModel::Index order; rates are the time derivatives of the angle before them.
  static constexpr std::array<Signal, 10> states{{{"theta_x", "rad", "rad/s"},
                                                  {"dtheta_x", "rad/s", "rad/s^2"},
                                                  {"theta_y", "rad", "rad/s"},
                                                  {"dtheta_y", "rad/s", "rad/s^2"},
                                                  {"theta_z", "rad", "rad/s"},
                                                  {"dtheta_z", "rad/s", "rad/s^2"},
                                                  {"phi_x", "rad", "rad/s"},
                                                  {"dphi_x", "rad/s", "rad/s^2"},
                                                  {"phi_y", "rad", "rad/s"},
                                                  {"dphi_y", "rad/s", "rad/s^2"}}};
  static constexpr std::array<Signal, 3> inputs{
      {{"tau_1", "N m", ""}, {"tau_2", "N m", ""}, {"tau_3", "N m", ""}}};
  static constexpr const char* upright_text = "x = 0, u = 0 (body upright, at rest)";
  static BallbotModel::State upright() { return BallbotModel::State::Zero(); }
};

template <>
struct Description<CartPoleModel> {
  static constexpr const char* model = "cart-pole";
  static constexpr std::array<Signal, 4> states{{{"p", "m", "m/s"},
                                                 {"dp", "m/s", "m/s^2"},
                                                 {"theta", "rad", "rad/s"},
                                                 {"dtheta", "rad/s", "rad/s^2"}}};
  static constexpr std::array<Signal, 1> inputs{{{"f", "N", ""}}};
  // theta = 0 hangs down in this model's convention (cartpole.hpp).
  static constexpr const char* upright_text = "x = (0, 0, pi, 0), u = 0 (pole upright, at rest)";
  static CartPoleModel::State upright() { return CartPoleModel::State(0.0, 0.0, std::numbers::pi, 0.0); }
};

template <class Model>
std::string signal_list(bool states) {
  using D = Description<Model>;
  std::string list;
  auto append = [&](const auto& signals) {
    for (const Signal& s : signals) {
      if (!list.empty()) list += ',';
      list += s.name;
    }
  };
  if (states) append(D::states); else append(D::inputs);
  return list;
}

// ---------------------------------------------------------------------------
// Command line.

struct Options {
  std::string command;
  std::optional<std::string> robot, x, u;
  bool json = false;
  bool help = false;
};

const char* const kToolHelp =
    "usage: amc-model COMMAND [OPTIONS]\n"
    "Evaluate a robot model from its parameter file (config/robots/*.toml); the file's\n"
    "table, [ballbot] or [cartpole], picks the model and with it the dimensions.\n"
    "\n"
    "commands:\n"
    "  eval       xdot = f(x, u) and the exact continuous-time Jacobians A = df/dx, B = df/du\n"
    "  linearize  A and B at the upright equilibrium, eigenvalues of A, controllability rank\n"
    "\n"
    "'amc-model COMMAND --help' lists a command's options.\n"
    "exit status: 0 done; 1 non-finite results with --json (JSON has no inf/nan);\n"
    "             2 bad usage or input (one line 'amc-model: ...' on stderr)\n";

std::string eval_help() {
  std::string h =
      "usage: amc-model eval --robot FILE --x LIST [--u LIST] [--json]\n"
      "Evaluate xdot = f(x, u), A = df/dx and B = df/du (continuous time, exact derivatives).\n"
      "\n"
      "  --robot FILE  robot parameter file ([ballbot] or [cartpole])\n"
      "  --x LIST      the state, comma-separated, in this order:\n";
  h += "                  ballbot   (10): " + signal_list<BallbotModel>(true) + "  (rad, rad/s)\n";
  h += "                  cart-pole  (4): " + signal_list<CartPoleModel>(true) +
       "  (m, m/s, rad, rad/s; theta = pi is upright)\n";
  h += "  --u LIST      the input; default all zero:\n";
  h += "                  ballbot    (3): " + signal_list<BallbotModel>(false) + "  (motor torques, N m)\n";
  h += "                  cart-pole  (1): " + signal_list<CartPoleModel>(false) + "  (force on the cart, N)\n";
  h += "  --json        print exactly {\"xdot\":[...],\"A\":[[...],...],\"B\":[[...],...]}\n"
       "                (row-major, A is nx x nx, B is nx x nu, numbers exact)\n"
       "\n"
       "Numbers are decimal or exponent notation and finite; spaces around items are\n"
       "ignored. Options may also be written --x=LIST.\n";
  return h;
}

const char* const kLinearizeHelp =
    "usage: amc-model linearize --robot FILE [--json]\n"
    "Linearize at the upright equilibrium (ballbot: x = 0, u = 0; cart-pole: theta = pi,\n"
    "the rest 0) and report A, B, the eigenvalues of A (1/s) and the rank of the\n"
    "controllability matrix [B AB ... A^(nx-1) B].\n"
    "\n"
    "  --robot FILE  robot parameter file ([ballbot] or [cartpole])\n"
    "  --json        print {\"x\",\"u\",\"xdot\",\"A\",\"B\",\"eigenvalues\":[[re,im],...],\n"
    "                \"controllability_rank\",\"rank_tolerance\",\"singular_value_ratio\"} (numbers exact)\n"
    "\n"
    "The rank counts singular values above 1e-10 times the largest, with every column\n"
    "scaled to unit norm first (the powers of A grow like |lambda|^k; scaling keeps the rank).\n";

Options parse_command_line(int argc, char** argv) {
  Options o;
  if (argc < 2) throw UsageError("missing command (eval or linearize; see amc-model --help)");
  const std::string_view first = argv[1];
  if (first == "--help" || first == "-h" || first == "help") {
    o.help = true;
    return o;
  }
  if (first != "eval" && first != "linearize") {
    throw UsageError("unknown command " + quote(first) + " (expected eval or linearize; see amc-model --help)");
  }
  o.command = first;
  const bool eval = o.command == "eval";
  for (int i = 2; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      o.help = true;
      return o;  // help wins over whatever else is on the line
    }
    if (arg.substr(0, 2) != "--") {
      throw UsageError(o.command + ": unexpected argument " + quote(arg));
    }
    const std::size_t eq = arg.find('=');
    const std::string name(arg.substr(0, eq));
    std::optional<std::string>* slot = nullptr;
    if (name == "--robot") slot = &o.robot;
    else if (eval && name == "--x") slot = &o.x;
    else if (eval && name == "--u") slot = &o.u;
    else if (name == "--json") {
      if (eq != std::string_view::npos) throw UsageError(o.command + ": --json takes no value");
      o.json = true;
      continue;
    } else {
      throw UsageError(o.command + ": unknown option " + name + " (see amc-model " + o.command + " --help)");
    }
    if (slot->has_value()) throw UsageError(o.command + ": " + name + " given twice");
    if (eq != std::string_view::npos) {
      *slot = std::string(arg.substr(eq + 1));
    } else {
      // The next word is the value even when it starts with '-': "--x -0.1,0,...".
      if (i + 1 >= argc) throw UsageError(o.command + ": " + name + " needs a value");
      *slot = std::string(argv[++i]);
    }
  }
  if (!o.robot) throw UsageError(o.command + ": missing --robot FILE");
  if (eval && !o.x) throw UsageError("eval: missing --x (the state, comma-separated)");
  return o;
}

// A comma-separated list of finite doubles. Strict: each item is one number
// (std::from_chars, so no locale, no hex, no trailing junk), optionally
// signed and surrounded by spaces; empty items are refused, not read as 0.
std::vector<double> parse_list(const std::string& option, const std::string& text) {
  std::vector<double> values;
  std::size_t start = 0;
  for (int item = 1;; ++item) {
    const std::size_t comma = text.find(',', start);
    std::string_view token = std::string_view(text).substr(start, comma == std::string::npos ? std::string::npos
                                                                                             : comma - start);
    while (!token.empty() && (token.front() == ' ' || token.front() == '\t')) token.remove_prefix(1);
    while (!token.empty() && (token.back() == ' ' || token.back() == '\t')) token.remove_suffix(1);
    const std::string quoted = quote(token);
    if (token.empty()) throw UsageError(option + ": item " + std::to_string(item) + " is empty");
    std::string_view digits = token;
    // from_chars takes '-' but not '+'; allow one '+' in front of an unsigned number.
    if (digits.front() == '+' && digits.size() > 1 && digits[1] != '+' && digits[1] != '-') digits.remove_prefix(1);
    double value = 0.0;
    const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (error == std::errc::result_out_of_range) {
      throw UsageError(option + ": item " + std::to_string(item) + " " + quoted + " is out of the range of a double");
    }
    if (error != std::errc() || end != digits.data() + digits.size()) {
      throw UsageError(option + ": item " + std::to_string(item) + " " + quoted + " is not a number");
    }
    if (!std::isfinite(value)) {
      throw UsageError(option + ": item " + std::to_string(item) + " " + quoted + " is not finite");
    }
    values.push_back(value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return values;
}

template <class Vector>
Vector parse_vector(const std::string& option, const std::string& text, const char* what) {
  const std::vector<double> values = parse_list(option, text);
  if (values.size() != static_cast<std::size_t>(Vector::RowsAtCompileTime)) {
    throw UsageError(option + ": expected " + std::to_string(Vector::RowsAtCompileTime) + " values (" + what +
                     "), got " + std::to_string(values.size()));
  }
  Vector v;
  for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = values[static_cast<std::size_t>(i)];
  return v;
}

// ---------------------------------------------------------------------------
// Output. Everything goes into one string that is written at the end, so an
// error never leaves half a report on stdout.

// nlohmann writes a double as the shortest text that reads back to it.
using Json = nlohmann::ordered_json;

template <class Derived>
Json json_vector(const Eigen::MatrixBase<Derived>& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

template <class Derived>
Json json_matrix(const Eigen::MatrixBase<Derived>& m) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) a.push_back(json_vector(m.row(i)));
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

// Matrices print " %10.4g": four significant digits fit a 10-wide field with
// sign and exponent, so the columns stay aligned; --json has every digit.
template <class Model, class Derived, std::size_t NC>
void plain_matrix(std::string& out, const char* title, const Eigen::MatrixBase<Derived>& m,
                  const std::array<Signal, NC>& columns) {
  using D = Description<Model>;
  out += title;
  out += format("\n  %-14s", "");
  for (const Signal& c : columns) out += format(" %10s", c.name);
  out += '\n';
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    out += format("  d/dt %-9s", D::states[static_cast<std::size_t>(i)].name);
    for (Eigen::Index j = 0; j < m.cols(); ++j) out += format(" %10.4g", m(i, j));
    out += '\n';
  }
}

template <class Model>
void plain_state_table(std::string& out, const typename Model::State& x, const typename Model::State& xdot) {
  using D = Description<Model>;
  out += format("  %-10s %15s %-7s  %15s\n", "state", "x", "", "xdot = f(x, u)");
  for (std::size_t i = 0; i < D::states.size(); ++i) {
    const Signal& s = D::states[i];
    const auto k = static_cast<Eigen::Index>(i);
    out += format("  %-10s %15.8g %-7s  %15.8g %s\n", s.name, x(k), s.unit, xdot(k), s.rate_unit);
  }
}

template <class Model>
void plain_input_table(std::string& out, const typename Model::Input& u) {
  using D = Description<Model>;
  out += format("  %-10s %15s\n", "input", "u");
  for (std::size_t i = 0; i < D::inputs.size(); ++i) {
    out += format("  %-10s %15.8g %s\n", D::inputs[i].name, u(static_cast<Eigen::Index>(i)), D::inputs[i].unit);
  }
}

template <class Model>
void plain_jacobians(std::string& out, const typename Model::StateMatrix& A, const typename Model::InputMatrix& B) {
  using D = Description<Model>;
  out += "\n";
  plain_matrix<Model>(out,
                      format("A = df/dx (%d x %d): row = d/dt of a state, column = the state it is "
                             "differentiated by; SI units (1/s, 1/s^2, ...)",
                             Model::nx, Model::nx)
                          .c_str(),
                      A, D::states);
  out += "\n";
  plain_matrix<Model>(out,
                      format("B = df/du (%d x %d): column = the input; units of xdot per unit input",
                             Model::nx, Model::nu)
                          .c_str(),
                      B, D::inputs);
}

// ---------------------------------------------------------------------------
// Commands.

template <class Model>
std::string run_eval(const Model& model, const std::string& robot, const Options& o) {
  using D = Description<Model>;
  const std::string what_x = std::string(D::model) + " state " + signal_list<Model>(true);
  const std::string what_u = std::string(D::model) + " input " + signal_list<Model>(false);
  const auto x = parse_vector<typename Model::State>("--x", *o.x, what_x.c_str());
  const typename Model::Input u =
      o.u ? parse_vector<typename Model::Input>("--u", *o.u, what_u.c_str()) : Model::Input::Zero().eval();
  typename Model::State xdot;
  typename Model::StateMatrix A;
  typename Model::InputMatrix B;
  model.jacobians(x, u, xdot, A, B);

  std::string out;
  if (o.json) {
    require_finite(xdot, "xdot");
    require_finite(A, "A");
    require_finite(B, "B");
    return Json{{"xdot", json_vector(xdot)}, {"A", json_matrix(A)}, {"B", json_matrix(B)}}.dump() + "\n";
  }
  out += format("%s model from %s: nx = %d, nu = %d, continuous time xdot = f(x, u)\n\n", D::model,
                robot.c_str(), Model::nx, Model::nu);
  plain_state_table<Model>(out, x, xdot);
  out += "\n";
  plain_input_table<Model>(out, u);
  plain_jacobians<Model>(out, A, B);
  return out;
}

template <class Model>
std::string run_linearize(const Model& model, const std::string& robot, const Options& o) {
  using D = Description<Model>;
  constexpr int nx = Model::nx, nu = Model::nu;
  const typename Model::State x = D::upright();
  const typename Model::Input u = Model::Input::Zero();
  typename Model::State xdot;
  typename Model::StateMatrix A;
  typename Model::InputMatrix B;
  model.jacobians(x, u, xdot, A, B);

  amc::model::Eigenvalues<nx> eigen;
  if (!amc::model::eigenvalues<nx>(A, eigen)) throw EvaluationError("the eigenvalue iteration did not converge");
  std::vector<std::complex<double>> lambda(eigen.data(), eigen.data() + nx);
  std::sort(lambda.begin(), lambda.end(), [](const auto& a, const auto& b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  });

  // [B AB ... A^(nx-1) B], every column scaled to unit norm.
  Eigen::Matrix<double, nx, nx * nu> C;
  typename Model::InputMatrix block = B;
  for (int k = 0; k < nx; ++k) {
    C.template middleCols<nu>(k * nu) = block;
    block = (A * block).eval();
  }
  for (int j = 0; j < nx * nu; ++j) {
    const double norm = C.col(j).norm();
    if (norm > 0.0) C.col(j) /= norm;  // an exactly zero column stays zero and adds no rank
  }
  const auto sigma = amc::model::singularValues<nx, nx * nu>(C);  // descending
  int rank = 0;
  for (Eigen::Index i = 0; i < sigma.size(); ++i) rank += sigma(i) > kRankTolerance * sigma(0) ? 1 : 0;
  const double ratio = sigma(0) > 0.0 ? sigma(sigma.size() - 1) / sigma(0) : 0.0;

  std::string out;
  if (o.json) {
    require_finite(xdot, "xdot");
    require_finite(A, "A");
    require_finite(B, "B");
    Json eigenvalues = Json::array();
    for (const std::complex<double>& l : lambda) eigenvalues.push_back({l.real(), l.imag()});
    return Json{{"x", json_vector(x)},
                {"u", json_vector(u)},
                {"xdot", json_vector(xdot)},
                {"A", json_matrix(A)},
                {"B", json_matrix(B)},
                {"eigenvalues", std::move(eigenvalues)},
                {"controllability_rank", rank},
                {"rank_tolerance", kRankTolerance},
                {"singular_value_ratio", ratio}}
               .dump() +
           "\n";
  }
  out += format("%s model from %s: linearization at the upright equilibrium\n", D::model, robot.c_str());
  out += format("  %s\n", D::upright_text);
  out += format("  max |f(x, u)| = %.3g (equilibrium residual)\n", xdot.cwiseAbs().maxCoeff());
  plain_jacobians<Model>(out, A, B);
  out += format("\neigenvalues of A (1/s), by real part:\n");
  for (const auto& l : lambda) {
    if (l.imag() == 0.0) out += format("  %+14.6g\n", l.real());
    else out += format("  %+14.6g %+.6gi\n", l.real(), l.imag());
  }
  out += format("\ncontrollability: rank [B AB ... A^%d B] = %d of %d (%s)\n", nx - 1, rank, nx,
                rank == nx ? "controllable" : "NOT controllable");
  out += format("  columns scaled to unit norm; rank counts singular values > %g x the largest\n", kRankTolerance);
  out += format("  smallest/largest singular value = %.3g\n", ratio);
  return out;
}

// One line, whatever the message holds (a parser's description could have a newline).
std::string one_line(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

int run(int argc, char** argv) {
  const Options o = parse_command_line(argc, argv);
  if (o.help) {
    const std::string text =
        o.command.empty() ? kToolHelp : (o.command == "eval" ? eval_help() : std::string(kLinearizeHelp));
    std::fputs(text.c_str(), stdout);
    return 0;
  }
  amc::model::RobotFile parameters;
  try {
    parameters = amc::model::load_robot_file(*o.robot);
  } catch (const amc::config::ConfigError& e) {
    throw UsageError(e.what());  // "file:line:column: key: problem" already says where
  }
  const std::string out = std::visit(
      [&](const auto& p) -> std::string {
        using P = std::decay_t<decltype(p)>;
        using Model = std::conditional_t<std::is_same_v<P, amc::model::BallbotParameters>, BallbotModel, CartPoleModel>;
        const Model model(p);
        return o.command == "eval" ? run_eval(model, *o.robot, o) : run_linearize(model, *o.robot, o);
      },
      parameters);
  std::fwrite(out.data(), 1, out.size(), stdout);
  return std::fflush(stdout) == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "amc-model: %s\n", one_line(e.what()).c_str());
    return 2;
  } catch (const EvaluationError& e) {
    std::fprintf(stderr, "amc-model: %s\n", one_line(e.what()).c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "amc-model: internal error: %s\n", one_line(e.what()).c_str());
    return 1;
  }
}
