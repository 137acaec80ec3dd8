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
         "       recognizer socket: [--socket PATH] (then --say / --script optional)\n"
         "                      [--socket-max-clients N] [--socket-allow-uid N]... [--socket-allow-gid N]...\n"
         "                      [--socket-deny-own-uid]\n"
         "       latency probe: [--probe-log FILE] [--marker-frames N] [--marker-rect X,Y,W,H]\n"
         "                      [--gpio-chip NAME] [--gpio-marker-line N] [--gpio-photodiode-line N]\n"
         "                      [--gpio-photodiode-active-low] [--gpio-pulse-us N]\n"
         "                      [--probe-camera DEVICE] [--self-view DEVICE]\n"
         "       device: [--stream-pool-mb N] [--watchdog-timeout S] [--config FILE] [--print-config]\n"
         "       signcom-player latency-report LOG [--json] [--png FILE] [--csv FILE]\n";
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
    } else if (a == "--socket-max-clients" || a == "--stream-pool-mb" || a == "--marker-frames" ||
               a == "--gpio-marker-line" || a == "--gpio-photodiode-line" || a == "--gpio-pulse-us" ||
               a == "--socket-allow-uid" || a == "--socket-allow-gid") {
      auto v = value();
      if (!v) return std::unexpected(v.error());
      const auto n = number(*v);
      const bool line = a == "--gpio-marker-line" || a == "--gpio-photodiode-line";
      const bool id = a == "--socket-allow-uid" || a == "--socket-allow-gid";
      const double lo = line ? -1.0 : id ? 0.0 : 1.0;
      const double hi = a == "--socket-max-clients" ? 1024.0
                        : a == "--stream-pool-mb"   ? 4096.0
                        : a == "--marker-frames"    ? 60.0
                        : a == "--gpio-pulse-us"    ? 1e6
                        : line                      ? 4095.0
                                                    : 4294967294.0;
      if (!n || *n != std::floor(*n) || *n < lo || *n > hi)
        return fail(ErrorCode::bad_value, std::string(a),
                    "found '" + std::string(*v) + "', expected an integer in [" + std::to_string(static_cast<long long>(lo)) +
                        ", " + std::to_string(static_cast<long long>(hi)) + "]");
      if (a == "--socket-max-clients") o.socket_max_clients = static_cast<std::size_t>(*n);
      else if (a == "--stream-pool-mb") o.stream_pool_mb = static_cast<std::size_t>(*n);
      else if (a == "--marker-frames") o.marker_frames = static_cast<int>(*n);
      else if (a == "--gpio-marker-line") o.gpio_marker_line = static_cast<int>(*n);
      else if (a == "--gpio-photodiode-line") o.gpio_photodiode_line = static_cast<int>(*n);
      else if (a == "--gpio-pulse-us") o.gpio_pulse_us = static_cast<int>(*n);
      else if (a == "--socket-allow-uid") o.socket_allow_uids.push_back(static_cast<std::uint32_t>(*n));
      else o.socket_allow_gids.push_back(static_cast<std::uint32_t>(*n));
    } else if (a == "--socket-deny-own-uid") {
      o.socket_allow_own_uid = false;
    } else if (a == "--gpio-photodiode-active-low") {
      o.gpio_photodiode_active_low = true;
    } else if (a == "--print-config") {
      o.print_config = true;
    } else if (a == "--watchdog-timeout") {
      auto v = value();
      if (!v) return std::unexpected(v.error());
      const auto n = number(*v);
      if (!n || *n < 0.0 || *n > 3600.0)
        return fail(ErrorCode::bad_value, "--watchdog-timeout", "found '" + std::string(*v) + "', expected seconds in [0, 3600]");
      o.watchdog_s = *n;
    } else if (a == "--marker-rect") {
      auto v = value();
      if (!v) return std::unexpected(v.error());
      std::array<int, 4> r{};
      std::string_view rest = *v;
      bool ok = true;
      for (std::size_t k = 0; k < 4 && ok; ++k) {
        const auto comma = rest.find(',');
        const std::string_view item = rest.substr(0, comma);
        const auto n = number(item);
        ok = n && *n == std::floor(*n) && *n >= 0.0 && *n <= 8192.0 && (k < 2 || *n >= 1.0) &&
             ((k == 3) == (comma == std::string_view::npos));
        if (ok) r[k] = static_cast<int>(*n);
        rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
      }
      if (!ok)
        return fail(ErrorCode::bad_value, "--marker-rect",
                    "found '" + std::string(*v) + "', expected X,Y,W,H: integers in [0, 8192], W and H >= 1");
      o.marker_rect = r;
    } else if (a == "--probe-log" || a == "--gpio-chip" || a == "--probe-camera" || a == "--self-view" ||
               a == "--config") {
      auto v = value();
      if (!v) return std::unexpected(v.error());
      const std::string s(*v);
      if (a == "--probe-log") o.probe_log = s;
      else if (a == "--gpio-chip") o.gpio_chip = s;
      else if (a == "--probe-camera") o.probe_camera = s;
      else if (a == "--self-view") o.self_view = s;
      else o.config = s;
    } else if (a == "--socket") {
      auto v = value();
      if (!v) return std::unexpected(v.error());
      o.socket = std::string(*v);
    } else {
      return fail(ErrorCode::bad_value, std::string(a), "unknown option '" + std::string(a) + "'");
    }
  }
  if (o.print_config || o.gltf_animation) return o;  // the avatar's own animation: no pack, no utterance
  if (o.pack.empty()) return fail(ErrorCode::bad_value, "--pack", "expected --pack P");
  if (o.socket && !o.say && !o.script) return o;  // utterances come from the socket
  if (o.say.has_value() == o.script.has_value())
    return fail(ErrorCode::bad_value, o.say ? "--script" : "--say", "expected exactly one of --say and --script");
  return o;
}

}  // namespace signcom::app
