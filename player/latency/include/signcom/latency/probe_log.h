#pragma once
// The latency probe log: one JSON object per line, every time CLOCK_MONOTONIC nanoseconds
// (platform/clock.h). docs/latency.md documents the format:
//
//   {"ev":"start","t":T,"version":1,"clock":"monotonic"}
//   {"ev":"gloss","t":T,"id":7,"gloss":"BONJOUR"}     socket receipt of gloss 7
//   {"ev":"plan","t":T,"id":7}                        its plan is ready
//   {"ev":"sample","t":T,"id":7}                      the first frame of its sign is sampled
//   {"ev":"present","t":T,"id":7,"marker":"on","src":"flip"}   that frame (marker drawn) presented
//   {"ev":"present","t":T,"id":7,"marker":"off","src":"flip"}  the first frame without the marker
//   {"ev":"pd","t":T,"edge":"rise"}                   photodiode edge (the kernel's GPIO stamp)
//   {"ev":"cam","t":T,"edge":"rise","err":E}          camera detection, error bound E ns
//
// Writing formats into a stack buffer and issues one write(2): no allocation.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "signcom/core/error.h"

namespace signcom::latency {

inline constexpr int kProbeLogVersion = 1;

enum class EventKind : std::uint8_t { start, gloss, plan, sample, present, photodiode, camera };
enum class Marker : std::uint8_t { none, on, off };
// Where a present time comes from: the page-flip event (kms), the return from eglSwapBuffers (x11),
// or a deterministic frame clock (headless).
enum class PresentSource : std::uint8_t { swap, flip, clock };
enum class Edge : std::uint8_t { rise, fall };

std::string_view to_string(EventKind kind);
std::string_view to_string(Marker marker);
std::string_view to_string(PresentSource source);
std::string_view to_string(Edge edge);

inline constexpr std::size_t kMaxGlossBytes = 63;

struct ProbeEvent {
  EventKind kind = EventKind::start;
  std::int64_t t_ns = 0;
  std::uint64_t id = 0;                          // gloss, plan, sample, present
  Marker marker = Marker::none;                  // present
  PresentSource source = PresentSource::swap;    // present
  Edge edge = Edge::rise;                        // photodiode, camera
  std::int64_t error_ns = 0;                     // camera: the detection's error bound
  std::array<char, kMaxGlossBytes + 1> gloss{};  // gloss: NUL-terminated UTF-8, cut at a code point

  // Copies `text` into `gloss`, cut to kMaxGlossBytes at a code point boundary.
  void set_gloss(std::string_view text);
  std::string_view gloss_text() const;
};

// Formats `event` as one line (with '\n') into `out`; returns the bytes used (0 if `out` is too
// small, which 512 bytes never is).
std::size_t format_event(const ProbeEvent& event, std::span<char> out);

// Appends events to a file. Move-only; closes its file.
class ProbeLog {
 public:
  // Creates or truncates `path` and writes the start line.
  static Result<ProbeLog> create(const std::string& path, std::int64_t start_ns);
  ProbeLog(ProbeLog&& other) noexcept;
  ProbeLog& operator=(ProbeLog&& other) noexcept;
  ProbeLog(const ProbeLog&) = delete;
  ProbeLog& operator=(const ProbeLog&) = delete;
  ~ProbeLog();

  Result<void> write(const ProbeEvent& event);
  const std::string& path() const { return path_; }

 private:
  ProbeLog(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  int fd_ = -1;
  std::string path_;
};

// Parses a whole log. `name` is used in errors ("name:LINE"): ErrorCode::syntax for a line that is
// not a JSON object, bad_value for a missing or mistyped member or an unknown "ev",
// bad_version for a start line of another version. Empty lines are skipped.
Result<std::vector<ProbeEvent>> parse_probe_log(std::string_view text, std::string_view name);
Result<std::vector<ProbeEvent>> read_probe_log(const std::string& path);

}  // namespace signcom::latency
