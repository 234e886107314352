// The service manager's end of the sd_notify protocol: one datagram socket
// whose address every child gets as NOTIFY_SOCKET; each message arrives with
// the sender's pid (SO_PASSCRED), as systemd reads them.
#pragma once

#include <string>

namespace amc::launch {

class NotifySocket {
 public:
  // Binds an abstract-namespace socket "@amc-launch/<pid>/<n>" (nothing on
  // the file system to clean up); throws std::system_error.
  NotifySocket();
  ~NotifySocket();
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;

  int fd() const { return fd_; }
  // The NOTIFY_SOCKET value ("@amc-launch/...").
  const std::string& address() const { return address_; }

  struct Message {
    int pid = 0;       // the sender, from its credentials
    std::string text;  // "READY=1\nSTATUS=..."
  };
  // The next queued message without blocking; false when there is none.
  // Messages without credentials or larger than a datagram limit are skipped.
  bool receive(Message& message);

 private:
  int fd_ = -1;
  std::string address_;
};

}  // namespace amc::launch
