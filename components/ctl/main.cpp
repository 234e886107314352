// amc-ctl: the operator's commands to a running system, over DDS.
//
//   goal X [Y [Z]]    the running task's goal in the robot's task space (through the supervisor, which
//                     knows the robot and refuses a wrong number of coordinates; waits for its answer)
//   task FILE         switch the supervisor to a task file (refusals come back with file:line:column)
//   push DX DY        push the simulated robot: body-rate change (rad/s), or --force N for --duration S
//   mode MODE         ask the RT loop for mpc, lqr or hold (the supervisor sees it and respects it)
//   status            every component's heartbeat: health, detail, counters
//
// Exit status 0 when the command was delivered (and, for goal/task,
// accepted); 1 when nobody answered or it was refused; 2 for bad arguments.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "amc/common/log.hpp"
#include "amc/config/system_config.hpp"
#include "amc/dds/participant.hpp"
#include "amc/process/command_line.hpp"
#include "amc/process/node.hpp"
#include "amc/process/realtime.hpp"

namespace {

using namespace amc;
using namespace std::chrono_literals;

// After the first reader matched, how long to let the others (on the same
// host, all discovering at once) match too before writing.
constexpr auto kDiscoveryGrace = 500ms;

constexpr const char* kUsage =
    "usage: amc-ctl [--system FILE] [--timeout S] COMMAND [ARGS]\n"
    "Commands to a running AMC system over DDS.\n"
    "\n"
    "commands:\n"
    "  goal X [Y [Z]]                 move the running task's goal to (X[, Y[, Z]]) m, one number per axis of the\n"
    "                                 robot's task space; the supervisor answers\n"
    "  task FILE                      switch to a task file (config/tasks/*.toml); a refusal says where the file is wrong\n"
    "  push DX DY                     push the simulated robot: change its body rates by (DX, DY) rad/s about world x, y\n"
    "  push DX DY --force --duration S   ... or push with a force (DX, DY) N on the body for S seconds\n"
    "  mode mpc|lqr|hold [--reason TEXT] ask the RT loop for a controller (hold: zero torque)\n"
    "  status                         each component's health, detail and counters (heartbeats over --timeout)\n"
    "\n"
    "options:\n"
    "  --system FILE   system configuration (robot, DDS) (default: config/system.toml)\n"
    "  --timeout S     how long to wait for the other side (default: 3)\n"
    "  --help          this text\n"
    "\n"
    "exit status: 0 delivered (goal, task: and accepted), 1 nobody answered or refused, 2 bad arguments.\n";

[[noreturn]] void bad(const std::string& what) {
  std::fprintf(stderr, "amc-ctl: %s\n\n%s", what.c_str(), kUsage);
  std::exit(process::exit_usage);
}

double number(const std::string& text, const char* what) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(v)) bad(std::string(what) + ": '" + text + "' is not a finite number");
  return v;
}

struct Args {
  std::string system = "config/system.toml";
  double timeout_s = 3;
  std::string command;
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;  // command options: --force (""), --duration S, --reason TEXT
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&](const char* name) -> std::string {
      if (i + 1 >= argc) bad(std::string(name) + " needs a value");
      return argv[++i];
    };
    if (s == "--help" || s == "-h") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    } else if (s == "--system") {
      a.system = value("--system");
    } else if (s == "--timeout") {
      a.timeout_s = number(value("--timeout"), "--timeout");
      if (!(a.timeout_s > 0 && a.timeout_s <= 600)) bad("--timeout must be in (0, 600] s");
    } else if (s == "--force") {
      a.options["--force"] = "";
    } else if (s == "--duration" || s == "--reason") {
      a.options[s] = value(s.c_str());
    } else if (s.size() > 1 && s[0] == '-' && !(s.size() > 1 && (std::isdigit(static_cast<unsigned char>(s[1])) || s[1] == '.'))) {
      bad("unknown option '" + s + "'");
    } else if (a.command.empty()) {
      a.command = s;
    } else {
      a.positional.push_back(s);
    }
  }
  if (a.command.empty()) bad("no command");
  return a;
}

