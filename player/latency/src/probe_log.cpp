#include "signcom/latency/probe_log.h"

#include <fcntl.h>
#include <unistd.h>

#include <cassert>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace signcom::latency {

std::string_view to_string(EventKind kind) {
  switch (kind) {
    case EventKind::start:
      return "start";
    case EventKind::gloss:
      return "gloss";
    case EventKind::plan:
      return "plan";
    case EventKind::sample:
      return "sample";
    case EventKind::present:
      return "present";
    case EventKind::photodiode:
      return "pd";
    case EventKind::camera:
      return "cam";
  }
  return "?";
}

std::string_view to_string(Marker marker) {
  switch (marker) {
    case Marker::none:
      return "none";
    case Marker::on:
      return "on";
    case Marker::off:
      return "off";
  }
  return "?";
}

std::string_view to_string(PresentSource source) {
  switch (source) {
    case PresentSource::swap:
      return "swap";
    case PresentSource::flip:
      return "flip";
    case PresentSource::clock:
      return "clock";
  }
  return "?";
}

std::string_view to_string(Edge edge) {
  return edge == Edge::rise ? "rise" : "fall";
}

void ProbeEvent::set_gloss(std::string_view text) {
  std::size_t n = std::min(text.size(), kMaxGlossBytes);
  // Never cut inside a UTF-8 sequence: back off over continuation bytes.
  if (n < text.size()) {
    while (n > 0 && (static_cast<unsigned char>(text[n]) & 0xC0) == 0x80) --n;
  }
  std::memcpy(gloss.data(), text.data(), n);
  gloss[n] = '\0';
}

std::string_view ProbeEvent::gloss_text() const {
  return std::string_view(gloss.data());
}

namespace {

// Appends printf output to out[used..]; returns false when it does not fit.
[[gnu::format(printf, 3, 4)]] bool append(std::span<char> out, std::size_t& used, const char* format, ...) {
  va_list ap;
  va_start(ap, format);
  const int n = std::vsnprintf(out.data() + used, out.size() - used, format, ap);
  va_end(ap);
  if (n < 0 || used + static_cast<std::size_t>(n) >= out.size()) return false;
  used += static_cast<std::size_t>(n);
  return true;
}

bool append_json_string(std::span<char> out, std::size_t& used, std::string_view text) {
  if (!append(out, used, "\"")) return false;
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    const bool ok = c == '"' || c == '\\' ? append(out, used, "\\%c", ch)
                    : c < 0x20            ? append(out, used, "\\u%04x", c)
                                          : append(out, used, "%c", ch);
    if (!ok) return false;
  }
  return append(out, used, "\"");
}

}  // namespace

std::size_t format_event(const ProbeEvent& e, std::span<char> out) {
  std::size_t used = 0;
  const auto kind = to_string(e.kind);
  bool ok = append(out, used, "{\"ev\":\"%.*s\",\"t\":%lld", static_cast<int>(kind.size()), kind.data(),
                   static_cast<long long>(e.t_ns));
  switch (e.kind) {
    case EventKind::start:
      ok = ok && append(out, used, ",\"version\":%d,\"clock\":\"monotonic\"", kProbeLogVersion);
      break;
    case EventKind::gloss:
      ok = ok && append(out, used, ",\"id\":%llu,\"gloss\":", static_cast<unsigned long long>(e.id)) &&
           append_json_string(out, used, e.gloss_text());
      break;
    case EventKind::plan:
    case EventKind::sample:
      ok = ok && append(out, used, ",\"id\":%llu", static_cast<unsigned long long>(e.id));
      break;
    case EventKind::present:
      ok = ok && append(out, used, ",\"id\":%llu,\"marker\":\"%s\",\"src\":\"%s\"",
                        static_cast<unsigned long long>(e.id), to_string(e.marker).data(),
                        to_string(e.source).data());
      break;
    case EventKind::photodiode:
      ok = ok && append(out, used, ",\"edge\":\"%s\"", to_string(e.edge).data());
      break;
    case EventKind::camera:
      ok = ok && append(out, used, ",\"edge\":\"%s\",\"err\":%lld", to_string(e.edge).data(),
                        static_cast<long long>(e.error_ns));
      break;
  }
  ok = ok && append(out, used, "}\n");
  return ok ? used : 0;
}

Result<ProbeLog> ProbeLog::create(const std::string& path, std::int64_t start_ns) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0)
    return fail(ErrorCode::io, path, std::string("cannot create the probe log: ") + std::strerror(errno));
  ProbeLog log(fd, path);
  ProbeEvent start;
  start.kind = EventKind::start;
  start.t_ns = start_ns;
  if (auto r = log.write(start); !r) return std::unexpected(r.error());
  return log;
}

ProbeLog::ProbeLog(ProbeLog&& other) noexcept : fd_(other.fd_), path_(std::move(other.path_)) {
  other.fd_ = -1;
}

ProbeLog& ProbeLog::operator=(ProbeLog&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    path_ = std::move(other.path_);
    other.fd_ = -1;
  }
  return *this;
}

ProbeLog::~ProbeLog() {
  if (fd_ >= 0) ::close(fd_);
}

