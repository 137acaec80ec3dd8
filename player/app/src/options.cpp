#include "signcom/app/options.h"

#include <charconv>
#include <cmath>

namespace signcom::app {
namespace {

std::optional<double> number(std::string_view s) {
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

std::string_view usage() {
  return "usage: signcom-player --pack P (--say \"G1 G2 ...\" | --script FILE) [--display none] [--fps N]\n"
         "                      [--duration S] [--stats-json FILE] [--plan-json FILE] [--fingerspell]\n"
         "                      [--realtime]\n"
         "       rendering: [--display headless|x11|kms|none] [--size WxH] [--avatar FILE.glb]\n"
         "                      [--camera upper_body|face|full_body] [--out FILE.y4m] [--strip FILE.png]\n"
         "                      [--strip-frames N] [--snapshot-at SECONDS FILE.png]\n"
         "                      [--gltf-animation NAME|INDEX (no --pack needed)]\n"
         "       recognizer socket: [--socket PATH] (then --say / --script optional)\n";
}

Result<PlayerOptions> parse_options(std::span<const std::string_view> args) {
  PlayerOptions o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string_view a = args[i];
    auto value = [&]() -> Result<std::string_view> {
      if (i + 1 >= args.size()) return fail(ErrorCode::bad_value, std::string(a), "expected a value after " + std::string(a));
      return args[++i];
    };
    auto positive = [&](double max) -> Result<double> {
      auto v = value();
      if (!v) return std::unexpected(v.error());
      const auto n = number(*v);
      if (!n || !(*n > 0.0) || *n > max)
        return fail(ErrorCode::bad_value, std::string(a),
                    "found '" + std::string(*v) + "', expected a number in (0, " + std::to_string(static_cast<int>(max)) + "]");
      return *n;
    };
    if (a == "--help" || a == "-h") {
      o.help = true;
      return o;
    } else if (a == "--fingerspell") {
      o.fingerspell = true;
    } else if (a == "--realtime") {
      o.realtime = true;
    } else if (a == "--fps") {
      auto v = positive(1000.0);
      if (!v) return std::unexpected(v.error());
      o.fps = *v;
    } else if (a == "--duration") {
      auto v = positive(86400.0);
      if (!v) return std::unexpected(v.error());
      o.duration = *v;
    } else if (a == "--pack" || a == "--say" || a == "--script" || a == "--display" || a == "--stats-json" ||
               a == "--plan-json") {
      auto v = value();
      if (!v) return std::unexpected(v.error());
      const std::string s(*v);
      if (a == "--pack") o.pack = s;
      else if (a == "--say") o.say = s;
      else if (a == "--script") o.script = s;
      else if (a == "--display") o.display = s;
      else if (a == "--stats-json") o.stats_json = s;
      else o.plan_json = s;
    } else if (a == "--size") {
      auto v = value();
      if (!v) return std::unexpected(v.error());
      const auto x = v->find('x');
      const auto w = x == std::string_view::npos ? std::nullopt : number(v->substr(0, x));
      const auto h = x == std::string_view::npos ? std::nullopt : number(v->substr(x + 1));
      if (!w || !h || *w < 16 || *h < 16 || *w > 8192 || *h > 8192 || *w != std::floor(*w) || *h != std::floor(*h))
        return fail(ErrorCode::bad_value, "--size", "found '" + std::string(*v) + "', expected WxH with integers in [16, 8192]");
      o.width = static_cast<int>(*w);
      o.height = static_cast<int>(*h);
    } else if (a == "--strip-frames") {
      auto v = positive(64.0);
      if (!v) return std::unexpected(v.error());
      if (*v != std::floor(*v)) return fail(ErrorCode::bad_value, "--strip-frames", "expected an integer in [1, 64]");
      o.strip_frames = static_cast<int>(*v);
    } else if (a == "--snapshot-at") {
      auto v = value();
      if (!v) return std::unexpected(v.error());
      const auto n = number(*v);
      if (!n || *n < 0.0) return fail(ErrorCode::bad_value, "--snapshot-at", "found '" + std::string(*v) + "', expected seconds >= 0");
      auto f = value();
      if (!f) return std::unexpected(f.error());
      o.snapshot_at = *n;
      o.snapshot = std::string(*f);
    } else if (a == "--camera") {
      auto v = value();
      if (!v) return std::unexpected(v.error());
      if (*v != "upper_body" && *v != "face" && *v != "full_body")
        return fail(ErrorCode::bad_value, "--camera", "found '" + std::string(*v) + "', expected upper_body, face or full_body");
      o.camera = std::string(*v);
    } else if (a == "--avatar" || a == "--out" || a == "--strip" || a == "--gltf-animation") {
      auto v = value();
      if (!v) return std::unexpected(v.error());
      const std::string s(*v);
      if (a == "--avatar") o.avatar = s;
      else if (a == "--out") o.out_y4m = s;
      else if (a == "--strip") o.strip = s;
      else o.gltf_animation = s;
    } else if (a == "--socket") {
      auto v = value();
      if (!v) return std::unexpected(v.error());
      o.socket = std::string(*v);
    } else {
      return fail(ErrorCode::bad_value, std::string(a), "unknown option '" + std::string(a) + "'");
    }
  }
  if (o.gltf_animation) return o;  // the avatar's own animation: no pack, no utterance
  if (o.pack.empty()) return fail(ErrorCode::bad_value, "--pack", "expected --pack P");
  if (o.socket && !o.say && !o.script) return o;  // utterances come from the socket
  if (o.say.has_value() == o.script.has_value())
    return fail(ErrorCode::bad_value, o.say ? "--script" : "--say", "expected exactly one of --say and --script");
  return o;
}

}  // namespace signcom::app
