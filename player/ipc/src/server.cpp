// The socket server: accept, read, split and parse lines into the request queue, queue and write
// replies and events; all non-blocking and bounded per poll() call. See server.h for the threading contract
// and docs/protocol.md for limits.

#include "signcom/ipc/server.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <utility>

#include "signcom/ipc/systemd.h"
#include "signcom/platform/clock.h"

namespace signcom::ipc {
namespace {

constexpr std::size_t kReadChunk = 16 * 1024;
constexpr std::size_t kMaxAcceptsPerPoll = 8;
constexpr int kListenBacklog = 16;
// How long an overflowed client has to read its overflow event before it is closed anyway.
constexpr std::int64_t kOverflowGraceNs = 1'000'000'000;

struct Client {
  int fd = -1;
  std::uint32_t id = 0;
  uid_t uid = 0;
  gid_t gid = 0;
  pid_t pid = 0;
  std::string in;   // bytes read and not handled yet: complete lines and at most one partial line
  std::string out;  // bytes queued; out[0, out_sent) are already written
  std::size_t out_sent = 0;
  EventMask events = kAllEvents;
  bool discarding = false;   // skipping the rest of an over-long line up to its newline
  bool read_closed = false;  // the peer shut its writing side: nothing more to read, events still go out
  bool drop = false;         // close at the end of this poll
  bool overflowed = false;   // the overflow event is queued: close once it is written
  std::int64_t overflow_deadline_ns = 0;

  std::size_t queued() const { return out.size() - out_sent; }
  bool has_line() const { return in.find('\n') != std::string::npos; }
};

std::string errno_text(std::string_view what) {
  return std::string(what) + ": " + std::strerror(errno);
}

// Writes a one-line notice to a connection that is being refused, without blocking, then closes it.
void refuse(int fd, std::string_view message) {
  Event e;
  e.kind = EventKind::error;
  e.message = message;
  std::string line;
  append_event(line, e);
  [[maybe_unused]] ssize_t n = send(fd, line.data(), line.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
  close(fd);
}

bool set_nonblocking(int fd) {
  const int flags = fcntl(fd, F_GETFL);
  return flags >= 0 && fcntl(fd, F_SETFL, flags | O_NONBLOCK) == 0;
}

Result<int> bind_socket(const std::string& path, unsigned mode) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof addr.sun_path) {
    return fail(ErrorCode::bad_value, path,
                "socket path of " + std::to_string(path.size()) + " bytes; expected 1 to " +
                    std::to_string(sizeof addr.sun_path - 1));
  }
  std::memcpy(addr.sun_path, path.data(), path.size());
  // The directory: created 0750 when missing, so that the socket is never reachable with a wider mode
  // between bind() and chmod().
  if (const auto slash = path.rfind('/'); slash != std::string::npos && slash > 0) {
    const std::string dir = path.substr(0, slash);
    struct stat st {};
    if (stat(dir.c_str(), &st) != 0) {
      if (mkdir(dir.c_str(), 0750) != 0 && errno != EEXIST)
        return fail(ErrorCode::io, dir, errno_text("mkdir"));
    } else if (!S_ISDIR(st.st_mode)) {
      return fail(ErrorCode::io, dir, "exists and is not a directory");
    }
  }
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return fail(ErrorCode::io, path, errno_text("socket"));
  struct stat st {};
  if (lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      close(fd);
      return fail(ErrorCode::io, path, "exists and is not a socket; refusing to replace it");
    }
    // A socket file: live if someone accepts on it, stale otherwise.
    const int probe = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const bool live =
        probe >= 0 && connect(probe, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
    if (probe >= 0) close(probe);
    if (live) {
      close(fd);
      return fail(ErrorCode::io, path, "another server is listening on this socket");
    }
    unlink(path.c_str());
  }
  if (bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const Error e{ErrorCode::io, path, errno_text("bind")};
    close(fd);
    return std::unexpected(e);
  }
  if (chmod(path.c_str(), static_cast<mode_t>(mode)) != 0 || listen(fd, kListenBacklog) != 0) {
    const Error e{ErrorCode::io, path, errno_text("chmod/listen")};
    close(fd);
    unlink(path.c_str());
    return std::unexpected(e);
  }
  return fd;
}

}  // namespace

std::string default_socket_path() {
  const char* xdg = std::getenv("XDG_RUNTIME_DIR");
  if (xdg != nullptr && xdg[0] == '/') return std::string(xdg) + "/signcom.sock";
  return "/run/signcom/signcom.sock";
}

