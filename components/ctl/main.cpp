// amc-ctl: the operator's commands to a running system, over DDS: goal,
// task, push, mode, status (each one's --help says more). This file turns
// the command line into a request (amc/ctl/requests.hpp), checked before
// joining the bus, and has it delivered (amc/ctl/delivery.hpp).
//
// Exit status 0 when the command was delivered (and, for goal/task,
// accepted); 1 when nobody answered or it was refused; 2 for bad arguments.
#include <chrono>
#include <cstdio>
#include <exception>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "amc/common/log.hpp"
#include "amc/config/system_config.hpp"
#include "amc/ctl/delivery.hpp"
#include "amc/ctl/requests.hpp"
#include "amc/process/command_line.hpp"
#include "amc/process/node.hpp"

namespace {

using namespace amc;

constexpr const char* exit_status =
    "exit status: 0 delivered (goal, task: and accepted), 1 nobody answered or refused, 2 bad arguments.";

void declare(process::CommandLine& cl) {
  process::declare_identity(cl);
  cl.option("--system", "FILE", "system configuration (robot, DDS)", "config/system.toml")
      .option("--timeout", "S", "how long to wait for the other side", "3")
      .numeric_above(0, 600);
  const std::string sub_epilog = std::string("With amc-ctl's --system FILE and --timeout S (amc-ctl --help).\n") + exit_status;
  cl.subcommand("goal", "Moves the running task's goal; the supervisor, which knows the robot, answers.")
      .positional_n("GOAL", 1, static_cast<int>(msg::MAX_TASK_DIM), "X [Y [Z]] in m, one per axis of the robot's task space")
      .numeric()
      .epilog(sub_epilog);
  cl.subcommand("task", "Switches the supervisor to a task file; a refusal says where the file is wrong.")
      .positional("FILE", "the task file (config/tasks/*.toml)")
      .epilog(sub_epilog);
  cl.subcommand("push", "Pushes the simulated robot: its body rates by (DX, DY) rad/s, or a force (DX, DY) N.")
      .positional("DX", "about world x (with --force: along it)")
      .numeric()
      .positional("DY", "about world y (with --force: along it)")
      .numeric()
      .flag("--force", "a force on the body in N for --duration, not a change of body rates")
      .option("--duration", "S", "how long the force acts, with --force", "")
      .numeric_above(0, 10)
      .epilog(sub_epilog);
  cl.subcommand("mode", "Asks the RT loop for a controller (the supervisor sees it and respects it).")
      .positional("MODE", "mpc, lqr or hold (zero torque)")
      .option("--reason", "TEXT", "why, for the logs", "operator")
      .epilog(sub_epilog);
  cl.subcommand("status", "Prints each component's health, detail and counters (the heartbeats within --timeout).")
      .epilog(sub_epilog);
  cl.epilog(std::string("The options above go before or after the subcommand; amc-ctl SUBCOMMAND --help tells more.\n") +
            exit_status);
}

// Throws std::invalid_argument for what the parser could not refuse.
ctl::Request request_of(const std::string& command, const process::CommandLine& args) {
  if (command == "goal") {
    std::vector<double> goal;
    for (std::size_t i = 0; i < args.values("GOAL").size(); ++i) goal.push_back(args.number("GOAL", i));
    return ctl::goal_request(goal);
  }
  if (command == "task") return ctl::task_request(args.get("FILE"));
  if (command == "push") {
    const bool force = args.given("--force");
    if (force != args.given("--duration")) {
      throw std::invalid_argument(force ? "--force needs --duration S" : "--duration goes with --force");
    }
    return ctl::push_request(args.number("DX"), args.number("DY"),
                             force ? std::optional(args.number("--duration")) : std::nullopt);
  }
  if (command == "mode") return ctl::mode_request(args.get("MODE"), args.get("--reason"));
  return ctl::StatusRequest{};
}

}  // namespace

int main(int argc, char** argv) {
  log::set_component("amc-ctl");
  process::CommandLine cl("amc-ctl", "Commands to a running AMC system over DDS.");
  declare(cl);
  cl.parse(argc, argv);
  const std::string command = cl.subcommand_given();
  const process::CommandLine& args = cl.subcommand_named(command);
  ctl::Request request;
  try {
    request = request_of(command, args);
  } catch (const std::invalid_argument& e) {
    args.fail(e.what());
  }
  log::set_level(log::Level::warn);  // the participant's own chatter is not the answer
  config::SystemConfig system;
  try {
    system = config::load_system_config(cl.get("--system"));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "amc-ctl: %s\n", e.what());
    return process::exit_usage;
  }
  try {
    amc::dds::Participant participant(process::dds_settings(system, cl), "amc-ctl");
    const auto patience = std::chrono::milliseconds(static_cast<long>(cl.number("--timeout") * 1000));
    return ctl::deliver(participant, request, patience);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "amc-ctl: %s\n", e.what());
    return 1;
  }
}
