// ChildProcesses on real processes: output relay, process groups, exec errors.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "amc/launch/child_processes.hpp"

using namespace amc::launch;

namespace {

// A file the relay writes to, read back whole.
struct Capture {
  std::string path;
  int fd = -1;
  Capture() {
    char name[] = "/tmp/amc_launch_capture_XXXXXX";
    fd = ::mkstemp(name);
    path = name;
  }
  ~Capture() {
    ::close(fd);
    ::unlink(path.c_str());
  }
  std::string text() const {
    std::string out;
    char buf[4096];
    for (off_t off = 0;;) {
      const ssize_t n = ::pread(fd, buf, sizeof buf, off);
      if (n <= 0) return out;
      out.append(buf, static_cast<std::size_t>(n));
      off += n;
    }
  }
};

ComponentSpec shell(std::string name, std::string script) {
  ComponentSpec s;
  s.name = std::move(name);
  s.executable = "/bin/sh";
  s.args = {"-c", std::move(script)};
  return s;
}

// Relays until every pipe is closed (the bound only guards against a hang).
void relay_to_end(ChildProcesses& children) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (children.open_pipes() > 0 && std::chrono::steady_clock::now() < give_up) {
    std::vector<pollfd> fds;
    children.append_poll_fds(fds);
    ::poll(fds.data(), fds.size(), 100);
    for (const pollfd& p : fds) {
      if (p.revents != 0) children.read_from(p.fd);
    }
  }
}

std::uint64_t bit(int sig) { return std::uint64_t{1} << (sig - 1); }

// The hex mask after `label` in relayed /proc/self/status lines; all ones when absent.
std::uint64_t mask_of(const std::string& text, const std::string& label) {
  const auto at = text.find(label);
  if (at == std::string::npos) return ~std::uint64_t{0};
  return std::strtoull(text.c_str() + at + label.size(), nullptr, 16);
}

int wait_for(int pid) {
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  return status;
}

}  // namespace

TEST_CASE("children's stdout and stderr lines come out prefixed, each on its own stream",
          "[launch][process]") {
  Capture out, err;
  ChildProcesses children(out.fd, err.fd);
  const ProcessSpawner::Result r =
      children.spawn(shell("talker", "echo one; echo two >&2; echo; printf 'no newline'; echo three >&2"));
  REQUIRE(r.pid > 0);
  CHECK(r.error.empty());
  relay_to_end(children);
  CHECK(wait_for(r.pid) == 0);
  CHECK(out.text() == "[talker] one\n[talker] \n[talker] no newline\n");
  CHECK(err.text() == "[talker] two\n[talker] three\n");
}

TEST_CASE("a child runs in its own process group, with no blocked signals and stdin on /dev/null",
          "[launch][process]") {
  Capture out, err;
  ChildProcesses children(out.fd, err.fd);
  // What the launcher does: block the signals it reads through signalfd.
  sigset_t blocked, previous;
  sigemptyset(&blocked);
  sigaddset(&blocked, SIGTERM);
  sigaddset(&blocked, SIGINT);
  REQUIRE(::sigprocmask(SIG_BLOCK, &blocked, &previous) == 0);
  struct sigaction ignore {}, previous_pipe {};
  ignore.sa_handler = SIG_IGN;
  REQUIRE(::sigaction(SIGPIPE, &ignore, &previous_pipe) == 0);
  const ProcessSpawner::Result r = children.spawn(
      shell("probe", "grep -E '^(SigBlk|SigIgn)' /proc/self/status; read x && echo read; echo set up; sleep 30"));
  ::sigprocmask(SIG_SETMASK, &previous, nullptr);
  ::sigaction(SIGPIPE, &previous_pipe, nullptr);
  REQUIRE(r.pid > 0);
  CHECK(::getpgid(r.pid) == r.pid);
  // SIGTERM to the group reaches the shell and its sleep alike.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (out.text().find("set up") == std::string::npos && std::chrono::steady_clock::now() < deadline) {
    std::vector<pollfd> fds;
    children.append_poll_fds(fds);
    ::poll(fds.data(), fds.size(), 100);
    for (const pollfd& p : fds) {
      if (p.revents != 0) children.read_from(p.fd);
    }
  }
  children.signal(r.pid, SIGTERM);
  relay_to_end(children);  // ends only when the sleep, too, has closed the pipes
  const int status = wait_for(r.pid);
  CHECK(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGTERM);
  const std::string text = out.text();
  // The launcher's blocked SIGTERM/SIGINT and ignored SIGPIPE are not inherited.
  const std::uint64_t ours = bit(SIGTERM) | bit(SIGINT) | bit(SIGPIPE);
  CHECK((mask_of(text, "[probe] SigBlk:") & ours) == 0);
  CHECK((mask_of(text, "[probe] SigIgn:") & ours) == 0);
  CHECK(text.find("[probe] read") == std::string::npos);  // stdin is at its end at once
}

