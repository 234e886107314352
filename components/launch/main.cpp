// amc-launch: starts the components of config/system.toml's [launch] table,
// relays their output as "[name] line", restarts the ones that fail and, on
// SIGINT, SIGTERM or SIGHUP, stops them in reverse order (see launcher.hpp).
//
// This shell owns the signals (through a signalfd, so they arrive in the poll
// loop with the children's pipes), the clock and the reaping; the decisions
// are the Launcher's.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "amc/common/log.hpp"
#include "amc/config/system_config.hpp"
#include "amc/launch/child_processes.hpp"
#include "amc/launch/launcher.hpp"
#include "amc/launch/notify_socket.hpp"
#include "amc/launch/plan.hpp"
#include "amc/launch/segment_cleanup.hpp"
#include "amc/launch/units.hpp"

namespace {

using namespace amc::launch;

constexpr int exit_usage = 2;  // bad arguments, a refused configuration, nothing that can start

void usage(FILE* out) {
  std::fputs(
      "usage: amc-launch [--config FILE] [--bin-dir DIR] [--dry-run]\n"
      "       amc-launch [--config FILE] [--bin-dir DIR] --units DIR --unit-templates DIR --unit-config-dir PATH\n"
      "Starts the components listed in FILE's [[launch.component]] entries in order, prefixes\n"
      "their output lines with [name], restarts those that fail (restart, restart_delay_s,\n"
      "start_limit_burst, start_limit_interval_s) and on SIGINT, SIGTERM or SIGHUP stops them in\n"
      "reverse order: SIGTERM, then SIGKILL after stop_timeout_s. A second signal kills at once.\n"
      "Then it removes the robot's shared-memory segments whose writers are gone.\n"
      "Like systemd it hands each child NOTIFY_SOCKET (and WATCHDOG_USEC with watchdog_s): a\n"
      "type = \"notify\" component is up at its READY=1, and one whose WATCHDOG=1 is late is\n"
      "aborted (SIGABRT, SIGKILL after stop_timeout_s) and restarted by its policy.\n"
      "\n"
      "  --config FILE  the system configuration (default: config/system.toml in the current directory)\n"
      "  --bin-dir DIR  where relative executables are found (default: the directory of amc-launch)\n"
      "  --dry-run      print what would start, in order, and exit\n"
      "  --units DIR    write the systemd units of FILE's components into DIR and exit: <executable>@.service\n"
      "                 per component (instanced by robot) and amc.target, from the templates in\n"
      "                 --unit-templates (deploy/systemd) with the settings of FILE; ExecStart= runs the\n"
      "                 executables in --bin-dir with {config_dir} = --unit-config-dir (e.g. /etc/amc/%i)\n"
      "  --help         this text\n"
      "\n"
      "exit status: 0 after a requested stop or when every component ended cleanly;\n"
      "             1 when it gave up on a component (start limit) or one with restart = \"no\" failed;\n"
      "             2 for bad arguments, a refused configuration or an executable that is missing.\n",
      out);
}

// A child's stdout must not land on a closed descriptor that a pipe then reuses.
void ensure_standard_fds() {
  for (int fd = 0; fd <= 2; ++fd) {
    if (::fcntl(fd, F_GETFD) < 0 && errno == EBADF) {
      const int opened = ::open("/dev/null", fd == 0 ? O_RDONLY : O_WRONLY);
      if (opened >= 0 && opened != fd) {
        ::dup2(opened, fd);
        ::close(opened);
      }
    }
  }
}

void print_plan(const std::string& config_file, const std::string& robot, const std::filesystem::path& bin_dir,
                const LaunchPlan& plan) {
  std::printf("amc-launch dry run: %s, robot %s, bin dir %s\n", config_file.c_str(), robot.c_str(),
              bin_dir.string().c_str());
  for (std::size_t i = 0; i < plan.components.size(); ++i) {
    const ComponentSpec& c = plan.components[i];
    std::printf("%zu. %s: %s\n", i + 1, c.name.c_str(), command_line(c).c_str());
    std::string limit = c.start_limit_interval > Duration::zero()
                            ? "at most " + std::to_string(c.start_limit_burst) + " starts in " +
                                  seconds_text(c.start_limit_interval)
                            : "no start limit";
    const std::string ready = c.notify ? "at its READY=1 (within " + seconds_text(c.start_timeout) + ")"
                                       : seconds_text(c.start_delay) + " after it";
    std::printf("   restart %s after %s, %s; the next starts %s\n", std::string(amc::config::to_string(c.restart)).c_str(),
                seconds_text(c.restart_delay).c_str(), limit.c_str(), ready.c_str());
    if (c.watchdog > Duration::zero() || !c.cpu_affinity.empty()) {
      std::string cpus;
      for (const int cpu : c.cpu_affinity) cpus.append(cpus.empty() ? "" : " ").append(std::to_string(cpu));
      std::printf("   %s%s%s\n",
                  c.watchdog > Duration::zero() ? ("watchdog " + seconds_text(c.watchdog)).c_str() : "",
                  c.watchdog > Duration::zero() && !cpus.empty() ? ", " : "",
                  cpus.empty() ? "" : ("on CPUs " + cpus).c_str());
    }
  }
  std::printf("stop: reverse order, SIGTERM, SIGKILL after %s\n", seconds_text(plan.stop_timeout).c_str());
}

int poll_timeout_ms(const std::optional<TimePoint>& deadline, TimePoint now) {
  if (!deadline) return -1;
  if (*deadline <= now) return 0;
  // Rounded up: waking a little early would only spin until the deadline.
  const auto ms = std::chrono::ceil<std::chrono::milliseconds>(*deadline - now).count();
  return ms > INT_MAX ? INT_MAX : static_cast<int>(ms);
}

void reap(ChildProcesses& children, Launcher& launcher) {
  for (;;) {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid <= 0) return;  // none left to reap now (0), or no children at all (-1, ECHILD)
    children.drain(pid);   // its last lines before the report of its end
    launcher.on_exit(pid, ExitStatus::from_wait_status(status), Clock::now());
  }
}

