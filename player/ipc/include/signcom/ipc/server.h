#pragma once
// The recognizer socket: a Unix stream socket speaking newline-delimited JSON (docs/protocol.md).
// Threading: the server has no thread. The player's frame thread calls poll(0) once per frame, and
// poll_until() while it waits for the next frame's deadline; it
// accepts connections, reads what is there, dispatches complete lines to the Dispatcher and writes
// what it can, all non-blocking, with bounded work per call (a flooding client cannot stall the
// frame). publish() queues an event to every subscribed client and writes it at once when the socket
// takes it. Every limit is in ServerConfig; a client that breaks one gets an error reply, or an
// `overflow` event and is dropped (outbound queue full), and never affects the others.

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "signcom/core/error.h"
#include "signcom/ipc/dispatcher.h"
#include "signcom/ipc/protocol.h"

namespace signcom::ipc {

struct ServerConfig {
  // Socket file to create. Empty: default_socket_path(). Ignored when a socket is inherited through
  // systemd socket activation (LISTEN_FDS) and use_socket_activation is true.
  std::string socket_path;
  bool use_socket_activation = true;
  std::size_t max_clients = 16;
  std::size_t max_outbound_bytes = 256 * 1024;  // per client, queued and not yet taken by the socket
  ParseLimits limits;
  // Per client and poll() call: at most this many lines handled and bytes read (bounded frame work).
  std::size_t max_lines_per_poll = 16;
  std::size_t max_read_per_poll = 128 * 1024;
  // Peers (SO_PEERCRED) accepted: uid in allowed_uids, or primary gid in allowed_gids, or (when
  // allow_own_uid) the server's own effective uid. Others get an error event and are closed.
  std::vector<uid_t> allowed_uids;
  std::vector<gid_t> allowed_gids;
  bool allow_own_uid = true;
  // Mode of the created socket file.
  unsigned socket_mode = 0660;
};

// $XDG_RUNTIME_DIR/signcom.sock when XDG_RUNTIME_DIR is set and absolute, else /run/signcom/signcom.sock.
std::string default_socket_path();

// Counters for logs and tests.
struct ServerStats {
  std::uint64_t accepted = 0;           // connections accepted
  std::uint64_t refused = 0;            // refused: credentials or client cap
  std::uint64_t dropped = 0;            // closed by the server after overflow
  std::uint64_t requests = 0;           // lines handled
  std::uint64_t request_errors = 0;     // lines that got an error reply
  std::uint64_t events_published = 0;   // publish() calls
};

class Server {
 public:
  // Creates the listening socket: inherited (socket activation) or bound at the configured path (the
  // directory is created 0750 when missing, a stale socket file is replaced, a live one is an error).
  static Result<std::unique_ptr<Server>> open(const ServerConfig& config, Dispatcher& dispatcher);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Waits at most timeout_ms (0: never blocks) for activity, then does the bounded work described
  // above. Returns the number of request lines handled. max_lines_per_client > 0 replaces
  // ServerConfig::max_lines_per_poll for this call (the frame loop's poll just before sampling keeps
  // it small: the rest is served while the loop waits, poll_until).
  std::size_t poll(int timeout_ms = 0, std::size_t max_lines_per_client = 0);
  // The same, waiting at most until CLOCK_MONOTONIC `deadline_ns` (nanosecond resolution: the frame
  // loop serves the socket while it waits for its next frame, IpcPlayer::wait_until). One call does
  // the bounded work of poll() and returns; call it again to keep serving until the deadline.
  std::size_t poll_until(std::int64_t deadline_ns);

  // Queues `event` to every connected client subscribed to its kind, and writes it where the socket
  // takes it now. A client whose queue would overflow gets an overflow event and is dropped.
  void publish(const Event& event);

  // The bound path ("" for an inherited socket whose name is not a path), the listening fd, the
  // number of connected clients.
  const std::string& socket_path() const;
  int listen_fd() const;
  std::size_t client_count() const;
  const ServerStats& stats() const;

  struct Impl;

 private:
  explicit Server(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace signcom::ipc
