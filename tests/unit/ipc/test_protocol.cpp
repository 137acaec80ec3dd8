// The message parser and encoders: each field's type and range, limits, hostile bytes, and a
// mutation run over thousands of inputs (no crash; every reply is one valid JSON line).

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "signcom/ipc/protocol.h"

namespace signcom::ipc {
namespace {

using json = nlohmann::json;

ParseFailure parse_fails(std::string_view line, const ParseLimits& limits = {}) {
  auto r = parse_request(line, limits);
  EXPECT_FALSE(r.has_value()) << line;
  if (r) return {};
  return r.error();
}

TEST(IpcProtocol, SayWithStringsAndModifiers) {
  auto r = parse_request(
      R"({"command":"say","request_id":7,"glosses":["MOI",{"gloss":"DEMANDER","reverse":true,"speed":1.5,)"
      R"("repeat":2,"location":"left"},{"gloss":"AMI","location":[0.1,1.2,0.3]}],"priority":"interrupt",)"
      R"("fingerspell":true})",
      {}, 1234);
  ASSERT_TRUE(r) << r.error().error.to_string();
  EXPECT_EQ(r->request_id, 7);
  auto* say = std::get_if<SayCommand>(&r->command);
  ASSERT_NE(say, nullptr);
  ASSERT_EQ(say->say.glosses.size(), 3u);
  EXPECT_EQ(say->say.glosses[0].gloss, "MOI");
  EXPECT_FALSE(say->say.glosses[0].reverse);
  EXPECT_EQ(say->say.glosses[1].gloss, "DEMANDER");
  EXPECT_TRUE(say->say.glosses[1].reverse);
  EXPECT_DOUBLE_EQ(say->say.glosses[1].speed, 1.5);
  EXPECT_EQ(say->say.glosses[1].repeat, 2u);
  EXPECT_EQ(say->say.glosses[1].location->name, "left");
  EXPECT_DOUBLE_EQ((*say->say.glosses[2].location->position)[1], 1.2);
  EXPECT_EQ(say->say.priority, Priority::interrupt);
  EXPECT_TRUE(say->say.fingerspell);
  EXPECT_EQ(say->say.received_ns, 1234);
  EXPECT_EQ(say->say.request_id, 7);
}

TEST(IpcProtocol, EveryCommandParses) {
  EXPECT_TRUE(std::holds_alternative<PingCommand>(parse_request(R"({"command":"ping"})")->command));
  EXPECT_FALSE(std::get<StatsCommand>(parse_request(R"({"command":"stats"})")->command).reset);
  EXPECT_TRUE(std::get<StatsCommand>(parse_request(R"({"command":"stats","reset":true})")->command).reset);
  EXPECT_FALSE(parse_request(R"({"command":"stats","reset":"yes"})"));
  EXPECT_FALSE(parse_request(R"({"command":"stats","window":1})"));
  EXPECT_TRUE(
      std::holds_alternative<ListGlossesCommand>(parse_request(R"({"command":"list-glosses"})")->command));
  auto cancel = parse_request(R"({"command":"cancel","utterance":3})");
  EXPECT_EQ(std::get<CancelCommand>(cancel->command).utterance, 3u);
  EXPECT_FALSE(std::get<CancelCommand>(parse_request(R"({"command":"cancel"})")->command).utterance);
  auto rep = parse_request(R"({"command":"replace","utterance":2,"glosses":["AMI"]})");
  EXPECT_EQ(std::get<ReplaceCommand>(rep->command).utterance, 2u);
  auto get = parse_request(R"({"command":"get","property":"gaze"})");
  EXPECT_EQ(std::get<GetCommand>(get->command).property, Property::gaze);
  auto set = parse_request(R"({"command":"set","property":"speed","value":0.5})");
  EXPECT_EQ(std::get<double>(std::get<SetCommand>(set->command).value), 0.5);
  auto cam = parse_request(R"({"command":"set","property":"camera","value":"side"})");
  EXPECT_EQ(std::get<std::string>(std::get<SetCommand>(cam->command).value), "side");
  auto sub = parse_request(R"({"command":"subscribe","events":["sign-start","utterance-done"]})");
  EXPECT_EQ(std::get<SubscribeCommand>(sub->command).events,
            event_bit(EventKind::sign_start) | event_bit(EventKind::utterance_done));
  EXPECT_EQ(std::get<UnsubscribeCommand>(parse_request(R"({"command":"unsubscribe"})")->command).events,
            kAllEvents);
}

struct BadCase {
  const char* line;
  ErrorCode code;
  const char* where;
  const char* says;  // a part of the message
};

TEST(IpcProtocol, EachBadFieldIsNamed) {
  const BadCase cases[] = {
      {R"({"request_id":1})", ErrorCode::bad_value, "command", "missing"},
      {R"({"command":5})", ErrorCode::bad_value, "command", "expected a command name, found a number (5)"},
      {R"({"command":"dance"})", ErrorCode::unsupported, "command", "unknown command \"dance\""},
      {R"({"command":"ping","request_id":"x"})", ErrorCode::bad_value, "request_id", "expected an integer"},
      {R"({"command":"ping","request_id":1.5})", ErrorCode::bad_value, "request_id", "expected an integer"},
      {R"({"command":"ping","extra":1})", ErrorCode::bad_value, "extra", "unknown field \"extra\""},
      {R"({"command":"say"})", ErrorCode::bad_value, "glosses", "missing"},
      {R"({"command":"say","glosses":"MOI"})", ErrorCode::bad_value, "glosses", "expected an array"},
      {R"({"command":"say","glosses":[]})", ErrorCode::bad_value, "glosses", "expected 1 to 256 items"},
      {R"({"command":"say","glosses":["MOI",3]})", ErrorCode::bad_value, "glosses[1]", "found a number (3)"},
      {R"({"command":"say","glosses":[""]})", ErrorCode::bad_value, "glosses[0]", "of 1 to 128 bytes"},
      {R"({"command":"say","glosses":["A\u0001"]})", ErrorCode::bad_value, "glosses[0]",
       "control characters"},
      {R"({"command":"say","glosses":[{"reverse":true}]})", ErrorCode::bad_value, "glosses[0].gloss",
       "missing"},
      {R"({"command":"say","glosses":[{"gloss":"MOI","reverse":1}]})", ErrorCode::bad_value,
       "glosses[0].reverse", "expected true or false"},
      {R"({"command":"say","glosses":[{"gloss":"MOI","speed":"fast"}]})", ErrorCode::bad_value,
       "glosses[0].speed", "expected a number, found a string (\"fast\")"},
      {R"({"command":"say","glosses":[{"gloss":"MOI","speed":50}]})", ErrorCode::bad_value,
       "glosses[0].speed", "in [0.1, 10.0]"},
      {R"({"command":"say","glosses":[{"gloss":"MOI","repeat":0}]})", ErrorCode::bad_value,
       "glosses[0].repeat", "an integer in [1, 16]"},
      {R"({"command":"say","glosses":[{"gloss":"MOI","repeat":1.5}]})", ErrorCode::bad_value,
       "glosses[0].repeat", "an integer in [1, 16]"},
      {R"({"command":"say","glosses":[{"gloss":"MOI","location":[1,2]}]})", ErrorCode::bad_value,
       "glosses[0].location", "[x, y, z]"},
      {R"({"command":"say","glosses":[{"gloss":"MOI","location":[1,2,"z"]}]})", ErrorCode::bad_value,
       "glosses[0].location[2]", "expected a number"},
      {R"({"command":"say","glosses":[{"gloss":"MOI","hand":"left"}]})", ErrorCode::bad_value,
       "glosses[0].hand", "unknown field"},
      {R"({"command":"say","glosses":["MOI"],"priority":"now"})", ErrorCode::bad_value, "priority",
       "\"queue\" or \"interrupt\""},
      {R"({"command":"say","glosses":["MOI"],"fingerspell":"yes"})", ErrorCode::bad_value, "fingerspell",
       "true or false"},
      {R"({"command":"replace","glosses":["MOI"]})", ErrorCode::bad_value, "utterance", "missing"},
      {R"({"command":"cancel","utterance":0})", ErrorCode::bad_value, "utterance", "an integer in [1, "},
      {R"({"command":"cancel","utterance":-4})", ErrorCode::bad_value, "utterance", "an integer in [1, "},
      {R"({"command":"get"})", ErrorCode::bad_value, "property", "missing"},
      {R"({"command":"get","property":"volume"})", ErrorCode::bad_value, "property",
       "speed, camera, idle, gaze"},
      {R"({"command":"set","property":"idle"})", ErrorCode::bad_value, "value", "missing"},
      {R"({"command":"set","property":"idle","value":"on"})", ErrorCode::bad_value, "value", "true or false"},
      {R"({"command":"set","property":"speed","value":true})", ErrorCode::bad_value, "value", "a number"},
      {R"({"command":"set","property":"camera","value":3})", ErrorCode::bad_value, "value", "camera preset"},
      {R"({"command":"subscribe","events":["sign-start","dance"]})", ErrorCode::bad_value, "events[1]",
       "an event name"},
      {R"({"command":"subscribe","events":[]})", ErrorCode::bad_value, "events", "non-empty array"},
      {R"([1,2])", ErrorCode::bad_value, "request", "expected a JSON object, found an array of 2 items"},
      {R"("ping")", ErrorCode::bad_value, "request", "expected a JSON object"},
      {R"({"command":"ping","command":"say"})", ErrorCode::syntax, "line@byte 0", "duplicate key"},
      {R"({"command":"ping"} {})", ErrorCode::syntax, "", "invalid JSON"},
      {R"({"command":"ping")", ErrorCode::syntax, "", "invalid JSON"},
      {"{\"command\":\"p\xffng\"}", ErrorCode::syntax, "", "invalid JSON"},
      {"{\"command\":\"ping\"}\x01", ErrorCode::syntax, "", "invalid JSON"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.line);
    auto f = parse_fails(c.line);
    EXPECT_EQ(f.error.code, c.code) << f.error.to_string();
    if (*c.where != '\0') {
      EXPECT_EQ(f.error.where, c.where) << f.error.to_string();
    }
    EXPECT_NE(f.error.message.find(c.says), std::string::npos) << f.error.to_string();
  }
}

TEST(IpcProtocol, ErrorsKeepTheRequestId) {
  EXPECT_EQ(parse_fails(R"({"command":"say","request_id":42,"glosses":[1]})").request_id, 42);
  EXPECT_EQ(parse_fails(R"({"command":"dance","request_id":-3})").request_id, -3);
  EXPECT_FALSE(parse_fails(R"({"command":"ping","request_id":1)").request_id);
}

TEST(IpcProtocol, NulBytesAndInvalidUtf8AreSyntaxErrors) {
  const std::string nul_outside("{\"command\":\"ping\"}\0", 19);
  EXPECT_EQ(parse_fails(nul_outside).error.code, ErrorCode::syntax);
  const std::string nul_inside("{\"command\":\"pi\0ng\"}", 19);
  EXPECT_EQ(parse_fails(nul_inside).error.code, ErrorCode::syntax);
  EXPECT_EQ(parse_fails("{\"command\":\"say\",\"glosses\":[\"\xc3\x28\"]}").error.code, ErrorCode::syntax);
  EXPECT_EQ(parse_fails("{\"command\":\"say\",\"glosses\":[\"\xed\xa0\x80\"]}").error.code,
            ErrorCode::syntax);
  // An escaped NUL is valid JSON but not a valid gloss.
  EXPECT_EQ(parse_fails(R"({"command":"say","glosses":["A\u0000B"]})").error.where, "glosses[0]");
  // Valid UTF-8 glosses pass (LSF glosses can carry accents).
  EXPECT_TRUE(parse_request("{\"command\":\"say\",\"glosses\":[\"ÉTÉ\"]}"));
}

TEST(IpcProtocol, DepthIsCappedWithoutRecursion) {
  ParseLimits limits;
  std::string deep = R"({"command":"ping","x":)";
  for (int i = 0; i < 100000; ++i) deep += '[';
  auto f = parse_fails(deep, ParseLimits{.max_line_bytes = 1 << 20});
  EXPECT_EQ(f.error.code, ErrorCode::syntax);
  EXPECT_NE(f.error.message.find("nesting deeper than 16"), std::string::npos) << f.error.to_string();
  // Exactly at the cap parses (then fails on the unknown field, which proves the JSON was read).
  std::string at_cap = R"({"command":"ping","x":)";
  for (std::size_t i = 1; i < limits.max_depth; ++i) at_cap += '[';
  for (std::size_t i = 1; i < limits.max_depth; ++i) at_cap += ']';
  at_cap += '}';
  EXPECT_EQ(parse_fails(at_cap).error.where, "x");
}

TEST(IpcProtocol, LongLinesAreRefusedBeforeParsing) {
  std::string line = R"({"command":"ping","pad":")" + std::string(70000, 'x') + "\"}";
  auto f = parse_fails(line);
  EXPECT_EQ(f.error.code, ErrorCode::out_of_bounds);
  EXPECT_NE(f.error.message.find("at most 65536"), std::string::npos);
  // A trailing CR (CRLF clients) is not part of the line.
  EXPECT_TRUE(parse_request("{\"command\":\"ping\"}\r"));
}

TEST(IpcProtocol, RepliesAndEventsAreOneJsonLine) {
  std::string out;
  append_error_reply(out, 9, Error{ErrorCode::not_found, "glosses[1]", "unknown gloss 'FOO'"});
  ASSERT_EQ(out.back(), '\n');
  auto j = json::parse(out);
  EXPECT_EQ(j["request_id"], 9);
  EXPECT_EQ(j["error"], "glosses[1]: unknown gloss 'FOO'");
  EXPECT_EQ(j["code"], "not_found");
  EXPECT_TRUE(j["data"].is_null());

  out.clear();
  append_success_reply(out, std::nullopt, R"({"pong":true})");
  j = json::parse(out);
  EXPECT_TRUE(j["request_id"].is_null());
  EXPECT_EQ(j["error"], "success");

  out.clear();
  Event e;
  e.kind = EventKind::sign_start;
  e.utterance = 3;
  e.sign_index = 1;
  e.gloss = "A\"B\\\n\xff";  // quotes, backslash, newline and an invalid byte
  e.received_ns = 10;
  e.planned_ns = 20;
  e.shown_ns = 30;
  append_event(out, e);
  EXPECT_EQ(out.find('\n'), out.size() - 1);
  j = json::parse(out);
  EXPECT_EQ(j["event"], "sign-start");
  EXPECT_EQ(j["utterance"], 3);
  EXPECT_EQ(j["index"], 1);
  EXPECT_EQ(j["gloss"], "A\"B\\\n\xEF\xBF\xBD");
  EXPECT_EQ(j["received_ns"], 10);
  EXPECT_EQ(j["planned_ns"], 20);
  EXPECT_EQ(j["shown_ns"], 30);

  out.clear();
  e = Event{};
  e.kind = EventKind::utterance_done;
  e.utterance = 3;
  e.reason = DoneReason::replaced;
  append_event(out, e);
  j = json::parse(out);
  EXPECT_EQ(j["reason"], "replaced");
  EXPECT_FALSE(j.contains("gloss"));
}

TEST(IpcProtocol, PlanJsonCarriesMotionIdsAndSpeltWords) {
  PlanSummary p;
  p.utterance = 5;
  p.signs.push_back({"MOI", false, 2, 10, 74, 0, 640'000'000});
  p.signs.push_back({"B", true, 7, 0, 30, 640'000'000, 300'000'000});
  p.fingerspelled_words = {"B"};
  p.expected_duration_ns = 940'000'000;
  p.planned_ns = 99;
  auto j = json::parse(plan_json(p));
  EXPECT_EQ(j["utterance"], 5);
  EXPECT_EQ(j["signs"][0]["motion"]["sequence"], 2);
  EXPECT_EQ(j["signs"][0]["motion"]["frame_out"], 74);
  EXPECT_EQ(j["signs"][1]["fingerspelled"], true);
  EXPECT_EQ(j["fingerspelled"][0], "B");
  EXPECT_EQ(j["expected_duration_ns"], 940'000'000);
  std::string line;
  append_accepted_event(line, p, 11, 4);
  j = json::parse(line);
  EXPECT_EQ(j["event"], "accepted");
  EXPECT_EQ(j["request_id"], 4);
  EXPECT_EQ(j["received_ns"], 11);
  EXPECT_EQ(j["plan"]["signs"].size(), 2u);
}

// Mutations of valid lines (byte flips, insertions, deletions, truncations, splices of JSON tokens):
// the parser never crashes, and the reply it leads to is always one valid JSON line.
TEST(IpcProtocol, MutationRunNeverCrashes) {
  const std::vector<std::string> seeds = {
      R"({"command":"say","request_id":1,"glosses":["MOI",{"gloss":"AMI","speed":2,"repeat":3,"reverse":true,"location":[0,1,2]}],"priority":"queue","fingerspell":true})",
      R"({"command":"replace","request_id":2,"utterance":4,"glosses":["DEMANDER"]})",
      R"({"command":"set","request_id":3,"property":"camera","value":"side"})",
      R"({"command":"subscribe","events":["accepted","sign-end","underrun"]})",
      R"({"command":"cancel","utterance":18446744073709551615})",
  };
  const std::vector<std::string> tokens = {"{",
                                           "}",
                                           "[",
                                           "]",
                                           ",",
                                           ":",
                                           "\"",
                                           "\\",
                                           "null",
                                           "true",
                                           "1e999",
                                           "-0",
                                           "\\u0000",
                                           "\\ud800",
                                           "\xc0\xaf",
                                           "\xff",
                                           std::string(1, '\0'),
                                           "\"glosses\"",
                                           "\"command\"",
                                           "[[[[[[[[[[[[[[[[[[[["};
  std::mt19937 rng(20240607);
  std::size_t accepted = 0;
  for (int n = 0; n < 20000; ++n) {
    std::string s = seeds[rng() % seeds.size()];
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < edits && !s.empty(); ++k) {
      const std::size_t at = rng() % s.size();
      switch (rng() % 5) {
        case 0:
          s[at] = static_cast<char>(s[at] ^ (1 << (rng() % 8)));
          break;
        case 1:
          s.insert(at, tokens[rng() % tokens.size()]);
          break;
        case 2:
          s.erase(at, 1 + rng() % 8);
          break;
        case 3:
          s.resize(at);
          break;
        default:
          s.insert(at, 1, static_cast<char>(rng() % 256));
          break;
      }
    }
    auto r = parse_request(s);
    std::string out;
    if (r) {
      ++accepted;
      append_success_reply(out, r->request_id, "null");
    } else {
      EXPECT_FALSE(r.error().error.message.empty());
      append_error_reply(out, r.error().request_id, r.error().error);
    }
    ASSERT_EQ(out.find('\n'), out.size() - 1);
    ASSERT_TRUE(json::accept(std::string_view(out).substr(0, out.size() - 1))) << out;
  }
  // Some mutations leave valid requests (e.g. a flipped letter inside a gloss); most do not.
  EXPECT_GT(accepted, 0u);
  EXPECT_LT(accepted, 20000u);
}

}  // namespace
}  // namespace signcom::ipc
