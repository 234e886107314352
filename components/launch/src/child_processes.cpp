#include "amc/launch/child_processes.hpp"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstring>

extern char** environ;

namespace amc::launch {

namespace {

void write_all(int fd, const char* p, std::size_t left) {
  while (left > 0) {
    const ssize_t w = ::write(fd, p, left);
    if (w < 0) {
      if (errno == EINTR) continue;
      return;  // the terminal or log reader went away: the children must keep running regardless
    }
    p += w;
    left -= static_cast<std::size_t>(w);
  }
}

void close_quietly(int fd) {
  if (fd >= 0) ::close(fd);
}

// What the child reports through the status pipe when it cannot exec.
struct ChildFailure {
  enum Stage : int { stdio, affinity, exec } stage;
  int error;
};

[[noreturn]] void child_failed(int status_fd, ChildFailure::Stage stage) {
  const ChildFailure f{stage, errno};
  write_all(status_fd, reinterpret_cast<const char*>(&f), sizeof f);
  ::_exit(127);
}

// "WATCHDOG_PID=<pid>" into a buffer prepared before fork(): no allocation.
void write_pid(char* digits_at, pid_t pid) {
  char reversed[24];
  int n = 0;
  do {
    reversed[n++] = static_cast<char>('0' + pid % 10);
    pid /= 10;
  } while (pid > 0);
  while (n > 0) *digits_at++ = reversed[--n];
  *digits_at = '\0';
}

// Only async-signal-safe calls from here to exec: the child of fork() of a
// process that may have other threads must not allocate or take locks.
[[noreturn]] void exec_child(pid_t parent, int devnull, int out, int err, int status_fd, const char* path,
                             char* const argv[], char* const envp[], char* watchdog_pid_digits,
                             const cpu_set_t* affinity) {
  ::setpgid(0, 0);
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  // The launcher may have died between fork() and prctl(): then no signal comes.
  if (::getppid() != parent) ::_exit(127);
  // The launcher blocks the signals it reads through signalfd and ignores
  // SIGPIPE; both would otherwise be inherited through exec.
  sigset_t none;
  sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  for (const int sig : {SIGPIPE, SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGCHLD}) ::sigaction(sig, &dfl, nullptr);
  if (::dup2(devnull, STDIN_FILENO) < 0 || ::dup2(out, STDOUT_FILENO) < 0 || ::dup2(err, STDERR_FILENO) < 0) {
    child_failed(status_fd, ChildFailure::stdio);
  }
  // The watchdog is this process's (sd_watchdog_enabled checks WATCHDOG_PID).
  if (watchdog_pid_digits != nullptr) write_pid(watchdog_pid_digits, ::getpid());
  if (affinity != nullptr && ::sched_setaffinity(0, sizeof *affinity, affinity) != 0) {
    child_failed(status_fd, ChildFailure::affinity);
  }
  ::execve(path, argv, envp);
  child_failed(status_fd, ChildFailure::exec);
}

}  // namespace

ChildProcesses::ChildProcesses(int out_fd, int err_fd, std::string notify_socket)
    : out_fd_(out_fd), err_fd_(err_fd), notify_socket_(std::move(notify_socket)) {}

ChildProcesses::~ChildProcesses() {
  for (const Stream& s : streams_) ::close(s.fd);
}

ProcessSpawner::Result ChildProcesses::spawn(const ComponentSpec& spec) {
  // Everything the child needs is prepared before fork().
  const std::string path = spec.executable.string();
  std::vector<std::string> words;
  words.reserve(spec.args.size() + 1);
  words.push_back(path);
  words.insert(words.end(), spec.args.begin(), spec.args.end());
  std::vector<char*> argv;
  argv.reserve(words.size() + 1);
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);

