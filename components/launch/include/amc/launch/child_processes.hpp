// The real ProcessSpawner: fork/exec with each child in its own process
// group and bound to the launcher's life, and the relay that re-emits the
// children's output lines as "[name] line".
#pragma once

#include <poll.h>
#include <unistd.h>

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "amc/launch/launcher.hpp"

namespace amc::launch {

// Splits a byte stream into lines. A line longer than max_line bytes is
// passed on in pieces, so a child that never writes a newline cannot make the
// launcher hold unbounded memory.
class LineBuffer {
 public:
  static constexpr std::size_t max_line = 16384;

  // Calls emit(line) for each complete line, without its '\n'.
  template <class Emit>
  void feed(std::string_view bytes, Emit&& emit) {
    for (const char c : bytes) {
      if (c == '\n') {
        emit(std::string_view(partial_));
        partial_.clear();
        continue;
      }
      partial_.push_back(c);
      if (partial_.size() >= max_line) {
        emit(std::string_view(partial_));
        partial_.clear();
      }
    }
  }

  // At the end of the stream: the unterminated rest, if there is one.
  template <class Emit>
  void flush(Emit&& emit) {
    if (partial_.empty()) return;
    emit(std::string_view(partial_));
    partial_.clear();
  }

 private:
  std::string partial_;
};

class ChildProcesses final : public ProcessSpawner {
 public:
  // Lines from a child's stdout go to out_fd, from its stderr to err_fd, each
  // as "[name] line" in one write(2) so they never interleave.
  // With a notify_socket, every child gets NOTIFY_SOCKET (and WATCHDOG_USEC,
  // WATCHDOG_PID when its spec has a watchdog), as systemd hands them out.
  explicit ChildProcesses(int out_fd = STDOUT_FILENO, int err_fd = STDERR_FILENO, std::string notify_socket = {});
  // Closes the pipes. Stops no process: that is the Launcher's job, and each
  // child dies with the launcher anyway (PR_SET_PDEATHSIG).
  ~ChildProcesses() override;
  ChildProcesses(const ChildProcesses&) = delete;
  ChildProcesses& operator=(const ChildProcesses&) = delete;

  // The child runs the executable with stdin on /dev/null, stdout and stderr
  // on pipes to this relay, in a new process group (so a terminal's Ctrl-C
  // reaches only the launcher, which then stops the children in order), with
  // SIGKILL as its parent-death signal and default signal dispositions, on
  // the spec's CPUs (cpu_affinity) when it names some.
  // An exec failure is reported here as an error, not as a child exit.
  Result spawn(const ComponentSpec& spec) override;
  // To the child's process group while it leads one, else to the child.
  void signal(int pid, int sig) override;

  // The open pipes, to poll for POLLIN.
  void append_poll_fds(std::vector<pollfd>& fds) const;
  // Relays what `fd` has now; at its end, the unterminated rest, then closes it.
  void read_from(int fd);
  // Relays what the pipes of `pid` hold now, without blocking: call it before
  // reporting that pid's exit, so its last lines come before the report.
  void drain(int pid);
  // Relays what every pipe holds now and closes them all (at exit).
  void drain_all();
  std::size_t open_pipes() const { return streams_.size(); }

 private:
  struct Stream {
    int fd;
    int pid;
    std::string prefix;  // "[name] "
    int target;
    LineBuffer lines;
  };
  // Reads until the pipe is empty (or a bounded amount); false at the end of the stream.
  bool relay(Stream& s);
  void emit(const Stream& s, std::string_view line) const;
  void close_stream(std::size_t index);

  int out_fd_;
  int err_fd_;
  std::string notify_socket_;
  std::vector<Stream> streams_;
};

}  // namespace amc::launch
