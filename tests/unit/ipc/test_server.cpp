// The socket server on real Unix sockets, in process, with the stand-in planner: round trips, every
// kind of bad input, limits (line length, outbound queue, client cap), credentials, the socket file,
// end of stream, fairness under a flood, and the systemd protocols.

#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "signcom/ipc/server.h"
#include "signcom/ipc/systemd.h"
#include "signcom/platform/clock.h"
#include "stand_in_planner.h"

namespace signcom::ipc {
namespace {

using json = nlohmann::json;
constexpr std::int64_t kTimeoutNs = 5'000'000'000;

std::string make_temp_dir() {
  char tmpl[] = "/tmp/signcom-ipc-test-XXXXXX";
  const char* dir = mkdtemp(tmpl);
  EXPECT_NE(dir, nullptr);
  return dir ? dir : "/tmp";
}

int connect_to(const std::string& path) {
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  path.copy(addr.sun_path, sizeof addr.sun_path - 1);
  if (connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    close(fd);
    return -1;
  }
  fcntl(fd, F_SETFL, O_NONBLOCK);
  return fd;
}

class IpcServer : public ::testing::Test {
 protected:
  void TearDown() override {
    for (int fd : fds_) close(fd);
    server_.reset();
    rmdir(dir_.c_str());
  }

  void start(ServerConfig config = {}) {
    config.socket_path = dir_ + "/player.sock";
    config.use_socket_activation = false;
    auto s = Server::open(config);
    ASSERT_TRUE(s) << s.error().to_string();
    server_ = std::move(*s);
    planner_.attach(server_.get());
  }

  // One frame of the player: the server's poll step, its requests answered, then the planner's step.
  void pump() {
    server_->poll(0);
    planner_.serve(*server_);
    planner_.advance(platform::monotonic_ns());
  }

  int client() {
    const int fd = connect_to(server_->socket_path());
    EXPECT_GE(fd, 0);
    fds_.push_back(fd);
    pump();
    return fd;
  }

  // Sends all of `bytes`, pumping the server while the socket is full.
  void send_all(int fd, std::string_view bytes) {
    const std::int64_t deadline = platform::monotonic_ns() + kTimeoutNs;
    while (!bytes.empty() && platform::monotonic_ns() < deadline) {
      const ssize_t n = send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n > 0) bytes.remove_prefix(static_cast<std::size_t>(n));
      pump();
    }
    ASSERT_TRUE(bytes.empty());
  }

  // The next line from `fd` as JSON (pumping the server), or nullopt on timeout or end of stream.
  std::optional<json> next(int fd, std::int64_t timeout_ns = kTimeoutNs) {
    std::string& buf = bufs_[fd];
    const std::int64_t deadline = platform::monotonic_ns() + timeout_ns;
    for (;;) {
      if (auto nl = buf.find('\n'); nl != std::string::npos) {
        std::string line = buf.substr(0, nl);
        buf.erase(0, nl + 1);
        EXPECT_TRUE(json::accept(line)) << line;
        return json::parse(line, nullptr, false);
      }
      if (platform::monotonic_ns() > deadline) return std::nullopt;
      pump();
      char tmp[65536];
      const ssize_t n = recv(fd, tmp, sizeof tmp, MSG_DONTWAIT);
      if (n == 0) return std::nullopt;
      if (n > 0) buf.append(tmp, static_cast<std::size_t>(n));
    }
  }

  // The reply with `id`, skipping events.
  json reply(int fd, std::int64_t id) {
    for (;;) {
      auto j = next(fd);
      if (!j) return json();
      if (j->contains("request_id") && (*j)["request_id"] == id) return *j;
      skipped_.push_back(*j);
    }
  }

  // True when the server closed `fd` (after whatever it had queued).
  bool closed_by_server(int fd) {
    const std::int64_t deadline = platform::monotonic_ns() + kTimeoutNs;
    char tmp[65536];
    while (platform::monotonic_ns() < deadline) {
      pump();
      const ssize_t n = recv(fd, tmp, sizeof tmp, MSG_DONTWAIT);
      if (n == 0) return true;
      if (n > 0) bufs_[fd].append(tmp, static_cast<std::size_t>(n));
      if (n < 0 && errno == ECONNRESET) return true;
    }
    return false;
  }