std::string stats_json(const ServerStats& stats, std::size_t clients, std::string_view player_json) {
  std::string s = "{\"server\":{\"clients\":" + std::to_string(clients);
  s += ",\"accepted\":" + std::to_string(stats.accepted) + ",\"refused\":" + std::to_string(stats.refused);
  s += ",\"dropped\":" + std::to_string(stats.dropped) + ",\"requests\":" + std::to_string(stats.requests);
  s += ",\"request_errors\":" + std::to_string(stats.request_errors);
  s += ",\"events_published\":" + std::to_string(stats.events_published) + "},\"player\":";
  s += player_json;
  return s + "}";
}

struct Server::Impl {
  ServerConfig config;
  int listen_fd = -1;
  bool owns_path = false;  // unlink the socket file on close
  std::string path;
  std::vector<Client> clients;       // max_clients slots; fd -1 is a free slot
  std::vector<pollfd> pollfds;       // 1 + max_clients, reused
  std::vector<std::size_t> slot_of;  // pollfds[i + 1] -> clients slot
  std::string scratch;               // one encoded line, reused
  // Parsed requests in arrival order; [requests_next, size) are not taken yet. Reused: cleared once
  // every request was taken.
  std::vector<Incoming> requests;
  std::size_t requests_next = 0;
  std::uint32_t next_client_id = 1;
  std::size_t connected = 0;
  ServerStats stats;

  explicit Impl(const ServerConfig& c) : config(c) {
    clients.resize(config.max_clients);
    pollfds.reserve(config.max_clients + 1);
    slot_of.reserve(config.max_clients);
    scratch.reserve(4096);
    requests.reserve(config.max_clients * config.max_lines_per_poll);
  }

  ~Impl() {
    for (auto& c : clients) close_client(c);
    if (listen_fd >= 0) close(listen_fd);
    if (owns_path) unlink(path.c_str());
  }

  void close_client(Client& c) {
    if (c.fd < 0) return;
    close(c.fd);
    c = Client{};
    --connected;
  }

  bool peer_allowed(uid_t uid, gid_t gid) const {
    if (config.allow_own_uid && uid == geteuid()) return true;
    return std::ranges::find(config.allowed_uids, uid) != config.allowed_uids.end() ||
           std::ranges::find(config.allowed_gids, gid) != config.allowed_gids.end();
  }

