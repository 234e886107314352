#include "amc/launch/supervision.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <optional>
#include <system_error>
#include <vector>

#include "amc/common/log.hpp"
#include "amc/launch/child_processes.hpp"
#include "amc/launch/notify_socket.hpp"
#include "amc/shm/segment_cleanup.hpp"

namespace amc::launch {

namespace {

int poll_timeout_ms(const std::optional<TimePoint>& deadline, TimePoint now) {
  if (!deadline) return -1;
  if (*deadline <= now) return 0;
  // Rounded up: waking a little early would only spin until the deadline.
  const auto ms = std::chrono::ceil<std::chrono::milliseconds>(*deadline - now).count();
  return ms > INT_MAX ? INT_MAX : static_cast<int>(ms);
}

void remove_dead_participants() {
  const std::vector<std::string> removed = shm::remove_dead_fastdds_segments();
  if (!removed.empty()) {
    log::info("removed ", removed.size(), " Fast DDS shared-memory segments of dead processes (", removed.front(),
              removed.size() > 1 ? ", ..." : "", ")");
  }
}

void reap(ChildProcesses& children, Launcher& launcher) {
  bool died = false;
  for (;;) {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid <= 0) break;  // none left to reap now (0), or no children at all (-1, ECHILD)
    children.drain(pid);  // its last lines before the report of its end
    const ExitStatus exit = ExitStatus::from_wait_status(status);
    died = died || !exit.clean();
    launcher.on_exit(pid, exit, Clock::now());
  }
  // A component killed by a signal could not remove its Fast DDS segment.
  if (died) remove_dead_participants();
}

// The signals, blocked so that they arrive only through the returned
// signalfd. ChildProcesses unblocks them in each child before exec.
int signal_fd() {
  sigset_t handled;
  sigemptyset(&handled);
  for (const int sig : {SIGCHLD, SIGINT, SIGTERM, SIGHUP}) sigaddset(&handled, sig);
  if (::sigprocmask(SIG_BLOCK, &handled, nullptr) != 0) throw std::system_error(errno, std::generic_category(), "sigprocmask");
  const int fd = ::signalfd(-1, &handled, SFD_CLOEXEC | SFD_NONBLOCK);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), "signalfd");
  // A reader of our output that goes away must not kill the launcher (and so
  // every component); SIGCHLD ignored by whoever started us would make the
  // kernel reap the children before waitpid() sees their status.
  ::signal(SIGPIPE, SIG_IGN);
  ::signal(SIGCHLD, SIG_DFL);
  return fd;
}

void report_cleanup(const std::string& robot) {
  const shm::SegmentCleanup cleanup = shm::remove_stale_segments(robot);
  for (const std::string& name : cleanup.removed) log::info("removed stale shared-memory segment ", name);
  for (const shm::SegmentCleanup::Kept& k : cleanup.kept) log::warn("left shared-memory segment ", k.name, " alone: ", k.why);
}

}  // namespace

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

int supervise(const LaunchPlan& plan, const std::string& robot) {
  const int sigfd = signal_fd();
  NotifySocket notify;  // every child reports READY=1 / WATCHDOG=1 here, as to systemd
  ChildProcesses children(STDOUT_FILENO, STDERR_FILENO, notify.address());
  Launcher launcher(plan, children);
  launcher.start(Clock::now());

  std::vector<pollfd> fds;
  while (!launcher.done()) {
    fds.clear();
    fds.push_back(pollfd{sigfd, POLLIN, 0});
    fds.push_back(pollfd{notify.fd(), POLLIN, 0});
    children.append_poll_fds(fds);
    const int n = ::poll(fds.data(), fds.size(), poll_timeout_ms(launcher.next_deadline(), Clock::now()));
    if (n < 0 && errno != EINTR) {
      log::error("poll: ", std::strerror(errno), "; stopping");
      launcher.request_stop(Clock::now());
    }
    for (std::size_t i = 2; i < fds.size(); ++i) {
      if (fds[i].revents != 0) children.read_from(fds[i].fd);
    }
    if (fds[1].revents & POLLIN) {
      NotifySocket::Message m;
      while (notify.receive(m)) {
        if (!launcher.on_notify(m.pid, m.text, Clock::now())) {
          log::debug("notify message from pid ", m.pid, ", none of the components: ignored");
        }
      }
    }
    if (fds[0].revents & POLLIN) {
      signalfd_siginfo info{};
      while (::read(sigfd, &info, sizeof info) == static_cast<ssize_t>(sizeof info)) {
        if (info.ssi_signo == SIGCHLD) continue;  // reaped below, on every pass anyway
        log::info("received SIG", sigabbrev_np(static_cast<int>(info.ssi_signo)));
        reap(children, launcher);  // what already ended is not signalled again
        launcher.request_stop(Clock::now());
      }
    }
    reap(children, launcher);
    launcher.advance(Clock::now());
  }
  children.drain_all();
  ::close(sigfd);
  report_cleanup(robot);
  remove_dead_participants();
  const int code = launcher.exit_code();
  log::info("exiting with status ", code, launcher.stop_requested() ? " after a requested stop" : "");
  return code;
}

}  // namespace amc::launch