int write_units(const amc::config::SystemConfig& config, const std::filesystem::path& dir,
                const std::filesystem::path& templates, const std::string& config_dir,
                const std::filesystem::path& bin_dir) {
  if (dir.empty() || templates.empty() || config_dir.empty()) {
    amc::log::error("--units, --unit-templates and --unit-config-dir go together");
    return exit_usage;
  }
  if (config.launch.components.empty()) {
    amc::log::error("no [[launch.component]] entries: no units to write");
    return exit_usage;
  }
  std::vector<UnitFile> units;
  try {
    units = make_units(config, {templates, bin_dir, config_dir});
  } catch (const std::exception& e) {
    amc::log::error(e.what());
    return exit_usage;
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  for (const UnitFile& u : units) {
    const std::filesystem::path file = dir / u.name;
    std::FILE* out = std::fopen(file.c_str(), "w");
    const bool ok = out != nullptr && std::fwrite(u.text.data(), 1, u.text.size(), out) == u.text.size();
    if ((out != nullptr && std::fclose(out) != 0) || !ok) {
      amc::log::error(file.string(), ": cannot write: ", std::strerror(errno));
      return 1;
    }
    std::printf("%s\n", file.c_str());
  }
  return 0;
}

void report_cleanup(const std::string& robot) {
  const SegmentCleanup cleanup = remove_stale_segments(robot);
  for (const std::string& name : cleanup.removed) amc::log::info("removed stale shared-memory segment ", name);
  for (const SegmentCleanup::Kept& k : cleanup.kept) {
    amc::log::warn("left shared-memory segment ", k.name, " alone: ", k.why);
  }
}

}  // namespace