  void accept_clients() {
    for (std::size_t n = 0; n < kMaxAcceptsPerPoll; ++n) {
      const int fd = accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) return;  // EAGAIN, or a connection that died before accept: nothing to do
      ucred cred{};
      socklen_t len = sizeof cred;
      if (getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len) != 0) {
        ++stats.refused;
        refuse(fd, "peer credentials unavailable");
        continue;
      }
      if (!peer_allowed(cred.uid, cred.gid)) {
        ++stats.refused;
        refuse(fd, "peer uid " + std::to_string(cred.uid) + " gid " + std::to_string(cred.gid) +
                       " is not in the allow-list");
        continue;
      }
      auto slot = std::ranges::find_if(clients, [](const Client& c) { return c.fd < 0; });
      if (slot == clients.end()) {
        ++stats.refused;
        refuse(fd, "too many clients (" + std::to_string(config.max_clients) + " connected)");
        continue;
      }
      slot->fd = fd;
      slot->id = next_client_id++;
      slot->uid = cred.uid;
      slot->gid = cred.gid;
      slot->pid = cred.pid;
      ++connected;
      ++stats.accepted;
    }
  }

  // Writes what the socket takes now. A write error drops the client.
  void flush(Client& c) {
    while (c.queued() > 0) {
      const ssize_t n = send(c.fd, c.out.data() + c.out_sent, c.queued(), MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n < 0) {
        if (errno == EINTR) continue;
        if (errno != EAGAIN && errno != EWOULDBLOCK) c.drop = true;
        break;
      }
      c.out_sent += static_cast<std::size_t>(n);
    }
    if (c.out_sent == c.out.size()) {
      c.out.clear();
      c.out_sent = 0;
      if (c.overflowed) c.drop = true;
    } else if (c.out_sent > c.out.size() / 2) {
      c.out.erase(0, c.out_sent);
      c.out_sent = 0;
    }
  }

  // Queues one line; a client whose queue would pass the bound gets the overflow event (beyond the
  // bound, best effort) and is dropped.
  // Queues one line. A client whose queue would pass the bound loses what is queued (after the line
  // being written, so the stream stays whole lines), gets the overflow event, and is closed once that
  // is written or kOverflowGraceNs has passed; nothing more is read from it or queued to it.
  void queue(Client& c, std::string_view line) {
    if (c.drop || c.overflowed) return;
    if (c.queued() + line.size() <= config.max_outbound_bytes) {
      c.out += line;
      return;
    }
    std::size_t keep = c.out_sent;
    if (keep > 0 && c.out[keep - 1] != '\n') {
      const auto nl = c.out.find('\n', keep);
      keep = nl == std::string::npos ? c.out.size() : nl + 1;
    }
    c.out.resize(keep);
    Event e;
    e.kind = EventKind::overflow;
    e.message = "outbound queue full: the client does not read; closing the connection";
    append_event(c.out, e);
    c.overflowed = true;
    c.overflow_deadline_ns = platform::monotonic_ns() + kOverflowGraceNs;
    c.in.clear();
    ++stats.dropped;
    flush(c);
  }

  void reply_error(Client& c, std::optional<std::int64_t> id, const Error& e) {
    ++stats.request_errors;
    scratch.clear();
    append_error_reply(scratch, id, e);
    queue(c, scratch);
  }

  void reply_ok(Client& c, std::optional<std::int64_t> id, std::string_view data) {
    scratch.clear();
    append_success_reply(scratch, id, data);
    queue(c, scratch);
  }

  void broadcast(std::string_view line, EventKind kind) {
    for (auto& c : clients) {
      if (c.fd >= 0 && !c.drop && (c.events & event_bit(kind)) != 0) {
        queue(c, line);
        flush(c);
      }
    }
  }

  static std::string mask_json(EventMask mask) {
    std::string s = "{\"events\":[";
    bool first = true;
    for (std::size_t k = 0; k < kEventKindCount; ++k) {
      if ((mask & (EventMask{1} << k)) == 0) continue;
      if (!first) s += ',';
      first = false;
      append_json_string(s, to_string(static_cast<EventKind>(k)));
    }
    return s + "]}";
  }

  Client* find_client(ClientId id) {
    auto c = std::ranges::find_if(clients, [id](const Client& k) { return k.fd >= 0 && k.id == id; });
    return c == clients.end() || c->drop ? nullptr : &*c;
  }

  void handle_line(Client& c, std::string_view line, std::int64_t received_ns) {
    ++stats.requests;
    Incoming& in = requests.emplace_back();
    in.client = c.id;
    auto request = parse_request(line, config.limits, received_ns);
    if (!request) {
      in.request_id = request.error().request_id;
      in.error = std::move(request.error().error);
      return;
    }
    in.request_id = request->request_id;
    in.command.emplace(std::move(request->command));
    if (auto* say = std::get_if<SayCommand>(&*in.command)) say->say.client = c.id;
    if (auto* rep = std::get_if<ReplaceCommand>(&*in.command)) rep->say.client = c.id;
  }

  // Answers `in` when it is the server's own (a malformed line, subscribe, unsubscribe, ping).
  bool answer_own(const Incoming& in) {
    Client* c = find_client(in.client);
    if (!in.command) {
      if (c != nullptr) reply_error(*c, in.request_id, in.error);
      return true;
    }
    if (const auto* sub = std::get_if<SubscribeCommand>(&*in.command)) {
      if (c != nullptr) {
        c->events |= sub->events;
        reply_ok(*c, in.request_id, mask_json(c->events));
      }
      return true;
    }
    if (const auto* unsub = std::get_if<UnsubscribeCommand>(&*in.command)) {
      if (c != nullptr) {
        c->events &= ~unsub->events;
        reply_ok(*c, in.request_id, mask_json(c->events));
      }
      return true;
    }
    if (std::holds_alternative<PingCommand>(*in.command)) {
      if (c != nullptr)
        reply_ok(*c, in.request_id, "{\"now_ns\":" + std::to_string(platform::monotonic_ns()) + "}");
      return true;
    }
    return false;
  }

  void close_dropped() {
    for (auto& c : clients) {
      if (c.fd >= 0 && c.drop) close_client(c);
    }
  }

  // Handles complete lines of c.in, up to `budget`. Whitespace-only lines are skipped silently.
  std::size_t handle_lines(Client& c, std::size_t budget, std::int64_t received_ns) {
    std::size_t handled = 0;
    std::size_t start = 0;
    while (handled < budget && !c.drop) {
      const auto nl = c.in.find('\n', start);
      if (nl == std::string::npos) break;
      const std::string_view line(c.in.data() + start, nl - start);
      start = nl + 1;
      if (line.find_first_not_of(" \t\r") == std::string_view::npos) continue;
      handle_line(c, line, received_ns);
      ++handled;
    }
    c.in.erase(0, start);
    // A partial line longer than the cap: refuse it now and skip the rest of it up to its newline.
    if (!c.in.empty() && !c.has_line() && c.in.size() > config.limits.max_line_bytes) {
      reply_error(c, std::nullopt,
                  Error{ErrorCode::out_of_bounds, "line",
                        "line longer than " + std::to_string(config.limits.max_line_bytes) +
                            " bytes; discarded up to its newline"});
      c.in.clear();
      c.discarding = true;
    }
    return handled;
  }

  // Appends bytes read to c.in, skipping those of a line being discarded.
  void take(Client& c, std::string_view bytes) {
    if (c.discarding) {
      const auto nl = bytes.find('\n');
      if (nl == std::string_view::npos) return;
      c.discarding = false;
      bytes.remove_prefix(nl + 1);
    }
    c.in.append(bytes);
  }

  std::size_t serve(Client& c, short revents, std::size_t max_lines) {
    std::size_t handled = 0;
    const std::int64_t now = platform::monotonic_ns();
    // Lines left over from an earlier poll go first.
    handled += handle_lines(c, max_lines, now);
    if (c.overflowed) {
      flush(c);
      if (platform::monotonic_ns() > c.overflow_deadline_ns) c.drop = true;
      return 0;
    }
    if ((revents & (POLLIN | POLLHUP | POLLERR)) != 0 && !c.read_closed) {
      char buf[kReadChunk];
      std::size_t read_total = 0;
      while (!c.drop && handled < max_lines && read_total < config.max_read_per_poll) {
        const ssize_t n = recv(c.fd, buf, sizeof buf, MSG_DONTWAIT);
        if (n < 0) {
          if (errno == EINTR) continue;
          if (errno != EAGAIN && errno != EWOULDBLOCK) c.drop = true;
          break;
        }
        if (n == 0) {
          c.read_closed = true;
          break;
        }
        read_total += static_cast<std::size_t>(n);
        take(c, std::string_view(buf, static_cast<std::size_t>(n)));
        handled += handle_lines(c, max_lines - handled, platform::monotonic_ns());
      }
    }
    if (c.read_closed && !c.has_line() && !c.in.empty() && !c.drop) {
      if (c.in.find_first_not_of(" \t\r") != std::string::npos) {
        reply_error(c, std::nullopt,
                    Error{ErrorCode::truncated, "line",
                          "the stream ended inside a line of " + std::to_string(c.in.size()) +
                              " bytes; expected it to end with a newline"});
      }
      c.in.clear();
    }
    flush(c);
    // A peer that shut only its writing side (socat, `nc -N`) still reads: it keeps its events until it
    // closes, which poll reports as POLLHUP.
    if (c.read_closed && (revents & (POLLHUP | POLLERR)) != 0) c.drop = true;
    return handled;
  }

  // timeout: null waits without limit, {0, 0} never blocks.
  std::size_t poll_once(const timespec* timeout, std::size_t max_lines) {
    pollfds.clear();
    slot_of.clear();
    pollfds.push_back({listen_fd, POLLIN, 0});
    bool pending = false;
    for (std::size_t i = 0; i < clients.size(); ++i) {
      Client& c = clients[i];
      if (c.fd < 0) continue;
      short events = c.read_closed || c.overflowed ? 0 : POLLIN;
      if (c.queued() > 0) events = static_cast<short>(events | POLLOUT);
      pending = pending || c.has_line();
      pollfds.push_back({c.fd, events, 0});
      slot_of.push_back(i);
    }
    static constexpr timespec kNow{0, 0};
    const int ready = ::ppoll(pollfds.data(), pollfds.size(), pending ? &kNow : timeout, nullptr);
    if (ready < 0) return 0;  // EINTR: nothing done, the next frame retries
    std::size_t handled = 0;
    for (std::size_t k = 1; k < pollfds.size(); ++k) {
      Client& c = clients[slot_of[k - 1]];
      const short rev = pollfds[k].revents;
      if ((rev & POLLNVAL) != 0) {
        c.drop = true;
      } else if (rev != 0 || c.has_line() || c.overflowed) {
        handled += serve(c, rev, max_lines);
      }
    }
    for (auto& c : clients) {
      if (c.fd >= 0 && c.drop) close_client(c);
    }
    if ((pollfds[0].revents & POLLIN) != 0) accept_clients();
    return handled;
  }
};