  // The launcher's environment without a service manager's variables of its
  // own (amc-launch under systemd), then this child's.
  std::vector<std::string> env;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    const std::string_view var(*e);
    if (var.starts_with("NOTIFY_SOCKET=") || var.starts_with("WATCHDOG_USEC=") || var.starts_with("WATCHDOG_PID=")) {
      continue;
    }
    env.emplace_back(var);
  }
  std::size_t watchdog_pid_index = std::string::npos;  // none unless a watchdog is set
  if (!notify_socket_.empty()) {
    env.push_back("NOTIFY_SOCKET=" + notify_socket_);
    if (spec.watchdog > Duration::zero()) {
      const auto usec = std::chrono::duration_cast<std::chrono::microseconds>(spec.watchdog).count();
      env.push_back("WATCHDOG_USEC=" + std::to_string(usec));
      watchdog_pid_index = env.size();
      env.push_back("WATCHDOG_PID=" + std::string(24, '0'));  // the child writes its pid here
    }
  }
  std::vector<char*> envp;
  envp.reserve(env.size() + 1);
  for (std::string& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  char* watchdog_pid_digits =
      watchdog_pid_index < env.size() ? env[watchdog_pid_index].data() + std::strlen("WATCHDOG_PID=") : nullptr;
  cpu_set_t affinity;
  CPU_ZERO(&affinity);
  for (const int cpu : spec.cpu_affinity) CPU_SET(cpu, &affinity);

  int out[2] = {-1, -1}, err[2] = {-1, -1}, status[2] = {-1, -1};
  const int devnull = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  auto close_all = [&] {
    for (const int fd : {out[0], out[1], err[0], err[1], status[0], status[1], devnull}) close_quietly(fd);
  };
  if (devnull < 0 || ::pipe2(out, O_CLOEXEC) != 0 || ::pipe2(err, O_CLOEXEC) != 0 ||
      ::pipe2(status, O_CLOEXEC) != 0) {
    const std::string reason = std::strerror(errno);
    close_all();
    return {-1, "cannot create its pipes: " + reason};
  }

  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    exec_child(parent, devnull, out[1], err[1], status[1], path.c_str(), argv.data(), envp.data(),
               watchdog_pid_digits, spec.cpu_affinity.empty() ? nullptr : &affinity);
  }
  if (pid < 0) {
    const std::string reason = std::strerror(errno);
    close_all();
    return {-1, "fork: " + reason};
  }
  // The child does the same; doing it here too means the group exists before
  // the first signal(), whichever of the two runs first.
  ::setpgid(pid, pid);
  for (int* fd : {&out[1], &err[1], &status[1]}) {
    ::close(*fd);
    *fd = -1;
  }

  // The status pipe closes on a successful exec (O_CLOEXEC) or says what failed.
  ChildFailure failure{};
  ssize_t n = 0;
  do {
    n = ::read(status[0], &failure, sizeof failure);
  } while (n < 0 && errno == EINTR);
  if (n == static_cast<ssize_t>(sizeof failure)) {
    while (::waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
    }
    close_all();
    switch (failure.stage) {
      case ChildFailure::affinity:
        return {-1, "cannot set its CPU affinity (cpu_affinity): " + std::string(std::strerror(failure.error))};
      case ChildFailure::stdio:
        return {-1, "cannot connect its standard streams: " + std::string(std::strerror(failure.error))};
      case ChildFailure::exec: break;
    }
    return {-1, "cannot execute " + path + ": " + std::strerror(failure.error)};
  }
  ::close(status[0]);
  ::close(devnull);

  const std::string prefix = "[" + spec.name + "] ";
  for (const auto& [fd, target] : {std::pair{out[0], out_fd_}, std::pair{err[0], err_fd_}}) {
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
    streams_.push_back(Stream{fd, pid, prefix, target, {}});
  }
  return {pid, ""};
}

void ChildProcesses::signal(int pid, int sig) {
  if (pid <= 0) return;
  // The group takes helpers the component forked along; a child that moved
  // itself to another group or session still gets the signal directly.
  if (::kill(-pid, sig) != 0) ::kill(pid, sig);
}

void ChildProcesses::append_poll_fds(std::vector<pollfd>& fds) const {
  for (const Stream& s : streams_) fds.push_back(pollfd{s.fd, POLLIN, 0});
}

void ChildProcesses::emit(const Stream& s, std::string_view line) const {
  std::string text;
  text.reserve(s.prefix.size() + line.size() + 1);
  text.append(s.prefix).append(line).push_back('\n');
  write_all(s.target, text.data(), text.size());
}

bool ChildProcesses::relay(Stream& s) {
  char buffer[65536];
  // A child that writes without pause must not keep the launcher from its
  // other pipes, signals and timers: after this much, back to poll().
  constexpr int max_reads = 16;
  for (int reads = 0; reads < max_reads;) {
    const ssize_t n = ::read(s.fd, buffer, sizeof buffer);
    if (n > 0) {
      ++reads;
      s.lines.feed(std::string_view(buffer, static_cast<std::size_t>(n)),
                   [&](std::string_view line) { emit(s, line); });
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return true;
    // End of stream (or an error no retry can fix): the rest, then done.
    s.lines.flush([&](std::string_view line) { emit(s, line); });
    return false;
  }
  return true;
}

void ChildProcesses::close_stream(std::size_t index) {
  ::close(streams_[index].fd);
  streams_.erase(streams_.begin() + static_cast<std::ptrdiff_t>(index));
}

void ChildProcesses::read_from(int fd) {
  for (std::size_t i = 0; i < streams_.size(); ++i) {
    if (streams_[i].fd != fd) continue;
    if (!relay(streams_[i])) close_stream(i);
    return;
  }
}

void ChildProcesses::drain(int pid) {
  for (std::size_t i = 0; i < streams_.size();) {
    if (streams_[i].pid == pid && !relay(streams_[i])) {
      close_stream(i);
    } else {
      ++i;
    }
  }
}

void ChildProcesses::drain_all() {
  while (!streams_.empty()) {
    relay(streams_.back());
    // What a pipe holds once nobody reads it again: the unterminated rest.
    streams_.back().lines.flush([&](std::string_view line) { emit(streams_.back(), line); });
    close_stream(streams_.size() - 1);
  }
}

}  // namespace amc::launch