  void expect_ping(int fd, std::int64_t id) {
    send_all(fd, R"({"command":"ping","request_id":)" + std::to_string(id) + "}\n");
    json r = reply(fd, id);
    EXPECT_EQ(r["error"], "success") << r.dump();
    EXPECT_TRUE(r["data"]["now_ns"].is_number_integer());
  }

  std::string dir_ = make_temp_dir();
  test::StandInPlanner planner_{20'000'000};
  std::unique_ptr<Server> server_;
  std::vector<int> fds_;
  std::map<int, std::string> bufs_;
  std::vector<json> skipped_;  // events that reply() passed over
};

TEST_F(IpcServer, SayRoundTripWithEventsInOrder) {
  start();
  const int c = client();
  const std::int64_t before = platform::monotonic_ns();
  send_all(c, R"({"command":"say","request_id":1,"glosses":["MOI","DEMANDER",{"gloss":"AMI","speed":2}]})"
              "\n");
  std::vector<json> lines;
  while (lines.empty() || lines.back().value("event", "") != "utterance-done") {
    auto j = next(c);
    ASSERT_TRUE(j) << "timed out after " << lines.size() << " lines";
    lines.push_back(*j);
  }
  ASSERT_EQ(lines.size(), 9u);
  EXPECT_EQ(lines[0]["request_id"], 1);
  EXPECT_EQ(lines[0]["error"], "success");
  EXPECT_EQ(lines[0]["data"]["signs"].size(), 3u);
  const auto utterance = lines[0]["data"]["utterance"];
  EXPECT_EQ(lines[1]["event"], "accepted");
  EXPECT_EQ(lines[1]["plan"]["signs"][2]["gloss"], "AMI");
  const char* glosses[] = {"MOI", "DEMANDER", "AMI"};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(lines[2 + 2 * i]["event"], "sign-start");
    EXPECT_EQ(lines[3 + 2 * i]["event"], "sign-end");
    for (int k : {2 + 2 * i, 3 + 2 * i}) {
      EXPECT_EQ(lines[k]["index"], i);
      EXPECT_EQ(lines[k]["gloss"], glosses[i]);
      EXPECT_EQ(lines[k]["utterance"], utterance);
    }
  }
  EXPECT_EQ(lines[8]["reason"], "finished");
  // One clock: received <= planned <= shown, and shown times never go back.
  std::int64_t last_shown = 0;
  for (std::size_t k = 1; k < lines.size(); ++k) {
    const std::int64_t received = lines[k]["received_ns"];
    EXPECT_GE(received, before);
    EXPECT_LE(received, lines[k]["planned_ns"].get<std::int64_t>());
    if (k >= 2) {
      const std::int64_t shown = lines[k]["shown_ns"];
      EXPECT_GE(shown, lines[k]["planned_ns"].get<std::int64_t>());
      EXPECT_GE(shown, last_shown);
      last_shown = shown;
    }
  }
  ASSERT_EQ(planner_.requests.size(), 1u);
  EXPECT_DOUBLE_EQ(planner_.requests[0].glosses[2].speed, 2.0);
}

TEST_F(IpcServer, UnknownGlossIsNamedOrFingerspelled) {
  start();
  const int c = client();
  send_all(c, R"({"command":"say","request_id":5,"glosses":["MOI","PARIS"]})"
              "\n");
  json r = reply(c, 5);
  EXPECT_EQ(r["code"], "not_found");
  EXPECT_EQ(r["where"], "glosses[1]");
  EXPECT_NE(r["error"].get<std::string>().find("'PARIS'"), std::string::npos) << r.dump();
  send_all(c, R"({"command":"say","request_id":6,"glosses":["MOI","PARIS"],"fingerspell":true})"
              "\n");
  r = reply(c, 6);
  EXPECT_EQ(r["error"], "success");
  EXPECT_EQ(r["data"]["fingerspelled"], json::array({"PARIS"}));
  EXPECT_EQ(r["data"]["signs"].size(), 6u);
  EXPECT_EQ(r["data"]["signs"][1]["fingerspelled"], true);
}

