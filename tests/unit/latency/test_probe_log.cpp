// The probe log format: formatting, parsing back, and parse errors with their line numbers.

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "signcom/latency/probe_log.h"

namespace signcom::latency {
namespace {

ProbeEvent make(EventKind kind, std::int64_t t, std::uint64_t id = 0) {
  ProbeEvent e;
  e.kind = kind;
  e.t_ns = t;
  e.id = id;
  return e;
}

std::string line_of(const ProbeEvent& e) {
  std::array<char, 512> buf{};
  const std::size_t n = format_event(e, buf);
  return std::string(buf.data(), n);
}

TEST(ProbeLog, FormatsTheDocumentedLines) {
  ProbeEvent g = make(EventKind::gloss, 1000, 7);
  g.set_gloss("BONJOUR");
  EXPECT_EQ(line_of(g), "{\"ev\":\"gloss\",\"t\":1000,\"id\":7,\"gloss\":\"BONJOUR\"}\n");
  ProbeEvent p = make(EventKind::present, 2000, 7);
  p.marker = Marker::on;
  p.source = PresentSource::flip;
  EXPECT_EQ(line_of(p), "{\"ev\":\"present\",\"t\":2000,\"id\":7,\"marker\":\"on\",\"src\":\"flip\"}\n");
  ProbeEvent d = make(EventKind::photodiode, 3000);
  d.edge = Edge::fall;
  EXPECT_EQ(line_of(d), "{\"ev\":\"pd\",\"t\":3000,\"edge\":\"fall\"}\n");
  ProbeEvent c = make(EventKind::camera, 4000);
  c.error_ns = 33'333'333;
  EXPECT_EQ(line_of(c), "{\"ev\":\"cam\",\"t\":4000,\"edge\":\"rise\",\"err\":33333333}\n");
  EXPECT_EQ(line_of(make(EventKind::start, 5)),
            "{\"ev\":\"start\",\"t\":5,\"version\":1,\"clock\":\"monotonic\"}\n");
}

TEST(ProbeLog, RoundTripsEveryKindWithEscapes) {
  std::string text;
  ProbeEvent g = make(EventKind::gloss, -5, 3);
  g.set_gloss("A\"B\\C\n\x01");
  std::vector<ProbeEvent> in = {make(EventKind::start, 0), g, make(EventKind::plan, 10, 3),
                                make(EventKind::sample, 20, 3)};
  ProbeEvent p = make(EventKind::present, 30, 3);
  p.marker = Marker::off;
  p.source = PresentSource::clock;
  in.push_back(p);
  ProbeEvent c = make(EventKind::camera, 40);
  c.edge = Edge::fall;
  c.error_ns = 16;
  in.push_back(c);
  for (const auto& e : in) text += line_of(e);
  auto out = parse_probe_log(text, "mem");
  ASSERT_TRUE(out) << out.error().to_string();
  ASSERT_EQ(out->size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ((*out)[i].kind, in[i].kind) << i;
    EXPECT_EQ((*out)[i].t_ns, in[i].t_ns) << i;
    EXPECT_EQ((*out)[i].id, in[i].id) << i;
    EXPECT_EQ((*out)[i].marker, in[i].marker) << i;
    EXPECT_EQ((*out)[i].source, in[i].source) << i;
    EXPECT_EQ((*out)[i].edge, in[i].edge) << i;
    EXPECT_EQ((*out)[i].error_ns, in[i].error_ns) << i;
  }
  EXPECT_EQ((*out)[1].gloss_text(), "A\"B\\C\n\x01");
}

TEST(ProbeLog, LongGlossIsCutAtACodePoint) {
  ProbeEvent g;
  std::string text(62, 'A');
  text += "\xC3\xA9\xC3\xA9";  // 62 + 4 bytes: the cut at 63 would split the first 'é'
  g.set_gloss(text);
  EXPECT_EQ(g.gloss_text().size(), 62u);
  g.set_gloss("\xC3\xA9T\xC3\xA9");
  EXPECT_EQ(g.gloss_text(), "\xC3\xA9T\xC3\xA9");
}

TEST(ProbeLog, ParseErrorsNameTheLine) {
  struct Case {
    const char* text;
    ErrorCode code;
    const char* where;
  };
  const Case cases[] = {
      {"{\"ev\":\"start\",\"t\":0,\"version\":1}\n{not json\n", ErrorCode::syntax, "log:2"},
      {"{\"ev\":\"start\",\"t\":0,\"version\":1}\n\n[1,2]\n", ErrorCode::syntax, "log:3"},
      {"{\"ev\":\"plan\",\"id\":1}\n", ErrorCode::bad_value, "log:1"},
      {"{\"ev\":\"plan\",\"t\":\"x\",\"id\":1}\n", ErrorCode::bad_value, "log:1"},
      {"{\"ev\":\"plan\",\"t\":1,\"id\":-1}\n", ErrorCode::bad_value, "log:1"},
      {"\n\n\n{\"ev\":\"flash\",\"t\":1}\n", ErrorCode::bad_value, "log:4"},
      {"{\"ev\":\"pd\",\"t\":1,\"edge\":\"up\"}\n", ErrorCode::bad_value, "log:1"},
      {"{\"ev\":\"present\",\"t\":1,\"id\":1,\"marker\":\"on\"}\n", ErrorCode::bad_value, "log:1"},
      {"{\"ev\":\"cam\",\"t\":1,\"edge\":\"rise\"}\n", ErrorCode::bad_value, "log:1"},
      {"{\"ev\":\"start\",\"t\":0,\"version\":2}\n", ErrorCode::bad_version, "log:1"},
      {"{\"ev\":\"gloss\",\"t\":0,\"id\":1,\"gloss\":\"\xff\"}\n", ErrorCode::syntax, "log:1"},
  };
  for (const Case& c : cases) {
    auto r = parse_probe_log(c.text, "log");
    ASSERT_FALSE(r) << c.text;
    EXPECT_EQ(r.error().code, c.code) << c.text;
    EXPECT_EQ(r.error().where, c.where) << c.text;
  }
}

TEST(ProbeLog, WindowsLineEndsAndBlankLinesAreAccepted) {
  auto r = parse_probe_log(
      "{\"ev\":\"start\",\"t\":0,\"version\":1}\r\n  \r\n{\"ev\":\"plan\",\"t\":9,\"id\":2}", "x");
  ASSERT_TRUE(r) << r.error().to_string();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ((*r)[1].t_ns, 9);
}

TEST(ProbeLog, FileWriterAndReader) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "signcom_probe_log_test.ndjson").string();
  {
    auto log = ProbeLog::create(path, 100);
    ASSERT_TRUE(log) << log.error().to_string();
    ProbeEvent g = make(EventKind::gloss, 200, 1);
    g.set_gloss("MERCI");
    ASSERT_TRUE(log->write(g));
    ProbeLog moved = std::move(*log);
    ASSERT_TRUE(moved.write(make(EventKind::plan, 300, 1)));
  }
  auto events = read_probe_log(path);
  ASSERT_TRUE(events) << events.error().to_string();
  ASSERT_EQ(events->size(), 3u);
  EXPECT_EQ((*events)[0].kind, EventKind::start);
  EXPECT_EQ((*events)[0].t_ns, 100);
  EXPECT_EQ((*events)[1].gloss_text(), "MERCI");
  EXPECT_EQ((*events)[2].kind, EventKind::plan);
  std::filesystem::remove(path);
  auto missing = read_probe_log(path);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::io);
  auto bad = ProbeLog::create("/nonexistent-dir/x.ndjson", 0);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::io);
}

