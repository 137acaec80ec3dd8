#pragma once
// The recognizer socket: a Unix stream socket speaking newline-delimited JSON (docs/protocol.md).
// The server is transport only. It accepts connections, reads what is there and parses complete
// lines into requests, which it queues in arrival order; next_request() hands them over one at a
// time. It answers by itself only what concerns the connection (malformed lines, subscribe,
// unsubscribe, ping), and it does so as those requests come out of the queue, so that every client
// gets its replies in the order of its requests. Everything else is answered by the caller through
// reply() / reply_error(); publish() and publish_accepted() queue an event to every subscribed client
// and write it at once where the socket takes it. Nothing in the server calls back into the player.
//
// Threading: the server has no thread; one thread (the player's frame thread) makes every call.
// poll() and poll_until() do bounded work per call (a flooding client cannot stall the frame).
// Every limit is in ServerConfig; a client that breaks one gets an error reply, or an `overflow`
// event and is dropped (outbound queue full), and never affects the others.

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "signcom/core/error.h"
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
  std::uint64_t accepted = 0;          // connections accepted
  std::uint64_t refused = 0;           // refused: credentials or client cap
  std::uint64_t dropped = 0;           // closed by the server after overflow
  std::uint64_t requests = 0;          // lines handled
  std::uint64_t request_errors = 0;    // lines that got an error reply
  std::uint64_t events_published = 0;  // publish() calls
};

// A connection's identity: never reused while the server lives (0 is no client).
using ClientId = std::uint32_t;

// One parsed request line, or the parse failure of one line, with the client that sent it.
struct Incoming {
  ClientId client = 0;
  std::optional<std::int64_t> request_id;  // as ParseFailure keeps it for a malformed line
  std::optional<Command> command;          // empty: the line did not parse (`error` says why)
  Error error;
};

// The `stats` reply's data: the server's counters and the player's `player` object (JSON text).
std::string stats_json(const ServerStats& stats, std::size_t clients, std::string_view player_json);

class Server {
 public:
  // Creates the listening socket: inherited (socket activation) or bound at the configured path (the
  // directory is created 0750 when missing, a stale socket file is replaced, a live one is an error).
  static Result<std::unique_ptr<Server>> open(const ServerConfig& config);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Waits at most timeout_ms (0: never blocks) for activity, then accepts, reads, writes and parses
  // the lines there are into the request queue, at most max_lines_per_client lines per client (0:
  // ServerConfig::max_lines_per_poll). Returns the number of lines parsed. The caller takes the
  // requests (next_request) after each call.
  std::size_t poll(int timeout_ms = 0, std::size_t max_lines_per_client = 0);
  // The same, waiting at most until CLOCK_MONOTONIC `deadline_ns` (nanosecond resolution: the frame
  // loop serves the socket while it waits for its next frame). One call does the bounded work of
  // poll() and returns; call it again to keep serving until the deadline.
  std::size_t poll_until(std::int64_t deadline_ns);

  // The next queued request for the caller to answer, in arrival order, or null when none is left.
  // The requests the server answers itself are answered here as they come out of the queue, and
  // skipped. The pointer is valid until the next call of next_request(), poll() or poll_until().
  const Incoming* next_request();

  // The reply to a request of `client`: success with `data_json` (one JSON value), or `error`. A
  // client that has gone since is skipped.
  void reply(ClientId client, std::optional<std::int64_t> request_id, std::string_view data_json);
  void reply_error(ClientId client, std::optional<std::int64_t> request_id, const Error& error);

  // Queues `event` to every connected client subscribed to its kind, and writes it where the socket
  // takes it now. A client whose queue would overflow gets an overflow event and is dropped.
  void publish(const Event& event);
  // The `accepted` event of a planned say / replace (append_accepted_event).
  void publish_accepted(const PlanSummary& plan, std::int64_t received_ns,
                        std::optional<std::int64_t> request_id);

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