TEST_F(IpcServer, BadInputsGetErrorsAndOtherClientsAreUnaffected) {
  start();
  const int bad = client();
  const int good = client();
  struct Case {
    std::string line;
    const char* code;
  };
  std::string garbage;
  std::mt19937 rng(7);
  for (int i = 0; i < 300; ++i) garbage += static_cast<char>(rng() % 255 + 1 == '\n' ? 0 : rng() % 256);
  std::erase(garbage, '\n');
  const std::vector<Case> cases = {
      {"{\"command\":\"ping\"", "syntax"},
      {"not json at all", "syntax"},
      {R"({"command":"say","request_id":3,"glosses":[{"gloss":"MOI","speed":"fast"}]})", "bad_value"},
      {R"({"command":"fly","request_id":4})", "unsupported"},
      {garbage, "syntax"},
      {std::string("{\"command\":\"ping\"}\0\0", 20), "syntax"},
      {"{\"command\":\"say\",\"glosses\":[\"\xc3\x28\"]}", "syntax"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(i);
    send_all(bad, cases[i].line + "\n");
    auto r = next(bad);
    ASSERT_TRUE(r);
    EXPECT_EQ((*r)["code"], cases[i].code) << r->dump();
    EXPECT_NE((*r)["error"], "success");
    expect_ping(good, static_cast<std::int64_t>(100 + i));
  }
  // The wrong-type error echoes the request id and names the field.
  expect_ping(bad, 99);
  EXPECT_EQ(server_->client_count(), 2u);
  EXPECT_EQ(server_->stats().request_errors, cases.size());
}

TEST_F(IpcServer, OversizedLineIsDiscardedAndTheConnectionStays) {
  start();
  const int c = client();
  std::string big = R"({"command":"say","glosses":[")" + std::string(100 * 1024, 'A');
  send_all(c, big);
  auto r = next(c);
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)["code"], "out_of_bounds");
  EXPECT_NE((*r)["error"].get<std::string>().find("65536"), std::string::npos);
  send_all(c, std::string(50000, 'B') + "\"]}\n");  // the rest of the long line: skipped silently
  expect_ping(c, 2);
  EXPECT_EQ(server_->stats().request_errors, 1u);
  // A line that arrives whole but is too long gets the same error.
  send_all(c, R"({"command":"ping","x":")" + std::string(70000, 'x') + "\"}\n");
  r = next(c);
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)["code"], "out_of_bounds");
  expect_ping(c, 3);
}

TEST_F(IpcServer, HalfLinesAreJoined) {
  start();
  const int c = client();
  const std::string line = "{\"command\":\"ping\",\"request_id\":77}\r\n";
  for (char ch : line) {
    send_all(c, std::string_view(&ch, 1));
    pump();
  }
  json r = reply(c, 77);
  EXPECT_EQ(r["error"], "success");
  EXPECT_EQ(server_->stats().requests, 1u);
}

TEST_F(IpcServer, EndOfStreamInsideALineIsAnError) {
  start();
  const int c = client();
  send_all(c, "{\"command\":\"ping\",\"request_id\":1}\n{\"command\":");
  shutdown(c, SHUT_WR);
  EXPECT_EQ(reply(c, 1)["error"], "success");
  auto r = next(c);
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)["code"], "truncated");
  // Half-closed, the client still gets events until it closes.
  Event e;
  e.kind = EventKind::underrun;
  server_->publish(e);
  r = next(c);
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)["event"], "underrun");
  EXPECT_EQ(server_->client_count(), 1u);
  close(c);
  std::erase(fds_, c);
  pump();
  pump();
  EXPECT_EQ(server_->client_count(), 0u);
}