TEST(ProbeLog, EveryPrefixOfALogParsesOrNamesItsLastLine) {
  // Untrusted input: a log cut anywhere (a crashed player) never crashes the reader; either the cut
  // fell between lines or the error names the cut line.
  std::string text;
  for (int i = 0; i < 4; ++i) {
    ProbeEvent g = make(EventKind::gloss, 1000 * i, static_cast<std::uint64_t>(i));
    g.set_gloss("GLOSS");
    text += line_of(g);
    ProbeEvent p = make(EventKind::present, 1000 * i + 500, static_cast<std::uint64_t>(i));
    p.marker = Marker::on;
    text += line_of(p);
  }
  for (std::size_t n = 0; n <= text.size(); ++n) {
    const std::string_view prefix(text.data(), n);
    auto r = parse_probe_log(prefix, "cut");
    const std::size_t lines = static_cast<std::size_t>(std::count(prefix.begin(), prefix.end(), '\n'));
    if (n == 0 || text[n - 1] == '\n') {
      ASSERT_TRUE(r) << n;
      EXPECT_EQ(r->size(), lines);
    } else if (!r) {
      EXPECT_EQ(r.error().where, "cut:" + std::to_string(lines + 1)) << n;
    }
  }
}

}  // namespace
}  // namespace signcom::latency