void want_positional(const Args& a, std::size_t n, const char* form) {
  if (a.positional.size() != n) bad(a.command + " takes " + form);
}
void allow_options(const Args& a, std::initializer_list<const char*> allowed) {
  for (const auto& [name, v] : a.options) {
    bool ok = false;
    for (const char* x : allowed) ok |= name == x;
    if (!ok) bad(name + " does not go with " + a.command);
  }
}

const char* health_name(msg::Health h) {
  switch (h) {
    case msg::HEALTH_STARTING: return "starting";
    case msg::HEALTH_OK: return "ok";
    case msg::HEALTH_DEGRADED: return "degraded";
    case msg::HEALTH_FAULT: return "fault";
    case msg::HEALTH_STOPPING: return "stopping";
  }
  return "?";
}

// goal / task: a TaskCommand, then the supervisor's TaskResult for it.
int task_command(amc::dds::Participant& participant, const Args& a, msg::TaskCommand& cmd) {
  auto writer = participant.writer(amc::dds::topics::task_command);
  auto results = participant.sample_reader(amc::dds::topics::task_result);
  const auto patience = std::chrono::milliseconds(static_cast<long>(a.timeout_s * 1000));
  if (!writer.wait_for_matched(1, patience) || !results.wait_for_matched(1, patience)) {
    std::fprintf(stderr, "amc-ctl: no supervisor is running for robot %s (domain %d)\n",
                 participant.settings().robot.c_str(), participant.settings().domain_id);
    return 1;
  }
  std::random_device rd;
  cmd.request_id((static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^ static_cast<std::uint64_t>(::getpid()));
  writer.write(cmd);
  msg::TaskResult r;
  const auto until = std::chrono::steady_clock::now() + patience;
  while (std::chrono::steady_clock::now() < until) {
    results.wait(50ms);
    while (results.take(r)) {
      if (r.request_id() != cmd.request_id()) continue;
      if (r.accepted()) {
        std::printf("accepted: task %s\n", r.task_name().c_str());
        return 0;
      }
      std::fprintf(stderr, "refused: %s (task %s goes on)\n", r.message().c_str(), r.task_name().c_str());
      return 1;
    }
  }
  std::fprintf(stderr, "amc-ctl: the supervisor did not answer within %g s\n", a.timeout_s);
  return 1;
}

template <class T>
int deliver(amc::dds::Participant& participant, const Args& a, const amc::dds::TopicDef<T>& topic, T& sample,
            const char* who) {
  auto writer = participant.writer(topic);
  if (!writer.wait_for_matched(1, std::chrono::milliseconds(static_cast<long>(a.timeout_s * 1000)))) {
    std::fprintf(stderr, "amc-ctl: no %s is running for robot %s (domain %d)\n", who,
                 participant.settings().robot.c_str(), participant.settings().domain_id);
    return 1;
  }
  // Every reader of the topic should get it (a mode command goes to the RT
  // loop and the supervisor): discovery of the others finishes shortly after
  // the first match.
  std::this_thread::sleep_for(kDiscoveryGrace);
  writer.write(sample);
  // Reliable: stay until the matched readers acknowledged the sample, so
  // that it is not lost with this participant.
  writer.wait_for_acknowledgments(std::chrono::milliseconds(static_cast<long>(a.timeout_s * 1000)));
  return 0;
}

int status(amc::dds::Participant& participant, const Args& a) {
  auto reader = participant.sample_reader(amc::dds::topics::component_status);
  std::map<std::string, msg::ComponentStatus> seen;
  msg::ComponentStatus s;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<long>(a.timeout_s * 1000));
  while (std::chrono::steady_clock::now() < until) {
    reader.wait(50ms);
    while (reader.take(s)) seen[s.name().c_str()] = s;
  }
  if (seen.empty()) {
    std::fprintf(stderr, "amc-ctl: no component heartbeat within %g s (robot %s, domain %d)\n", a.timeout_s,
                 participant.settings().robot.c_str(), participant.settings().domain_id);
    return 1;
  }
  std::printf("%-12s %-8s %-9s %s\n", "component", "pid", "health", "detail");
  for (const auto& [name, c] : seen) {
    std::printf("%-12s %-8u %-9s %s\n", name.c_str(), c.pid(), health_name(c.health()), c.detail().c_str());
    std::string counters;
    for (const msg::Counter& k : c.counters()) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "%s%s=%g", counters.empty() ? "" : "  ", k.name().c_str(), k.value());
      counters += buf;
    }
    if (!counters.empty()) std::printf("%-12s %s\n", "", counters.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  log::set_component("amc-ctl");
  const Args a = parse(argc, argv);
  log::set_level(log::Level::warn);  // the participant's own chatter is not the answer
  try {
    // Validate before joining the bus.
    msg::TaskCommand task;
    msg::Push push;
    msg::ModeCommand mode;
    if (a.command == "goal") {
      if (a.positional.empty() || a.positional.size() > msg::MAX_TASK_DIM) bad("goal takes X [Y [Z]]");
      allow_options(a, {});
      task.kind(msg::TASK_SET_GOAL);
      // How many the robot's task space has, only the supervisor knows: it answers a wrong count.
      const char* axis[] = {"X", "Y", "Z"};
      for (std::size_t i = 0; i < a.positional.size(); ++i) task.goal().push_back(number(a.positional[i], axis[i]));
    } else if (a.command == "task") {
      want_positional(a, 1, "FILE");
      allow_options(a, {});
      std::error_code ec;
      const std::filesystem::path file = std::filesystem::absolute(a.positional[0], ec);
      if (!std::filesystem::is_regular_file(file)) bad("task file '" + a.positional[0] + "' does not exist");
      // The supervisor reads it (its working directory may be elsewhere).
      task.kind(msg::TASK_LOAD_FILE);
      task.task_file(file.lexically_normal().string());
    } else if (a.command == "push") {
      want_positional(a, 2, "DX DY");
      allow_options(a, {"--force", "--duration"});
      const bool force = a.options.count("--force") != 0;
      push.kind(force ? msg::PUSH_FORCE : msg::PUSH_BODY_RATE);
      push.x(number(a.positional[0], "DX"));
      push.y(number(a.positional[1], "DY"));
      if (force) {
        if (!a.options.count("--duration")) bad("push --force needs --duration S");
        push.duration_s(number(a.options.at("--duration"), "--duration"));
        if (!(push.duration_s() > 0 && push.duration_s() <= 10)) bad("--duration must be in (0, 10] s");
      } else if (a.options.count("--duration")) {
        bad("--duration goes with --force");
      }
    } else if (a.command == "mode") {
      want_positional(a, 1, "mpc|lqr|hold");
      allow_options(a, {"--reason"});
      const std::string& m = a.positional[0];
      if (m == "mpc") {
        mode.mode(msg::MODE_MPC);
      } else if (m == "lqr") {
        mode.mode(msg::MODE_LQR);
      } else if (m == "hold") {
        mode.mode(msg::MODE_HOLD);
      } else {
        bad("mode: '" + m + "' is not one of mpc, lqr, hold");
      }
      mode.issuer("amc-ctl");
      mode.reason(a.options.count("--reason") ? a.options.at("--reason").substr(0, 255) : std::string("operator"));
    } else if (a.command == "status") {
      want_positional(a, 0, "no arguments");
      allow_options(a, {});
    } else {
      bad("unknown command '" + a.command + "'");
    }

    config::SystemConfig system;
    try {
      system = config::load_system_config(a.system);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "amc-ctl: %s\n", e.what());
      return process::exit_usage;
    }
    amc::dds::Participant participant(process::dds_settings(system), "amc-ctl");
    if (a.command == "goal" || a.command == "task") return task_command(participant, a, task);
    if (a.command == "push") {
      const int rc = deliver(participant, a, amc::dds::topics::push, push, "simulator");
      if (rc == 0) std::printf("pushed: %s (%g, %g)%s\n", push.kind() == msg::PUSH_FORCE ? "force" : "body rate",
                               push.x(), push.y(), push.kind() == msg::PUSH_FORCE ? " N" : " rad/s");
      return rc;
    }
    if (a.command == "mode") {
      const int rc = deliver(participant, a, amc::dds::topics::mode_command, mode, "RT loop");
      if (rc == 0) std::printf("mode %s asked\n", a.positional[0].c_str());
      return rc;
    }
    return status(participant, a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "amc-ctl: %s\n", e.what());
    return 1;
  }
}