TEST_F(IpcServer, ClientThatNeverReadsGetsOverflowAndIsDropped) {
  ServerConfig config;
  config.max_outbound_bytes = 4096;
  start(config);
  const int deaf = client();
  const int good = client();
  Event e;
  e.kind = EventKind::underrun;
  e.count = 1;
  e.shown_ns = 1;
  std::size_t received = 0;
  std::string buf;
  const int kEvents = 20000;
  for (int i = 0; i < kEvents; ++i) {
    const std::int64_t t0 = platform::monotonic_ns();
    server_->publish(e);
    EXPECT_LT(platform::monotonic_ns() - t0, 50'000'000);  // never waits on a client
    char tmp[65536];
    for (ssize_t n; (n = recv(good, tmp, sizeof tmp, MSG_DONTWAIT)) > 0;)
      buf.append(tmp, static_cast<std::size_t>(n));
  }
  EXPECT_EQ(server_->stats().dropped, 1u);
  // The deaf client's stream: events, then the overflow event, then the end.
  EXPECT_TRUE(closed_by_server(deaf));
  EXPECT_EQ(server_->client_count(), 1u);
  const std::string& deaf_bytes = bufs_[deaf];
  const auto last = deaf_bytes.rfind("{\"event\"");
  ASSERT_NE(last, std::string::npos);
  EXPECT_EQ(json::parse(deaf_bytes.substr(last))["event"], "overflow");
  // The reading client got every event.
  char tmp[65536];
  for (ssize_t n; (n = recv(good, tmp, sizeof tmp, MSG_DONTWAIT)) > 0;)
    buf.append(tmp, static_cast<std::size_t>(n));
  for (char ch : buf) received += ch == '\n';
  EXPECT_EQ(received, static_cast<std::size_t>(kEvents));
  expect_ping(good, 1);
}

TEST_F(IpcServer, AFloodingClientDoesNotStarveAnother) {
  ServerConfig config;
  config.max_lines_per_poll = 32;
  start(config);
  const int flood = client();
  const int good = client();
  std::string lines;
  for (int i = 0; i < 2000; ++i) lines += "{bad json}\n";
  ASSERT_EQ(send(flood, lines.data(), lines.size(), MSG_NOSIGNAL), static_cast<ssize_t>(lines.size()));
  const std::string ping = "{\"command\":\"ping\",\"request_id\":5}\n";
  ASSERT_EQ(send(good, ping.data(), ping.size(), MSG_NOSIGNAL), static_cast<ssize_t>(ping.size()));
  // One poll handles at most 32 lines per client: the good client's request is among the first served.
  EXPECT_LE(server_->poll(0), 64u);
  planner_.serve(*server_);
  EXPECT_LE(server_->poll(0), 64u);
  planner_.serve(*server_);
  char tmp[4096];
  const ssize_t n = recv(good, tmp, sizeof tmp, MSG_DONTWAIT);
  ASSERT_GT(n, 0);
  EXPECT_EQ(json::parse(std::string(tmp, static_cast<std::size_t>(n)))["request_id"], 5);
}

