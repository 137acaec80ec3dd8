// y4m_side_by_side (image.h): two streams joined left and right, the shorter holding its last
// frame, and the errors of a bad stream (file and byte offset).

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "signcom/render/image.h"

namespace signcom::render {
namespace {

std::filesystem::path temp(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("signcom_join_" + name);
}

// A stream of `frames` frames of `w` x `h`, frame k filled with grey level `base + 10 k`.
void write_stream(const std::filesystem::path& p, int w, int h, int frames, int base, int fps = 25) {
  auto y = Y4mWriter::open(p, w, h, fps, 1);
  ASSERT_TRUE(y) << y.error().to_string();
  for (int k = 0; k < frames; ++k) {
    const auto v = static_cast<std::uint8_t>(base + 10 * k);
    Image img{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w * h * 4), v)};
    ASSERT_TRUE(y->write(img));
  }
  ASSERT_TRUE(y->close());
}

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(Y4mJoin, LeftBesideRightAndTheShorterHoldsItsLastFrame) {
  write_stream(temp("l.y4m"), 4, 2, 3, 50);
  write_stream(temp("r.y4m"), 6, 2, 2, 150);
  auto n = y4m_side_by_side(temp("l.y4m"), temp("r.y4m"), temp("o.y4m"));
  ASSERT_TRUE(n) << n.error().to_string();
  EXPECT_EQ(*n, 3u);
  const std::string o = read_all(temp("o.y4m"));
  const std::string header = "YUV4MPEG2 W10 H2 F25:1 Ip A1:1 C420jpeg\n";
  ASSERT_EQ(o.substr(0, header.size()), header);
  const std::size_t frame = 6 + 10 * 2 + 2 * (5 * 1);
  ASSERT_EQ(o.size(), header.size() + 3 * frame);
  std::uint8_t y_left[3];
  std::uint8_t y_right[3];
  for (int k = 0; k < 3; ++k) {
    const std::size_t at = header.size() + static_cast<std::size_t>(k) * frame + 6;
    y_left[k] = static_cast<std::uint8_t>(o[at]);
    y_right[k] = static_cast<std::uint8_t>(o[at + 4]);
    // Each luma row: 4 left pixels, then 6 right ones.
    EXPECT_EQ(static_cast<std::uint8_t>(o[at + 3]), y_left[k]);
    EXPECT_EQ(static_cast<std::uint8_t>(o[at + 9]), y_right[k]);
  }
  EXPECT_LT(y_left[0], y_left[1]);
  EXPECT_LT(y_left[1], y_left[2]);
  EXPECT_LT(y_left[0], y_right[0]);
  EXPECT_EQ(y_right[2], y_right[1]);  // the right stream ended: its last frame again
}

TEST(Y4mJoin, BadStreamsAreErrorsThatSayWhere) {
  write_stream(temp("a.y4m"), 4, 2, 2, 50);
  write_stream(temp("tall.y4m"), 4, 4, 2, 50);
  write_stream(temp("fast.y4m"), 4, 2, 2, 50, 50);
  auto h = y4m_side_by_side(temp("a.y4m"), temp("tall.y4m"), temp("o.y4m"));
  ASSERT_FALSE(h);
  EXPECT_EQ(h.error().code, ErrorCode::mismatch);
  auto f = y4m_side_by_side(temp("a.y4m"), temp("fast.y4m"), temp("o.y4m"));
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().code, ErrorCode::mismatch);
  {
    std::ofstream bad(temp("bad.y4m"), std::ios::binary);
    bad << "YUV4MPEG3 W4 H2\n";
  }
  auto s = y4m_side_by_side(temp("a.y4m"), temp("bad.y4m"), temp("o.y4m"));
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::syntax);
  EXPECT_NE(s.error().to_string().find("bad.y4m:0"), std::string::npos) << s.error().to_string();
  // A frame cut short: the error names the byte offset where the stream ended.
  std::string cut = read_all(temp("a.y4m"));
  cut.resize(cut.size() - 3);
  {
    std::ofstream out(temp("cut.y4m"), std::ios::binary);
    out << cut;
  }
  auto c = y4m_side_by_side(temp("cut.y4m"), temp("a.y4m"), temp("o.y4m"));
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, ErrorCode::syntax);
  EXPECT_NE(c.error().to_string().find("ends inside a frame"), std::string::npos) << c.error().to_string();
  auto missing = y4m_side_by_side(temp("none.y4m"), temp("a.y4m"), temp("o.y4m"));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::io);
}

}  // namespace
}  // namespace signcom::render