Result<std::unique_ptr<Server>> Server::open(const ServerConfig& config) {
  assert(config.max_clients > 0 && config.max_outbound_bytes > 0);
  auto impl = std::make_unique<Impl>(config);
  if (config.use_socket_activation) {
    auto fds = listen_fds();
    if (!fds) return std::unexpected(fds.error());
    for (int fd : *fds) {
      if (!is_unix_stream_listener(fd)) continue;
      if (!set_nonblocking(fd)) return fail(ErrorCode::io, "LISTEN_FDS", errno_text("fcntl"));
      impl->listen_fd = fd;
      sockaddr_un addr{};
      socklen_t len = sizeof addr;
      if (getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0 && addr.sun_path[0] == '/') {
        impl->path.assign(addr.sun_path, strnlen(addr.sun_path, sizeof addr.sun_path));
      }
      break;
    }
  }
  if (impl->listen_fd < 0) {
    impl->path = config.socket_path.empty() ? default_socket_path() : config.socket_path;
    auto fd = bind_socket(impl->path, config.socket_mode);
    if (!fd) return std::unexpected(fd.error());
    impl->listen_fd = *fd;
    impl->owns_path = true;
  }
  return std::unique_ptr<Server>(new Server(std::move(impl)));
}

Server::Server(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Server::~Server() = default;

std::size_t Server::poll(int timeout_ms, std::size_t max_lines_per_client) {
  const std::size_t budget =
      max_lines_per_client > 0 ? max_lines_per_client : impl_->config.max_lines_per_poll;
  if (timeout_ms < 0) return impl_->poll_once(nullptr, budget);
  const timespec ts{timeout_ms / 1000, static_cast<long>(timeout_ms % 1000) * 1'000'000};
  return impl_->poll_once(&ts, budget);
}

std::size_t Server::poll_until(std::int64_t deadline_ns) {
  const std::int64_t left = std::max<std::int64_t>(0, deadline_ns - platform::monotonic_ns());
  const timespec ts{static_cast<time_t>(left / 1'000'000'000), static_cast<long>(left % 1'000'000'000)};
  return impl_->poll_once(&ts, impl_->config.max_lines_per_poll);
}

const Incoming* Server::next_request() {
  Impl& m = *impl_;
  while (m.requests_next < m.requests.size()) {
    const Incoming& in = m.requests[m.requests_next++];
    if (!m.answer_own(in)) return &in;
  }
  m.requests.clear();
  m.requests_next = 0;
  m.close_dropped();
  return nullptr;
}

void Server::reply(ClientId client, std::optional<std::int64_t> request_id, std::string_view data_json) {
  if (Client* c = impl_->find_client(client)) {
    impl_->reply_ok(*c, request_id, data_json);
    impl_->flush(*c);
  }
}

void Server::reply_error(ClientId client, std::optional<std::int64_t> request_id, const Error& error) {
  if (Client* c = impl_->find_client(client)) {
    impl_->reply_error(*c, request_id, error);
    impl_->flush(*c);
  }
}

void Server::publish(const Event& event) {
  ++impl_->stats.events_published;
  impl_->scratch.clear();
  append_event(impl_->scratch, event);
  impl_->broadcast(impl_->scratch, event.kind);
  impl_->close_dropped();
}

void Server::publish_accepted(const PlanSummary& plan, std::int64_t received_ns,
                              std::optional<std::int64_t> request_id) {
  impl_->scratch.clear();
  append_accepted_event(impl_->scratch, plan, received_ns, request_id);
  impl_->broadcast(impl_->scratch, EventKind::accepted);
  impl_->close_dropped();
}

const std::string& Server::socket_path() const {
  return impl_->path;
}
int Server::listen_fd() const {
  return impl_->listen_fd;
}
std::size_t Server::client_count() const {
  return impl_->connected;
}
const ServerStats& Server::stats() const {
  return impl_->stats;
}

}  // namespace signcom::ipc