// The per-call budget override (the player's poll just before sampling) and poll_until (the
// player's wait for its next frame): bounded rounds, and a wait that ends at its deadline.
TEST_F(IpcServer, PollBudgetOverrideAndPollUntilDeadline) {
  start();
  const int flood = client();
  std::string lines;
  for (int i = 0; i < 100; ++i) lines += "{bad json}\n";
  ASSERT_EQ(send(flood, lines.data(), lines.size(), MSG_NOSIGNAL), static_cast<ssize_t>(lines.size()));
  EXPECT_EQ(server_->poll(0, 4), 4u);
  EXPECT_EQ(server_->poll(0), 16u);  // ServerConfig::max_lines_per_poll
  std::size_t handled = 20;
  const std::int64_t deadline = platform::monotonic_ns() + 200'000'000;
  while (handled < 100 && platform::monotonic_ns() < deadline) handled += server_->poll_until(deadline);
  EXPECT_EQ(handled, 100u);
  // Nothing to do: poll_until waits to its deadline (not much longer) and handles nothing.
  const std::int64_t t0 = platform::monotonic_ns();
  EXPECT_EQ(server_->poll_until(t0 + 20'000'000), 0u);
  const std::int64_t waited = platform::monotonic_ns() - t0;
  EXPECT_GE(waited, 19'000'000);
  EXPECT_LT(waited, 1'000'000'000);
  // A line arriving during the wait ends it early.
  const int good = client();
  const std::string ping = "{\"command\":\"ping\",\"request_id\":9}\n";
  ASSERT_EQ(send(good, ping.data(), ping.size(), MSG_NOSIGNAL), static_cast<ssize_t>(ping.size()));
  const std::int64_t t1 = platform::monotonic_ns();
  EXPECT_EQ(server_->poll_until(t1 + 5'000'000'000), 1u);
  EXPECT_LT(platform::monotonic_ns() - t1, 1'000'000'000);
}

TEST_F(IpcServer, StatsCountRequestsErrorsAndClients) {
  start();
  const int c = client();
  send_all(c, "{bad json}\n{\"command\":\"dance\"}\n");
  EXPECT_FALSE(next(c).value()["error"] == "success");
  EXPECT_FALSE(next(c).value()["error"] == "success");
  send_all(c, "{\"command\":\"stats\",\"request_id\":3}\n");
  json r = reply(c, 3);
  ASSERT_EQ(r["error"], "success") << r.dump();
  const json& srv = r["data"]["server"];
  EXPECT_EQ(srv["clients"], 1);
  EXPECT_EQ(srv["accepted"], 1);
  EXPECT_EQ(srv["requests"], 3);  // the two bad lines and this one
  EXPECT_EQ(srv["request_errors"], 2);
  EXPECT_EQ(r["data"]["player"], json::object());  // the stand-in's default
  send_all(c, "{\"command\":\"stats\",\"request_id\":4,\"reset\":1}\n");
  EXPECT_EQ(reply(c, 4)["code"], "bad_value");
}

TEST_F(IpcServer, ClientCapRefusesWithAnErrorEvent) {
  ServerConfig config;
  config.max_clients = 2;
  start(config);
  const int a = client();
  client();
  const int c = client();
  auto r = next(c);
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)["event"], "error");
  EXPECT_NE((*r)["message"].get<std::string>().find("too many clients"), std::string::npos);
  EXPECT_TRUE(closed_by_server(c));
  EXPECT_EQ(server_->stats().refused, 1u);
  expect_ping(a, 1);
}

TEST_F(IpcServer, PeerCredentialsAreCheckedAgainstTheAllowList) {
  ServerConfig config;
  config.allow_own_uid = false;
  config.allowed_uids = {getuid() + 1};
  start(config);
  const int c = client();
  auto r = next(c);
  ASSERT_TRUE(r);
  EXPECT_EQ((*r)["event"], "error");
  EXPECT_NE((*r)["message"].get<std::string>().find("uid " + std::to_string(getuid())), std::string::npos);
  EXPECT_TRUE(closed_by_server(c));
  server_.reset();
  config.allowed_gids = {getgid()};
  start(config);
  expect_ping(client(), 1);
}

TEST_F(IpcServer, SocketFileIs0660AndStaleOnesAreReplaced) {
  start();
  const std::string path = server_->socket_path();
  struct stat st {};
  ASSERT_EQ(stat(path.c_str(), &st), 0);
  EXPECT_TRUE(S_ISSOCK(st.st_mode));
  EXPECT_EQ(st.st_mode & 0777, 0660u);
  // A live socket is not taken over.
  ServerConfig config;
  config.socket_path = path;
  config.use_socket_activation = false;
  auto second = Server::open(config);
  ASSERT_FALSE(second);
  EXPECT_NE(second.error().message.find("another server"), std::string::npos);
  server_.reset();
  EXPECT_NE(stat(path.c_str(), &st), 0);  // removed on close
  // A stale socket file (its server died without unlinking) is replaced.
  const int stale = socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  path.copy(addr.sun_path, sizeof addr.sun_path - 1);
  ASSERT_EQ(bind(stale, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
  close(stale);
  start();
  expect_ping(client(), 1);
  // A regular file at the path is never removed.
  server_.reset();
  const int f = open(path.c_str(), O_CREAT | O_WRONLY, 0600);
  close(f);
  EXPECT_FALSE(Server::open(config));
  unlink(path.c_str());
}

TEST_F(IpcServer, SubscriptionsArePerClient) {
  start();
  const int watcher = client();
  const int quiet = client();
  send_all(quiet, R"({"command":"unsubscribe","request_id":1,"events":["sign-start","sign-end","accepted"]})"
                  "\n");
  json r = reply(quiet, 1);
  EXPECT_EQ(r["data"]["events"], json::array({"utterance-done", "underrun", "error", "overflow"}));
  send_all(quiet, R"({"command":"say","request_id":2,"glosses":["MOI"]})"
                  "\n");
  EXPECT_EQ(reply(quiet, 2)["error"], "success");
  auto done = next(quiet);
  ASSERT_TRUE(done);
  EXPECT_EQ((*done)["event"], "utterance-done");
  std::vector<std::string> kinds;
  while (kinds.empty() || kinds.back() != "utterance-done") {
    auto j = next(watcher);
    ASSERT_TRUE(j);
    kinds.push_back((*j)["event"]);
  }
  EXPECT_EQ(kinds, (std::vector<std::string>{"accepted", "sign-start", "sign-end", "utterance-done"}));
  send_all(quiet, R"({"command":"subscribe","request_id":3,"events":["sign-start"]})"
                  "\n");
  EXPECT_EQ(reply(quiet, 3)["data"]["events"][0], "sign-start");
}

TEST_F(IpcServer, PropertiesCancelAndReplace) {
  start();
  const int c = client();
  send_all(c, R"({"command":"set","request_id":1,"property":"speed","value":2})"
              "\n");
  EXPECT_EQ(reply(c, 1)["data"]["value"], 2.0);
  send_all(c, R"({"command":"get","request_id":2,"property":"speed"})"
              "\n");
  EXPECT_EQ(reply(c, 2)["data"], json({{"property", "speed"}, {"value", 2.0}}));
  send_all(c, R"({"command":"set","request_id":3,"property":"camera","value":"moon"})"
              "\n");
  EXPECT_EQ(reply(c, 3)["code"], "not_found");
  send_all(c, R"({"command":"get","request_id":4,"property":"gaze"})"
              "\n");
  EXPECT_EQ(reply(c, 4)["data"]["value"], true);
  send_all(c, R"({"command":"list-glosses","request_id":5})"
              "\n");
  json list = reply(c, 5)["data"]["glosses"];
  ASSERT_GT(list.size(), 4u);
  EXPECT_EQ(list[0], json({{"gloss", "A"}, {"count", 1}}));

  send_all(c, R"({"command":"say","request_id":6,"glosses":[{"gloss":"MOI","repeat":16}]})"
              "\n");
  const auto first = reply(c, 6)["data"]["utterance"].get<std::uint64_t>();
  send_all(c, R"({"command":"replace","request_id":7,"utterance":)" + std::to_string(first) +
                  R"(,"glosses":["AMI"]})"
                  "\n");
  json rep = reply(c, 7);
  ASSERT_EQ(rep["error"], "success") << rep.dump();
  const auto second = rep["data"]["utterance"].get<std::uint64_t>();
  EXPECT_NE(second, first);
  send_all(c, R"({"command":"cancel","request_id":8,"utterance":)" + std::to_string(second) + "}\n");
  std::vector<json> dones;
  for (const json& j : skipped_) {
    if (j.value("event", "") == "utterance-done") dones.push_back(j);
  }
  json cancel;
  while (cancel.is_null() || dones.size() < 2) {
    auto j = next(c);
    ASSERT_TRUE(j);
    if (j->value("event", "") == "utterance-done") dones.push_back(*j);
    if (j->contains("request_id") && (*j)["request_id"] == 8) cancel = *j;
  }
  EXPECT_EQ(cancel["data"]["cancelled"], json::array({second}));
  EXPECT_EQ(dones[0]["utterance"], first);
  EXPECT_EQ(dones[0]["reason"], "replaced");
  EXPECT_EQ(dones[1]["utterance"], second);
  EXPECT_EQ(dones[1]["reason"], "cancelled");
  send_all(c, R"({"command":"cancel","request_id":9,"utterance":12345})"
              "\n");
  EXPECT_EQ(reply(c, 9)["code"], "not_found");
}

TEST(IpcSystemd, ListenFdsFollowsTheProtocol) {
  EXPECT_TRUE(parse_listen_fds(nullptr, "1", 10)->empty());
  EXPECT_TRUE(parse_listen_fds("11", "1", 10)->empty());  // for another process
  EXPECT_EQ(*parse_listen_fds("10", "2", 10), (std::vector<int>{3, 4}));
  EXPECT_TRUE(parse_listen_fds("10", "0", 10)->empty());
  EXPECT_EQ(parse_listen_fds("ten", "1", 10).error().where, "LISTEN_PID");
  EXPECT_EQ(parse_listen_fds("10", "-1", 10).error().where, "LISTEN_FDS");
  EXPECT_EQ(parse_listen_fds("10", "2x", 10).error().code, ErrorCode::bad_value);
}

TEST(IpcSystemd, NotifyAndWatchdogSendDatagrams) {
  const std::string dir = make_temp_dir();
  const std::string path = dir + "/notify";
  const int rx = socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  path.copy(addr.sun_path, sizeof addr.sun_path - 1);
  ASSERT_EQ(bind(rx, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
  auto take = [&] {
    char buf[256];
    const ssize_t n = recv(rx, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  };
  ASSERT_TRUE(notify_to(path, "READY=1").value());
  EXPECT_EQ(take(), "READY=1");
  EXPECT_FALSE(notify_to("relative", "READY=1"));
  EXPECT_FALSE(notify_to(dir + "/nobody", "READY=1"));  // io error: nothing listens

  unsetenv("NOTIFY_SOCKET");
  EXPECT_FALSE(notify("READY=1").value());  // not under systemd: nothing sent, no error
  setenv("NOTIFY_SOCKET", path.c_str(), 1);
  setenv("WATCHDOG_USEC", "100000", 1);  // 100 ms: keep-alive every 50 ms
  unsetenv("WATCHDOG_PID");
  EXPECT_EQ(watchdog_period_ns(), 100'000'000);
  Watchdog dog = Watchdog::from_environment();
  EXPECT_TRUE(dog.tick(1'000'000'000));
  EXPECT_FALSE(dog.tick(1'040'000'000));
  EXPECT_TRUE(dog.tick(1'050'000'000));
  EXPECT_EQ(take(), "WATCHDOG=1");
  EXPECT_EQ(take(), "WATCHDOG=1");
  EXPECT_EQ(take(), "");
  setenv("WATCHDOG_PID", "1", 1);  // meant for another process
  EXPECT_FALSE(watchdog_period_ns());
  unsetenv("WATCHDOG_USEC");
  unsetenv("WATCHDOG_PID");
  unsetenv("NOTIFY_SOCKET");
  close(rx);
  unlink(path.c_str());
  rmdir(dir.c_str());
}

TEST(IpcSystemd, DefaultSocketPathFollowsXdgRuntimeDir) {
  setenv("XDG_RUNTIME_DIR", "/run/user/1000", 1);
  EXPECT_EQ(default_socket_path(), "/run/user/1000/signcom.sock");
  setenv("XDG_RUNTIME_DIR", "relative", 1);
  EXPECT_EQ(default_socket_path(), "/run/signcom/signcom.sock");
  unsetenv("XDG_RUNTIME_DIR");
  EXPECT_EQ(default_socket_path(), "/run/signcom/signcom.sock");
}

}  // namespace
}  // namespace signcom::ipc
