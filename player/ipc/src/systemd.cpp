// sd_listen_fds and sd_notify, from their documented protocols (systemd's sd_listen_fds(3) and
// sd_notify(3) man pages), on plain sockets.

#include "signcom/ipc/systemd.h"

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <string>

namespace signcom::ipc {
namespace {

template <class T>
bool parse_decimal(const char* text, T& out) {
  const std::string_view s(text);
  if (s.empty()) return false;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

constexpr long kMaxListenFds = 1024;

}  // namespace

Result<std::vector<int>> parse_listen_fds(const char* listen_pid, const char* listen_fds, pid_t self) {
  std::vector<int> fds;
  if (listen_pid == nullptr || listen_fds == nullptr) return fds;
  long pid = 0;
  if (!parse_decimal(listen_pid, pid) || pid <= 0) {
    return fail(ErrorCode::bad_value, "LISTEN_PID",
                "expected a process id, found \"" + std::string(listen_pid) + "\"");
  }
  if (pid != static_cast<long>(self)) return fds;  // meant for another process
  long n = 0;
  if (!parse_decimal(listen_fds, n) || n < 0 || n > kMaxListenFds) {
    return fail(ErrorCode::bad_value, "LISTEN_FDS",
                "expected a count in [0, 1024], found \"" + std::string(listen_fds) + "\"");
  }
  for (long i = 0; i < n; ++i) fds.push_back(kListenFdsStart + static_cast<int>(i));
  return fds;
}

Result<std::vector<int>> listen_fds() {
  auto fds = parse_listen_fds(std::getenv("LISTEN_PID"), std::getenv("LISTEN_FDS"), getpid());
  unsetenv("LISTEN_PID");
  unsetenv("LISTEN_FDS");
  unsetenv("LISTEN_FDNAMES");
  if (!fds) return fds;
  for (int fd : *fds) {
    const int flags = fcntl(fd, F_GETFD);
    if (flags < 0 || fcntl(fd, F_SETFD, flags | FD_CLOEXEC) < 0) {
      return fail(ErrorCode::io, "LISTEN_FDS",
                  "inherited fd " + std::to_string(fd) + ": " + std::strerror(errno));
    }
  }
  return fds;
}

bool is_unix_stream_listener(int fd) {
  int type = 0;
  int listening = 0;
  socklen_t len = sizeof type;
  if (getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &len) != 0 || type != SOCK_STREAM) return false;
  len = sizeof listening;
  if (getsockopt(fd, SOL_SOCKET, SO_ACCEPTCONN, &listening, &len) != 0 || listening == 0) return false;
  sockaddr_un addr{};
  len = sizeof addr;
  if (getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return false;
  return addr.sun_family == AF_UNIX;
}

Result<bool> notify_to(std::string_view notify_socket, std::string_view state) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (notify_socket.size() < 2 || notify_socket.size() >= sizeof addr.sun_path ||
      (notify_socket[0] != '/' && notify_socket[0] != '@')) {
    return fail(ErrorCode::bad_value, "NOTIFY_SOCKET",
                "expected an absolute path or @abstract name shorter than 108 bytes, found \"" +
                    std::string(notify_socket) + "\"");
  }
  std::memcpy(addr.sun_path, notify_socket.data(), notify_socket.size());
  if (addr.sun_path[0] == '@') addr.sun_path[0] = '\0';
  const auto addr_len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + notify_socket.size() +
                                               (notify_socket[0] == '/' ? 1 : 0));
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return fail(ErrorCode::io, "NOTIFY_SOCKET", std::string("socket: ") + std::strerror(errno));
  const ssize_t sent = sendto(fd, state.data(), state.size(), MSG_NOSIGNAL | MSG_DONTWAIT,
                              reinterpret_cast<const sockaddr*>(&addr), addr_len);
  const int err = errno;
  close(fd);
  if (sent < 0 || static_cast<std::size_t>(sent) != state.size()) {
    return fail(ErrorCode::io, "NOTIFY_SOCKET " + std::string(notify_socket),
                std::string("sendto: ") + (sent < 0 ? std::strerror(err) : "short datagram"));
  }
  return true;
}

Result<bool> notify(std::string_view state) {
  const char* path = std::getenv("NOTIFY_SOCKET");
  if (path == nullptr || *path == '\0') return false;
  return notify_to(path, state);
}

std::optional<std::int64_t> watchdog_period_ns() {
  const char* usec = std::getenv("WATCHDOG_USEC");
  if (usec == nullptr) return std::nullopt;
  if (const char* pid = std::getenv("WATCHDOG_PID"); pid != nullptr) {
    long p = 0;
    if (!parse_decimal(pid, p) || p != static_cast<long>(getpid())) return std::nullopt;
  }
  std::int64_t us = 0;
  if (!parse_decimal(usec, us) || us <= 0 || us > std::int64_t{1} << 40) return std::nullopt;
  return us * 1000;
}

bool Watchdog::tick(std::int64_t now_ns) {
  if (!period_ns_) return false;
  if (sent_once_ && now_ns - last_ns_ < *period_ns_ / 2) return false;
  sent_once_ = true;
  last_ns_ = now_ns;
  return notify("WATCHDOG=1").value_or(false);
}

}  // namespace signcom::ipc
