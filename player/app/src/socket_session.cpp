#include "socket_session.h"

#include <signal.h>

#include <ostream>

#include "signcom/platform/clock.h"

namespace signcom::app {
namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_stop_signal(int) {
  g_stop = 1;
}

std::int64_t clock_ns() {
  return platform::monotonic_ns();
}

}  // namespace

void SocketSession::attach(FrameParts& parts) {
  parts.server = server.get();
  parts.director = director ? &*director : nullptr;
  parts.systemd = &systemd;
  parts.stop_flag = &g_stop;
}

director::Settings initial_settings(const PlayerOptions& options) {
  director::Settings s;
  s.camera = options.camera;
  s.gaze = options.gaze ? director::Gaze::generated : director::Gaze::off;
  return s;
}

Result<std::unique_ptr<SocketSession>> start_socket(const PlayerOptions& options, const Session& session,
                                                    std::ostream& log) {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  struct sigaction ign {};
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  sigaction(SIGPIPE, &ign, nullptr);

  ipc::ServerConfig config;
  config.socket_path = options.socket.value_or("");
  config.max_clients = options.socket_max_clients;
  config.allowed_uids.assign(options.socket_allow_uids.begin(), options.socket_allow_uids.end());
  config.allowed_gids.assign(options.socket_allow_gids.begin(), options.socket_allow_gids.end());
  config.allow_own_uid = options.socket_allow_own_uid;
  auto server = ipc::Server::open(config);
  if (!server) return std::unexpected(server.error());
  auto s = std::make_unique<SocketSession>();
  s->server = std::move(*server);
  director::DirectorConfig dc;
  dc.fps = options.fps;
  dc.settings = initial_settings(options);
  dc.clock = &clock_ns;
  s->director.emplace(*session.planner, std::move(dc));
  const std::string& path = s->server->socket_path();
  log << "signcom-player: listening on " << (path.empty() ? std::string("an inherited socket") : path) << '\n'
      << std::flush;
  return s;
}

}  // namespace signcom::app