TEST_CASE("an executable that cannot be executed is reported by spawn, with no process left",
          "[launch][process]") {
  Capture out, err;
  ChildProcesses children(out.fd, err.fd);
  ComponentSpec s;
  s.name = "ghost";
  s.executable = "/nonexistent/amc-ghost";
  const ProcessSpawner::Result r = children.spawn(s);
  CHECK(r.pid == -1);
  CHECK(r.error == "cannot execute /nonexistent/amc-ghost: No such file or directory");
  CHECK(children.open_pipes() == 0);
  // The failed child was reaped inside spawn(): nothing is left to wait for.
  CHECK(::waitpid(-1, nullptr, WNOHANG) == -1);
  CHECK(errno == ECHILD);
}

TEST_CASE("drain() relays a finished child's last output without waiting", "[launch][process]") {
  Capture out, err;
  ChildProcesses children(out.fd, err.fd);
  const ProcessSpawner::Result r = children.spawn(shell("brief", "echo last words; printf tail"));
  REQUIRE(r.pid > 0);
  CHECK(wait_for(r.pid) == 0);
  children.drain(r.pid);
  CHECK(out.text() == "[brief] last words\n[brief] tail\n");
  CHECK(children.open_pipes() == 0);  // both pipes were at their end
}

TEST_CASE("a child gets NOTIFY_SOCKET, and WATCHDOG_USEC with its own pid only when it has a watchdog",
          "[launch][process]") {
  ::setenv("WATCHDOG_USEC", "7", 1);  // the launcher's own (from a manager above it) is not passed on
  Capture out, err;
  ChildProcesses children(out.fd, err.fd, "@amc-launch/test/0");
  const char* script = "echo \"socket=${NOTIFY_SOCKET-unset} usec=${WATCHDOG_USEC-unset} pid=${WATCHDOG_PID-unset} self=$$\"";
  const ProcessSpawner::Result plain = children.spawn(shell("plain", script));
  ComponentSpec watched = shell("watched", script);
  watched.watchdog = std::chrono::milliseconds(1500);
  const ProcessSpawner::Result w = children.spawn(watched);
  ::unsetenv("WATCHDOG_USEC");
  REQUIRE(plain.pid > 0);
  REQUIRE(w.pid > 0);
  relay_to_end(children);
  wait_for(plain.pid);
  wait_for(w.pid);
  const std::string text = out.text();
  CHECK(text.find("[plain] socket=@amc-launch/test/0 usec=unset pid=unset self=" + std::to_string(plain.pid) + "\n") !=
        std::string::npos);
  CHECK(text.find("[watched] socket=@amc-launch/test/0 usec=1500000 pid=" + std::to_string(w.pid) +
                  " self=" + std::to_string(w.pid) + "\n") != std::string::npos);
}

TEST_CASE("a child runs on the CPUs of its cpu_affinity", "[launch][process]") {
  Capture out, err;
  ChildProcesses children(out.fd, err.fd);
  ComponentSpec s = shell("pinned", "grep Cpus_allowed_list /proc/self/status");
  s.cpu_affinity = {0};
  const ProcessSpawner::Result r = children.spawn(s);
  REQUIRE(r.pid > 0);
  relay_to_end(children);
  wait_for(r.pid);
  CHECK(out.text().find("Cpus_allowed_list:\t0\n") != std::string::npos);

  s.cpu_affinity = {1023};  // no such CPU here: the spawn says why
  const ProcessSpawner::Result bad = children.spawn(s);
  CHECK(bad.pid <= 0);
  CHECK(bad.error.find("cannot set its CPU affinity") != std::string::npos);
}
