#include "amc/launch/notify_socket.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstring>
#include <system_error>

namespace amc::launch {

namespace {
std::atomic<int> sockets_made{0};
}

NotifySocket::NotifySocket() {
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "notify socket");
  const int on = 1;
  if (::setsockopt(fd_, SOL_SOCKET, SO_PASSCRED, &on, sizeof on) != 0) {
    const int e = errno;
    ::close(fd_);
    throw std::system_error(e, std::generic_category(), "notify socket: SO_PASSCRED");
  }
  address_ = "@amc-launch/" + std::to_string(::getpid()) + "/" + std::to_string(sockets_made++);
  sockaddr_un sa{};
  sa.sun_family = AF_UNIX;
  // Abstract: a leading NUL instead of the '@', the rest not NUL-terminated.
  std::memcpy(sa.sun_path + 1, address_.data() + 1, address_.size() - 1);
  const auto length = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + address_.size());
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&sa), length) != 0) {
    const int e = errno;
    ::close(fd_);
    throw std::system_error(e, std::generic_category(), "notify socket: bind " + address_);
  }
}

NotifySocket::~NotifySocket() {
  if (fd_ >= 0) ::close(fd_);
}

bool NotifySocket::receive(Message& message) {
  for (;;) {
    char text[4096];  // systemd's limit for one notify message
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(ucred))];
    iovec iov{text, sizeof text};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT | MSG_CMSG_CLOEXEC);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;  // EAGAIN: nothing queued (other errors: nothing readable either)
    }
    const ucred* cred = nullptr;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_CREDENTIALS &&
          c->cmsg_len == CMSG_LEN(sizeof(ucred))) {
        cred = reinterpret_cast<const ucred*>(CMSG_DATA(c));
      }
    }
    if (cred == nullptr || (msg.msg_flags & MSG_TRUNC) != 0) continue;
    message.pid = cred->pid;
    message.text.assign(text, static_cast<std::size_t>(n));
    return true;
  }
}

}  // namespace amc::launch