int main(int argc, char** argv) {
  ensure_standard_fds();
  amc::log::set_component("amc-launch");

  std::string config_file = "config/system.toml";
  std::filesystem::path bin_dir;
  bool dry_run = false;
  std::filesystem::path units_dir, unit_templates;
  std::string unit_config_dir;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      usage(stdout);
      return 0;
    }
    if (arg == "--dry-run") {
      dry_run = true;
    } else if (arg == "--config" && i + 1 < argc) {
      config_file = argv[++i];
    } else if (arg == "--bin-dir" && i + 1 < argc) {
      bin_dir = argv[++i];
    } else if (arg == "--units" && i + 1 < argc) {
      units_dir = argv[++i];
    } else if (arg == "--unit-templates" && i + 1 < argc) {
      unit_templates = argv[++i];
    } else if (arg == "--unit-config-dir" && i + 1 < argc) {
      unit_config_dir = argv[++i];
    } else {
      const bool takes_value = arg == "--config" || arg == "--bin-dir" || arg == "--units" ||
                               arg == "--unit-templates" || arg == "--unit-config-dir";
      std::fprintf(stderr, "amc-launch: %s '%s'\n", takes_value ? "missing value for" : "unknown argument", argv[i]);
      usage(stderr);
      return exit_usage;
    }
  }
  if (bin_dir.empty()) bin_dir = own_directory();
  bin_dir = std::filesystem::absolute(bin_dir).lexically_normal();

  amc::config::SystemConfig config;
  try {
    config = amc::config::load_system_config(config_file);
  } catch (const amc::config::ConfigError& e) {
    amc::log::error(e.what());
    return exit_usage;
  }
  amc::log::set_level(config.log.level);
  if (!units_dir.empty() || !unit_templates.empty() || !unit_config_dir.empty()) {
    return write_units(config, units_dir, unit_templates, unit_config_dir, bin_dir);
  }
  const LaunchPlan plan = make_plan(config.launch, bin_dir, config_file);
  if (plan.components.empty()) {
    amc::log::error(config_file, ": no [[launch.component]] entries: nothing to launch");
    return exit_usage;
  }
  const std::vector<std::string> problems = check_executables(plan);
  if (dry_run) print_plan(config_file, config.robot, bin_dir, plan);
  for (const std::string& p : problems) amc::log::error(p, " (executables resolve against ", bin_dir.string(), ")");
  if (!problems.empty()) return exit_usage;
  if (dry_run) return 0;

  // The signals arrive through a signalfd in the poll loop; blocked, they
  // cannot interrupt the launcher anywhere else. ChildProcesses unblocks
  // them in each child before exec.
  sigset_t handled;
  sigemptyset(&handled);
  for (const int sig : {SIGCHLD, SIGINT, SIGTERM, SIGHUP}) sigaddset(&handled, sig);
  if (::sigprocmask(SIG_BLOCK, &handled, nullptr) != 0) {
    amc::log::error("sigprocmask: ", std::strerror(errno));
    return exit_usage;
  }
  const int sigfd = ::signalfd(-1, &handled, SFD_CLOEXEC | SFD_NONBLOCK);
  if (sigfd < 0) {
    amc::log::error("signalfd: ", std::strerror(errno));
    return exit_usage;
  }
  // A reader of our output that goes away must not kill the launcher (and so
  // every component); SIGCHLD ignored by whoever started us would make the
  // kernel reap the children before waitpid() sees their status.
  ::signal(SIGPIPE, SIG_IGN);
  ::signal(SIGCHLD, SIG_DFL);

  // Every child reports READY=1 / WATCHDOG=1 here, as to systemd.
  std::unique_ptr<NotifySocket> notify;
  try {
    notify = std::make_unique<NotifySocket>();
  } catch (const std::exception& e) {
    amc::log::error(e.what());
    return exit_usage;
  }
  ChildProcesses children(STDOUT_FILENO, STDERR_FILENO, notify->address());
  Launcher launcher(plan, children);
  launcher.start(Clock::now());

  std::vector<pollfd> fds;
  while (!launcher.done()) {
    fds.clear();
    fds.push_back(pollfd{sigfd, POLLIN, 0});
    fds.push_back(pollfd{notify->fd(), POLLIN, 0});
    children.append_poll_fds(fds);
    const int n = ::poll(fds.data(), fds.size(), poll_timeout_ms(launcher.next_deadline(), Clock::now()));
    if (n < 0 && errno != EINTR) {
      amc::log::error("poll: ", std::strerror(errno), "; stopping");
      launcher.request_stop(Clock::now());
    }
    for (std::size_t i = 2; i < fds.size(); ++i) {
      if (fds[i].revents != 0) children.read_from(fds[i].fd);
    }
    if (fds[1].revents & POLLIN) {
      NotifySocket::Message m;
      while (notify->receive(m)) {
        if (!launcher.on_notify(m.pid, m.text, Clock::now())) {
          amc::log::debug("notify message from pid ", m.pid, ", none of the components: ignored");
        }
      }
    }
    if (fds[0].revents & POLLIN) {
      signalfd_siginfo info{};
      while (::read(sigfd, &info, sizeof info) == static_cast<ssize_t>(sizeof info)) {
        if (info.ssi_signo == SIGCHLD) continue;  // reaped below, on every pass anyway
        amc::log::info("received SIG", sigabbrev_np(static_cast<int>(info.ssi_signo)));
        reap(children, launcher);  // what already ended is not signalled again
        launcher.request_stop(Clock::now());
      }
    }
    reap(children, launcher);
    launcher.advance(Clock::now());
  }
  children.drain_all();
  report_cleanup(config.robot);
  const int code = launcher.exit_code();
  amc::log::info("exiting with status ", code, launcher.stop_requested() ? " after a requested stop" : "");
  return code;
}
