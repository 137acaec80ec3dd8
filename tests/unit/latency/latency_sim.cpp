// A simulated latency measurement run, end to end through the probe API, the libgpiod backend (on
// the LD_PRELOAD fake gpiochip) and the camera marker detector (on a synthetic camera). It makes the
// committed example log (tests/data/latency/sim_probe.ndjson) and docs/img/latency_example.png
// (docs/latency_example.* come from the end-to-end host run, tests/unit/app/test_app_probe.py).
//
// Model (all on a virtual CLOCK_MONOTONIC from 1000 s, seeded, so the log is reproducible):
//   glosses every 1.2 s + U(0, 50) ms; plan 2 ms + Exp(mean 1.5 ms) after receipt;
//   a 60 Hz display: frame n samples at vsync_n + 0.5 ms and is flipped at vsync_{n+1};
//   the marker is drawn 3 frames; the photodiode rises 0.3 + U(3, 6) ms after the marker-on flip
//   and falls U(6, 10) ms after the marker-off flip (a slow-falling LCD);
//   a 30 Hz camera with a 7 ms phase watches the marker patch.
// usage: latency_sim OUT.ndjson [GLOSSES]

#include <dlfcn.h>

#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "fake_gpiochip.h"
#include "signcom/latency/marker_detector.h"
#include "signcom/latency/probe.h"
#include "signcom/platform/camera.h"
#include "signcom/platform/gpio.h"

namespace {

using namespace signcom;

constexpr std::int64_t kBase = 1'000'000'000'000;  // 1000 s
constexpr std::int64_t kVsync = 16'666'667;
constexpr std::int64_t kMs = 1'000'000;

struct Lit {
  std::int64_t from = 0, to = 0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: latency_sim OUT.ndjson [GLOSSES]\n");
    return 2;
  }
  const int glosses = argc > 2 ? std::atoi(argv[2]) : 200;
  auto drive = reinterpret_cast<FakeGpiochipDriveFn>(dlsym(RTLD_DEFAULT, "fake_gpiochip_drive"));
  auto config = reinterpret_cast<FakeGpiochipConfigFn>(dlsym(RTLD_DEFAULT, "fake_gpiochip_config"));
  if (drive == nullptr || config == nullptr) {
    std::fprintf(stderr, "latency_sim: run with LD_PRELOAD=libsigncom_fake_gpiochip.so\n");
    return 1;
  }
  config()->wire_out = -1;  // the display, not the marker pulse, drives the photodiode line

  platform::GpioConfig gc;
  gc.marker_line = static_cast<int>(kFakeWireOut);
  gc.photodiode_line = static_cast<int>(kFakeWireIn);
  auto gpio = platform::open_gpio(gc);
  if (!gpio) {
    std::fprintf(stderr, "latency_sim: %s\n", gpio.error().to_string().c_str());
    return 1;
  }
  auto log = latency::ProbeLog::create(argv[1], kBase);
  if (!log) {
    std::fprintf(stderr, "latency_sim: %s\n", log.error().to_string().c_str());
    return 1;
  }
  latency::LatencyProbe probe(*log, gpio->get());

  std::mt19937_64 rng(20261214);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::exponential_distribution<double> plan_extra(1.0 / 1.5);
  struct Gloss {
    std::int64_t receipt, plan;
    bool received = false, planned = false, started = false;
  };
  std::vector<Gloss> gl;
  for (int k = 0; k < glosses; ++k) {
    const std::int64_t t =
        kBase + 200 * kMs + k * 1200 * kMs + static_cast<std::int64_t>(unit(rng) * 50 * kMs);
    gl.push_back({t, t + 2 * kMs + static_cast<std::int64_t>(plan_extra(rng) * kMs)});
  }
  std::vector<Lit> lit;
  const std::int64_t end = gl.back().receipt + 1000 * kMs;
  std::size_t next_sign = 0;
  for (std::int64_t n = 0; kBase + n * kVsync < end; ++n) {
    const std::int64_t vsync = kBase + n * kVsync, sample = vsync + kMs / 2, flip = vsync + kVsync;
    for (std::size_t i = 0; i < gl.size(); ++i) {
      if (!gl[i].received && gl[i].receipt <= sample) {
        probe.on_gloss(i + 1, "SIGN" + std::to_string(i + 1), gl[i].receipt);
        gl[i].received = true;
      }
      if (!gl[i].planned && gl[i].plan <= sample) {
        probe.on_plan(i + 1, gl[i].plan);
        gl[i].planned = true;
      }
    }
    std::optional<std::uint64_t> started;
    if (next_sign < gl.size() && gl[next_sign].planned) {
      started = next_sign + 1;
      probe.on_frame_sampled(next_sign + 1, sample);
      ++next_sign;
    }
    const bool was_lit = !lit.empty() && lit.back().to == 0;
    const bool draw = probe.begin_frame(started);
    probe.on_present(flip, latency::PresentSource::flip);
    if (draw && !was_lit) {
      const std::int64_t rise = flip + 300'000 + static_cast<std::int64_t>((3.0 + 3.0 * unit(rng)) * kMs);
      drive(kFakeWireIn, 1, static_cast<std::uint64_t>(rise));
      lit.push_back({rise, 0});
    } else if (!draw && was_lit) {
      const std::int64_t fall = flip + static_cast<std::int64_t>((6.0 + 4.0 * unit(rng)) * kMs);
      drive(kFakeWireIn, 0, static_cast<std::uint64_t>(fall));
      lit.back().to = fall;
    }
    probe.poll(flip);
  }

  // The camera: 30 Hz from a 7 ms phase; the patch is lit while the photodiode is.
  platform::SyntheticCameraConfig cc;
  cc.width = 32;
  cc.height = 24;
  cc.start_ns = kBase + 7 * kMs;
  cc.period_ns = 33'333'333;
  cc.frames = static_cast<std::uint32_t>((end - cc.start_ns) / cc.period_ns);
  std::size_t cursor = 0;
  cc.paint = [&](std::int64_t t, std::span<std::uint8_t> luma) {
    while (cursor < lit.size() && lit[cursor].to != 0 && lit[cursor].to <= t) ++cursor;
    const bool on =
        cursor < lit.size() && lit[cursor].from <= t && (lit[cursor].to == 0 || t < lit[cursor].to);
    std::fill(luma.begin(), luma.end(), on ? std::uint8_t{230} : std::uint8_t{25});
  };
  auto camera = platform::make_synthetic_camera(cc);
  latency::MarkerDetectorConfig dc;
  dc.patch = {8, 8, 8, 8};
  latency::MarkerDetector detector(dc, cc.period_ns);
  for (;;) {
    auto frame = camera->capture(0);
    if (!frame || !frame->has_value()) break;
    if (auto d = detector.feed(**frame)) probe.log(latency::MarkerDetector::to_event(*d));
  }
  const auto stats = (*gpio)->stats();
  std::fprintf(stderr, "latency_sim: %d glosses, %llu edges read, %llu logged events, %llu log errors\n",
               glosses, static_cast<unsigned long long>(stats.events),
               static_cast<unsigned long long>(probe.stats().events_logged),
               static_cast<unsigned long long>(probe.stats().log_errors));
  return probe.stats().log_errors == 0 && probe.stats().gpio_errors == 0 ? 0 : 1;
}
