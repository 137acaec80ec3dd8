#pragma once
// signcom-player --socket PATH (docs/player.md "Recognizer socket"): the server, the Director over
// the session's planner and the systemd watchdog, opened from the options; the frame loop drives
// them (frame_loop.h, FrameParts). SIGTERM and SIGINT set a flag that ends the loop after the
// current frame; SIGPIPE is ignored. READY=1 goes to $NOTIFY_SOCKET at the first frame (after the
// loop's preroll).

#include <csignal>
#include <iosfwd>
#include <memory>
#include <optional>

#include "signcom/app/frame_loop.h"
#include "signcom/app/options.h"
#include "signcom/app/player.h"
#include "signcom/core/error.h"
#include "signcom/director/director.h"
#include "signcom/ipc/server.h"
#include "signcom/ipc/systemd.h"

namespace signcom::app {

// Seconds a socket session runs when --duration is not given (then exits 0; systemd restarts it).
inline constexpr double kSocketSessionSeconds = 86400.0;

struct SocketSession {
  std::unique_ptr<ipc::Server> server;
  std::optional<director::Director> director;
  ipc::Watchdog systemd = ipc::Watchdog::from_environment();

  // Fills the socket's members of `parts`.
  void attach(FrameParts& parts);
};

// The Director's settings at start, from the options (--camera, --no-gaze).
director::Settings initial_settings(const PlayerOptions& options);

// Installs the signal handlers and opens the server at options.socket (or the inherited socket).
// Errors: the server's (Server::open).
Result<std::unique_ptr<SocketSession>> start_socket(const PlayerOptions& options, const Session& session,
                                                    std::ostream& log);

}  // namespace signcom::app
