// The recognizer socket's costs: parsing a say line, parse + dispatch + reply, encoding an event, and
// the round trip over a real Unix socket to a server polled by its own thread (as the frame thread
// would, but without a frame period, so the figure is the socket layer's own latency).
//   build/<dir>/tests/bench/bench_ipc

#include <benchmark/benchmark.h>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>

#include "signcom/ipc/server.h"
#include "signcom/platform/clock.h"

namespace {

using namespace signcom;
using namespace signcom::ipc;

const std::string kSayLine =
    R"({"command":"say","request_id":12,"glosses":["MOI",{"gloss":"DEMANDER","speed":1.2},"AMI"],"priority":"queue"})";

// Plans three fixed signs: the planner's own cost is not what is measured.
class FixedPlanner {
 public:
  Result<PlanSummary> say(const SayRequest& r) {
    PlanSummary p;
    p.utterance = ++next_;
    for (const auto& item : r.glosses) p.signs.push_back({item.gloss, false, 3, 100, 164, 0, 640'000'000});
    p.expected_duration_ns = 640'000'000 * static_cast<std::int64_t>(r.glosses.size());
    p.planned_ns = platform::monotonic_ns();
    return p;
  }
  // Answers the server's queued requests as the player's frame loop does: a say gets its plan and
  // the accepted event, anything else an empty object.
  void serve(Server& server) {
    while (const Incoming* in = server.next_request()) {
      if (const auto* c = std::get_if<SayCommand>(&*in->command)) {
        auto plan = say(c->say);
        server.reply(in->client, in->request_id, plan_json(*plan));
        server.publish_accepted(*plan, c->say.received_ns, in->request_id);
      } else {
        server.reply(in->client, in->request_id, "{}");
      }
    }
  }

 private:
  UtteranceId next_ = 0;
};

void BM_ParseSayLine(benchmark::State& state) {
  for (auto _ : state) {
    auto r = parse_request(kSayLine);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_ParseSayLine);

// The flood's lines (tests/bench/bench_ipc_socket.py flood): parse + error reply encoding, per line.
void BM_MalformedLineErrorReply(benchmark::State& state) {
  const std::string bad_bytes = [] {
    std::string b;
    for (char c = 1; c < 40; ++c)
      if (c != '\n') b += c;
    return b;
  }();
  const std::string lines[] = {"{not json", bad_bytes, R"({"command":"say","request_id":1,"glosses":"MOI"})",
                               R"({"command":"dance"})"};
  std::string out;
  std::size_t i = 0;
  for (auto _ : state) {
    auto r = parse_request(lines[i++ % 4]);
    out.clear();
    if (!r) append_error_reply(out, r.error().request_id, r.error().error);
    benchmark::DoNotOptimize(out);
  }
}
BENCHMARK(BM_MalformedLineErrorReply);

// What the server does for one say line: parse, dispatch, reply and accepted-event encoding.
void BM_ParseDispatchSay(benchmark::State& state) {
  FixedPlanner planner;
  std::string out;
  out.reserve(8192);
  for (auto _ : state) {
    out.clear();
    auto r = parse_request(kSayLine);
    auto& say = std::get<SayCommand>(r->command).say;
    auto plan = planner.say(say);
    append_success_reply(out, r->request_id, plan_json(*plan));
    append_accepted_event(out, *plan, say.received_ns, r->request_id);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_ParseDispatchSay);

void BM_EncodeSignStartEvent(benchmark::State& state) {
  std::string out;
  out.reserve(512);
  Event e;
  e.kind = EventKind::sign_start;
  e.utterance = 42;
  e.sign_index = 1;
  e.gloss = "DEMANDER";
  e.received_ns = 1'000'000'000;
  e.planned_ns = 1'000'200'000;
  e.shown_ns = 1'016'000'000;
  for (auto _ : state) {
    out.clear();
    append_event(out, e);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_EncodeSignStartEvent);

// A server on its own thread (poll with a 1 ms timeout, like a frame loop that wakes on input), one
// blocking client: write a line, read until `lines` newlines came back.
void round_trip(benchmark::State& state, const std::string& line, int lines) {
  FixedPlanner planner;
  ServerConfig config;
  char dir_template[] = "/tmp/signcom-bench-ipc-XXXXXX";
  const std::string dir = mkdtemp(dir_template);
  config.socket_path = dir + "/bench.sock";
  config.use_socket_activation = false;
  auto server = Server::open(config);
  if (!server) {
    state.SkipWithError(server.error().to_string().c_str());
    return;
  }
  std::atomic<bool> stop{false};
  std::thread loop([&] {
    while (!stop.load(std::memory_order_relaxed)) {
      (*server)->poll(1);
      planner.serve(**server);
    }
  });
  const int fd = socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  config.socket_path.copy(addr.sun_path, sizeof addr.sun_path - 1);
  if (connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    state.SkipWithError("connect failed");
  } else {
    const std::string wire = line + "\n";
    char buf[65536];
    for (auto _ : state) {
      if (send(fd, wire.data(), wire.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(wire.size())) break;
      int seen = 0;
      while (seen < lines) {
        const ssize_t n = recv(fd, buf, sizeof buf, 0);
        if (n <= 0) break;
        for (ssize_t i = 0; i < n; ++i) seen += buf[i] == '\n';
      }
    }
  }
  close(fd);
  stop = true;
  loop.join();
  server->reset();
  rmdir(dir.c_str());
}

void BM_SocketRoundTripPing(benchmark::State& state) {
  round_trip(state, R"({"command":"ping","request_id":1})", 1);
}
BENCHMARK(BM_SocketRoundTripPing)->UseRealTime();

// Reply and accepted event: two lines back.
void BM_SocketRoundTripSay(benchmark::State& state) {
  round_trip(state, kSayLine, 2);
}
BENCHMARK(BM_SocketRoundTripSay)->UseRealTime();

}  // namespace
