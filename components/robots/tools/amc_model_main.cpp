// amc-model: look at a robot model through its robot file.
//   amc-model eval --robot FILE --x LIST [--u LIST] [--json]
//       xdot = f(x, u) and the exact continuous-time Jacobians A = df/dx, B = df/du
//   amc-model linearize --robot FILE [--json]
//       A and B at the robot's goal state and equilibrium input, the eigenvalues of A, the controllability rank
// The robot file's table picks the robot from the registry, and with it the
// dimensions and names. Exit status: 0 done, 1 the model gave non-finite
// numbers that --json cannot carry, 2 bad usage or input (one line
// "amc-model: ..." on stderr, nothing on stdout).
#include <algorithm>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "amc/config/error.hpp"
#include "amc/process/command_line.hpp"
#include "amc/robots/registry.hpp"
#include "model_report.hpp"

namespace {

using namespace amc;
using model_tool::UsageError;

const char* const kRobotHelp = "robot file (config/robots/*.toml); its one table names the robot";

// Parses a command's line; false after --help (printed). A parse error is a UsageError naming the command.
bool parse(process::CommandLine& cl, const char* command, int argc, const char* const* argv) {
  try {
    cl.parse_or_throw(argc, argv);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string(command) + ": " + e.what() + " (see amc-model " + command + " --help)");
  }
  if (cl.help_requested()) std::fputs(cl.usage().c_str(), stdout);
  return !cl.help_requested();
}

// f calls with_robot on the command's --robot; a bad robot file is bad input.
template <class F>
std::string with_robot_file(const process::CommandLine& cl, F&& f) {
  try {
    return robots::with_robot(cl.get("--robot"), std::forward<F>(f));
  } catch (const config::ConfigError& e) {
    throw UsageError(e.what());  // "file:line:column: key: problem" already says where
  }
}

std::string run_eval(int argc, const char* const* argv) {
  process::CommandLine cl("amc-model eval",
                          "Evaluates xdot = f(x, u), A = df/dx and B = df/du of the robot a robot file describes\n"
                          "(continuous time, exact derivatives).");
  cl.option("--robot", "FILE", kRobotHelp, std::nullopt)
      .option("--x", "LIST", "the state, comma-separated, in the robot's order (below)", std::nullopt)
      .option("--u", "LIST", "the input, comma-separated; default: all zero", "")
      .flag("--json",
            "print exactly {\"xdot\":[...],\"A\":[[...],...],\"B\":[[...],...]} (row-major, A is nx x nx,\n"
            "B is nx x nu, numbers exact)")
      .epilog(model_tool::eval_epilog());
  if (!parse(cl, "eval", argc, argv)) return "";
  return with_robot_file(cl, [&]<robots::Robot R>(const R& robot) {
    using Model = typename R::Model;
    const model_tool::RobotSignals s = model_tool::signals_of<R>();
    const std::string kind(R::kind);
    const typename Model::State x = model_tool::parse_vector(
        "--x", cl.get("--x"), Model::nx, kind + " state " + model_tool::name_list(s.state_names));
    typename Model::Input u = Model::Input::Zero();
    if (cl.given("--u")) {
      u = model_tool::parse_vector("--u", cl.get("--u"), Model::nu, kind + " input " + model_tool::name_list(s.input_names));
    }
    return model_tool::eval_report(s, cl.get("--robot"), model_tool::evaluate(robot, x, u), cl.given("--json"));
  });
}

std::string run_linearize(int argc, const char* const* argv) {
  process::CommandLine cl("amc-model linearize",
                          "Linearizes the robot a robot file describes at its goal state for the task space's origin,\n"
                          "with its equilibrium input (what holds it there), and reports A, B, the eigenvalues of A\n"
                          "(1/s) and the rank of the controllability matrix [B AB ... A^(nx-1) B].");
  cl.option("--robot", "FILE", kRobotHelp, std::nullopt)
      .flag("--json",
            "print {\"x\",\"u\",\"xdot\",\"A\",\"B\",\"eigenvalues\":[[re,im],...],\"controllability_rank\",\n"
            "\"rank_tolerance\",\"singular_value_ratio\"} (numbers exact)")
      .epilog(model_tool::linearize_epilog());
  if (!parse(cl, "linearize", argc, argv)) return "";
  return with_robot_file(cl, [&]<robots::Robot R>(const R& robot) {
    const auto [evaluation, analysis] = model_tool::linearize(robot);
    return model_tool::linearize_report(model_tool::signals_of<R>(), cl.get("--robot"), evaluation, analysis,
                                        cl.given("--json"));
  });
}

// One line, whatever the message holds (a parser's description could have a newline).
std::string one_line(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

int run(int argc, char** argv) {
  if (argc < 2) throw UsageError("missing command (eval or linearize; see amc-model --help)");
  const std::string_view command = argv[1];
  std::string out;
  if (command == "--help" || command == "-h" || command == "help") out = model_tool::tool_help();
  else if (command == "eval") out = run_eval(argc - 1, argv + 1);
  else if (command == "linearize") out = run_linearize(argc - 1, argv + 1);
  else throw UsageError("unknown command \"" + std::string(command) + "\" (expected eval or linearize; see amc-model --help)");
  std::fwrite(out.data(), 1, out.size(), stdout);
  return std::fflush(stdout) == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const model_tool::UsageError& e) {
    std::fprintf(stderr, "amc-model: %s\n", one_line(e.what()).c_str());
    return process::exit_usage;
  } catch (const model_tool::EvaluationError& e) {
    std::fprintf(stderr, "amc-model: %s\n", one_line(e.what()).c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "amc-model: internal error: %s\n", one_line(e.what()).c_str());
    return 1;
  }
}
