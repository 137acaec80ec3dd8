#pragma once
// The two systemd protocols the player speaks, implemented on plain sockets (no libsystemd):
// socket activation (sd_listen_fds: LISTEN_PID, LISTEN_FDS, fds from 3) and service notification
// (sd_notify: a datagram to $NOTIFY_SOCKET, READY=1, WATCHDOG=1, STATUS=...).

#include <sys/types.h>

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "signcom/core/error.h"

namespace signcom::ipc {

// The first inherited file descriptor (SD_LISTEN_FDS_START).
inline constexpr int kListenFdsStart = 3;

// Parses LISTEN_PID / LISTEN_FDS values: the fds passed when listen_pid equals `self`, none when
// either variable is absent or names another process. bad_value for a malformed number.
Result<std::vector<int>> parse_listen_fds(const char* listen_pid, const char* listen_fds, pid_t self);

// The inherited fds of this process (and unsets LISTEN_PID, LISTEN_FDS, LISTEN_FDNAMES so children do
// not see them); each is made close-on-exec.
Result<std::vector<int>> listen_fds();

// True when `fd` is a listening AF_UNIX stream socket.
bool is_unix_stream_listener(int fd);

// Sends `state` ("READY=1", "WATCHDOG=1", "STATUS=...") to $NOTIFY_SOCKET ("/path" or "@abstract").
// Returns false when NOTIFY_SOCKET is unset (not run by systemd), an io Error when sending failed.
// Never blocks.
Result<bool> notify(std::string_view state);
Result<bool> notify_to(std::string_view notify_socket, std::string_view state);

// The watchdog period asked by systemd (WATCHDOG_USEC, for this process per WATCHDOG_PID), if any.
std::optional<std::int64_t> watchdog_period_ns();

// Sends WATCHDOG=1 every half period. Call tick() from the frame loop; it sends at most one datagram.
class Watchdog {
 public:
  explicit Watchdog(std::optional<std::int64_t> period_ns) : period_ns_(period_ns) {}
  static Watchdog from_environment() { return Watchdog(watchdog_period_ns()); }
  bool enabled() const { return period_ns_.has_value(); }
  // Returns true when it sent a keep-alive.
  bool tick(std::int64_t now_ns);

 private:
  std::optional<std::int64_t> period_ns_;
  std::int64_t last_ns_ = 0;
  bool sent_once_ = false;
};

}  // namespace signcom::ipc