Result<void> ProbeLog::write(const ProbeEvent& event) {
  // 512 bytes hold the longest event: a 63-byte gloss of control bytes escaped as \u00XX is 378.
  std::array<char, 512> line{};
  const std::size_t n = format_event(event, line);
  assert(n > 0);
  if (n == 0) return fail(ErrorCode::bad_value, path_, "event does not fit a log line");
  const ssize_t written = ::write(fd_, line.data(), n);
  if (written != static_cast<ssize_t>(n)) {
    return fail(ErrorCode::io, path_, std::string("writing the probe log failed: ") + std::strerror(errno));
  }
  return {};
}

namespace {

using json = nlohmann::json;

Result<std::int64_t> get_int(const json& j, const char* key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number_integer()) {
    return fail(ErrorCode::bad_value, where, std::string("expected an integer \"") + key + "\"");
  }
  return it->get<std::int64_t>();
}

Result<std::string> get_string(const json& j, const char* key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_string()) {
    return fail(ErrorCode::bad_value, where, std::string("expected a string \"") + key + "\"");
  }
  return it->get<std::string>();
}

Result<ProbeEvent> parse_line(std::string_view line, const std::string& where) {
  const json j = json::parse(line, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    return fail(ErrorCode::syntax, where, "expected one JSON object per line");
  }
  auto ev = get_string(j, "ev", where);
  if (!ev) return std::unexpected(ev.error());
  auto t = get_int(j, "t", where);
  if (!t) return std::unexpected(t.error());
  ProbeEvent e;
  e.t_ns = *t;
  auto need_id = [&]() -> Result<void> {
    auto id = get_int(j, "id", where);
    if (!id) return std::unexpected(id.error());
    if (*id < 0) return fail(ErrorCode::bad_value, where, "expected \"id\" >= 0");
    e.id = static_cast<std::uint64_t>(*id);
    return {};
  };
  auto need_edge = [&]() -> Result<void> {
    auto edge = get_string(j, "edge", where);
    if (!edge) return std::unexpected(edge.error());
    if (*edge != "rise" && *edge != "fall") {
      return fail(ErrorCode::bad_value, where,
                  "\"edge\" is \"" + *edge + "\", expected \"rise\" or \"fall\"");
    }
    e.edge = *edge == "rise" ? Edge::rise : Edge::fall;
    return {};
  };
  Result<void> ok;
  if (*ev == "start") {
    e.kind = EventKind::start;
    auto version = get_int(j, "version", where);
    if (!version) return std::unexpected(version.error());
    if (*version != kProbeLogVersion) {
      return fail(
          ErrorCode::bad_version, where,
          "log version " + std::to_string(*version) + ", expected " + std::to_string(kProbeLogVersion));
    }
  } else if (*ev == "gloss") {
    e.kind = EventKind::gloss;
    ok = need_id();
    auto gloss = get_string(j, "gloss", where);
    if (!gloss) return std::unexpected(gloss.error());
    e.set_gloss(*gloss);
  } else if (*ev == "plan" || *ev == "sample") {
    e.kind = *ev == "plan" ? EventKind::plan : EventKind::sample;
    ok = need_id();
  } else if (*ev == "present") {
    e.kind = EventKind::present;
    ok = need_id();
    auto marker = get_string(j, "marker", where);
    auto src = get_string(j, "src", where);
    if (!marker) return std::unexpected(marker.error());
    if (!src) return std::unexpected(src.error());
    if (*marker == "on")
      e.marker = Marker::on;
    else if (*marker == "off")
      e.marker = Marker::off;
    else if (*marker == "none")
      e.marker = Marker::none;
    else
      return fail(ErrorCode::bad_value, where, "\"marker\" is \"" + *marker + "\", expected on, off or none");
    if (*src == "swap")
      e.source = PresentSource::swap;
    else if (*src == "flip")
      e.source = PresentSource::flip;
    else if (*src == "clock")
      e.source = PresentSource::clock;
    else
      return fail(ErrorCode::bad_value, where, "\"src\" is \"" + *src + "\", expected swap, flip or clock");
  } else if (*ev == "pd") {
    e.kind = EventKind::photodiode;
    ok = need_edge();
  } else if (*ev == "cam") {
    e.kind = EventKind::camera;
    ok = need_edge();
    auto err = get_int(j, "err", where);
    if (!err) return std::unexpected(err.error());
    e.error_ns = *err;
  } else {
    return fail(ErrorCode::bad_value, where,
                "unknown \"ev\" \"" + *ev + "\", expected start, gloss, plan, sample, present, pd or cam");
  }
  if (!ok) return std::unexpected(ok.error());
  return e;
}

}  // namespace

Result<std::vector<ProbeEvent>> parse_probe_log(std::string_view text, std::string_view name) {
  std::vector<ProbeEvent> events;
  std::size_t line_no = 0;
  while (!text.empty()) {
    ++line_no;
    const std::size_t end = std::min(text.find('\n'), text.size());
    std::string_view line = text.substr(0, end);
    text.remove_prefix(std::min(end + 1, text.size()));
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.find_first_not_of(" \t") == std::string_view::npos) continue;
    auto event = parse_line(line, std::string(name) + ":" + std::to_string(line_no));
    if (!event) return std::unexpected(event.error());
    events.push_back(*event);
  }
  return events;
}

Result<std::vector<ProbeEvent>> read_probe_log(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return fail(ErrorCode::io, path, std::string("cannot open the probe log: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  return parse_probe_log(text.str(), path);
}

}  // namespace signcom::latency
