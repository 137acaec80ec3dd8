// signcom-player --socket: the option. The request -> utterance mapping is the Director's
// (tests/unit/director); the socket end to end with the real player is ctest ipc_player_socket.

#include <gtest/gtest.h>

#include <string_view>
#include <vector>

#include "signcom/app/options.h"
#include "signcom/app/pack_search.h"

namespace signcom::app {
namespace {

TEST(SocketOptions, SocketMakesSayOptional) {
  std::vector<std::string_view> a{"--pack", "p.scpk", "--socket", "/tmp/x.sock", "--realtime"};
  auto o = parse_options(a);
  ASSERT_TRUE(o.has_value()) << o.error().to_string();
  ASSERT_TRUE(o->socket.has_value());
  EXPECT_EQ(*o->socket, "/tmp/x.sock");
  EXPECT_FALSE(o->say.has_value());
  std::vector<std::string_view> b{"--pack", "p.scpk", "--socket"};
  EXPECT_FALSE(parse_options(b).has_value());
  std::vector<std::string_view> c{"--socket", "/tmp/x.sock"};
  // Still needs a pack: none given, and none found where the player looks (a checkout where
  // `make demo` ran has build/demo/sample.scpk, which the player then plays).
  if (!find_default_pack(pack_search_origin())) {
    EXPECT_FALSE(parse_options(c).has_value());
  }
  std::vector<std::string_view> d{"--pack", "p", "--socket", "s", "--say", "A", "--script", "f"};
  EXPECT_FALSE(parse_options(d).has_value());  // not both
}

}  // namespace
}  // namespace signcom::app
