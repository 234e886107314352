#include "amc/launch/child_processes.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstring>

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

// Only async-signal-safe calls from here to exec: the child of fork() of a
// process that may have other threads must not allocate or take locks.
[[noreturn]] void exec_child(pid_t parent, int devnull, int out, int err, int status_fd, const char* path,
                             char* const argv[]) {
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
    const int e = errno;
    write_all(status_fd, reinterpret_cast<const char*>(&e), sizeof e);
    ::_exit(127);
  }
  ::execv(path, argv);
  const int e = errno;
  write_all(status_fd, reinterpret_cast<const char*>(&e), sizeof e);
  ::_exit(127);
}

}  // namespace

ChildProcesses::ChildProcesses(int out_fd, int err_fd) : out_fd_(out_fd), err_fd_(err_fd) {}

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
  if (pid == 0) exec_child(parent, devnull, out[1], err[1], status[1], path.c_str(), argv.data());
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

  // The status pipe closes on a successful exec (O_CLOEXEC) or carries errno.
  int exec_errno = 0;
  ssize_t n = 0;
  do {
    n = ::read(status[0], &exec_errno, sizeof exec_errno);
  } while (n < 0 && errno == EINTR);
  if (n == static_cast<ssize_t>(sizeof exec_errno)) {
    while (::waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
    }
    close_all();
    return {-1, "cannot execute " + path + ": " + std::strerror(exec_errno)};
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
