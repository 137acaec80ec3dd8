// signcom-ipc-echo-server: the real ipc::Server with the stand-in planner behind it, driven by a
// 60 Hz frame loop, for tests with real client processes (tests/python/ipc_*.py, socat).
//   signcom-ipc-echo-server [--socket PATH] [--sign-ms N] [--max-outbound BYTES] [--max-clients N]
// Takes an inherited socket (LISTEN_FDS) when there is one, sends READY=1 (and WATCHDOG=1 when asked)
// to $NOTIFY_SOCKET, prints "listening PATH" on stdout, and exits 0 on SIGTERM or SIGINT.

#include <time.h>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "signcom/ipc/server.h"
#include "signcom/ipc/systemd.h"
#include "signcom/platform/clock.h"
#include "stand_in_planner.h"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace signcom;
  ipc::ServerConfig config;
  long sign_ms = 50;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    const char* value = argv[i + 1];
    if (flag == "--socket") {
      config.socket_path = value;
    } else if (flag == "--sign-ms") {
      sign_ms = std::strtol(value, nullptr, 10);
    } else if (flag == "--max-outbound") {
      config.max_outbound_bytes = static_cast<std::size_t>(std::strtoul(value, nullptr, 10));
    } else if (flag == "--max-clients") {
      config.max_clients = static_cast<std::size_t>(std::strtoul(value, nullptr, 10));
    } else {
      std::fprintf(stderr, "signcom-ipc-echo-server: unknown flag %s\n", flag.c_str());
      return 2;
    }
  }
  if (config.max_clients == 0 || config.max_outbound_bytes == 0 || sign_ms <= 0) {
    std::fprintf(stderr, "signcom-ipc-echo-server: limits must be positive\n");
    return 2;
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  std::signal(SIGPIPE, SIG_IGN);

  ipc::test::StandInPlanner planner(sign_ms * 1'000'000);
  auto server = ipc::Server::open(config);
  if (!server) {
    std::fprintf(stderr, "signcom-ipc-echo-server: %s\n", server.error().to_string().c_str());
    return 1;
  }
  planner.attach(server->get());
  std::printf("listening %s\n", (*server)->socket_path().c_str());
  std::fflush(stdout);
  if (auto r = ipc::notify("READY=1"); !r) std::fprintf(stderr, "%s\n", r.error().to_string().c_str());
  auto watchdog = ipc::Watchdog::from_environment();

  constexpr std::int64_t kFrameNs = 16'666'667;
  std::int64_t next_frame = platform::monotonic_ns();
  while (g_stop == 0) {
    const std::int64_t now = platform::monotonic_ns();
    const std::int64_t wait_ns = next_frame - now;
    (*server)->poll(wait_ns > 0 ? static_cast<int>(wait_ns / 1'000'000) : 0);
    planner.serve(**server);
    if (platform::monotonic_ns() >= next_frame) {
      planner.advance(next_frame);
      watchdog.tick(next_frame);
      next_frame += kFrameNs;
    }
  }
  return 0;
}
