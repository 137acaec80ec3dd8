// kms_present_bench: what each FlipWait costs, measured with KmsOutput::present (the KMS display's
// per-frame step) against the fake DRM device on a simulated vblank schedule (LD_PRELOAD of
// libsigncom_fake_drm.so). A model of the kernel's page-flip uAPI, not a display: the vblanks are the
// fake's, the "drawing" is a sleep. Prints one markdown table (docs/latency.md).
//
//   kms_present_bench [FRAMES [PERIOD_MS [DRAW_MS]]]      defaults 240, 16.667, 4
//
// Each frame: "sample" (t_start), draw (sleep DRAW_MS), present() (t_call to t_return). Two loop
// pacings: `present()` runs frames back to back, paced by present() alone; `its own deadline` sleeps to
// its own deadline (period PERIOD_MS, half a period out of phase with the vblanks), as the frame loop
// does with --realtime. The flip time of each frame is the device's (its flip log, by framebuffer).

#include <dlfcn.h>
#include <fcntl.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <drm_fourcc.h>

#include "fake_drm.h"
#include "kms_output.h"
#include "signcom/platform/clock.h"

namespace {

using signcom::platform::monotonic_ns;
using signcom::platform::detail::FlipWait;
using signcom::platform::detail::KmsOutput;

void sleep_until(std::int64_t ns) {
  const timespec ts{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

// Nearest-rank percentile of `v` (sorted here), in milliseconds.
double percentile_ms(std::vector<std::int64_t> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  std::size_t rank = static_cast<std::size_t>(p / 100.0 * static_cast<double>(v.size()) + 0.999999);
  rank = std::clamp<std::size_t>(rank, 1, v.size());
  return static_cast<double>(v[rank - 1]) * 1e-6;
}

struct Frame {
  std::uint32_t fb = 0;
  std::int64_t start_ns = 0;
  std::int64_t call_ns = 0;
  std::int64_t return_ns = 0;
  bool in_flight_at_return = false;
};

// One run; false when the device or KmsOutput refused something (printed).
bool run(FlipWait wait, bool loop_paced, int frames, std::int64_t period_ns, std::int64_t draw_ns) {
  auto* config = reinterpret_cast<FakeDrmConfigFn>(dlsym(RTLD_DEFAULT, "fake_drm_config"))();
  const FakeDrmFlipLog* log = reinterpret_cast<FakeDrmFlipLogFn>(dlsym(RTLD_DEFAULT, "fake_drm_flip_log"))();
  config->vblank_period_ns = period_ns;
  const int fd = open(kFakeDrmPath, O_RDWR | O_CLOEXEC);
  if (fd < 0) return false;
  bool ok = true;
  {
    auto out = KmsOutput::open(fd);
    if (!out) {
      std::fprintf(stderr, "%s\n", out.error().to_string().c_str());
      close(fd);
      return false;
    }
    // Three framebuffers in turn, as GBM would give them (one on screen, one in flight, one drawn).
    std::vector<std::uint32_t> fbs;
    for (std::uint32_t h = 1; h <= 3; ++h) {
      auto fb = out->add_framebuffer(h, 640, 480, 2560, DRM_FORMAT_XRGB8888);
      if (!fb) {
        std::fprintf(stderr, "%s\n", fb.error().to_string().c_str());
        ok = false;
      } else {
        fbs.push_back(*fb);
      }
    }
    std::vector<Frame> f(static_cast<std::size_t>(frames));
    std::int64_t loop_t0 = 0;
    for (int i = 0; i < frames && ok && !fbs.empty(); ++i) {
      Frame& fr = f[static_cast<std::size_t>(i)];
      if (loop_paced && i > 0) sleep_until(loop_t0 + i * period_ns);
      fr.fb = fbs[static_cast<std::size_t>(i) % fbs.size()];
      fr.start_ns = monotonic_ns();
      sleep_until(fr.start_ns + draw_ns);
      fr.call_ns = monotonic_ns();
      auto p = out->present(fr.fb, wait);
      fr.return_ns = monotonic_ns();
      fr.in_flight_at_return = out->flip_pending();
      if (!p) {
        std::fprintf(stderr, "frame %d: %s\n", i, p.error().to_string().c_str());
        ok = false;
      }
      if (i == 0) loop_t0 = fr.return_ns + period_ns / 2;  // the modeset is vblank 0: half a period off
    }
    if (ok && !out->wait_for_flip()) ok = false;
    // Frame i (i >= 1) is flip i - 1 of the device's log.
    std::vector<std::int64_t> blocked, call_to_flip, start_to_flip, interval;
    std::uint64_t missed = 0, in_flight = 0;
    const std::uint64_t logged = std::min<std::uint64_t>(log->count, FakeDrmFlipLog::kCapacity);
    for (std::uint64_t k = 2; k < logged && ok; ++k) {  // frames 3.. (the first flips settle the phase)
      const Frame& fr = f[k + 1];
      const FakeDrmFlip& flip = log->flips[k];
      if (flip.fb != fr.fb) {
        std::fprintf(stderr, "flip %llu shows fb %u, not frame %llu's\n", static_cast<unsigned long long>(k),
                     flip.fb, static_cast<unsigned long long>(k + 1));
        ok = false;
      }
      blocked.push_back(fr.return_ns - fr.call_ns);
      call_to_flip.push_back(flip.completed_ns - fr.call_ns);
      start_to_flip.push_back(flip.completed_ns - fr.start_ns);
      interval.push_back(flip.completed_ns - log->flips[k - 1].completed_ns);
      missed += flip.sequence - log->flips[k - 1].sequence - 1;
      in_flight += fr.in_flight_at_return ? 1 : 0;
    }
    const double n = static_cast<double>(blocked.size());
    if (ok) {
      std::printf("| %s | %s | %.2f / %.2f | %.2f / %.2f | %.2f / %.2f | %.2f | %llu | %.2f | %d |\n",
                  wait == FlipWait::own ? "own (frames_behind 0)" : "previous (frames_behind 1)",
                  loop_paced ? "its own deadline" : "present()", percentile_ms(blocked, 50),
                  percentile_ms(blocked, 100), percentile_ms(call_to_flip, 50),
                  percentile_ms(call_to_flip, 100), percentile_ms(start_to_flip, 50),
                  percentile_ms(start_to_flip, 100), percentile_ms(interval, 50),
                  static_cast<unsigned long long>(missed), static_cast<double>(in_flight) / n,
                  wait == FlipWait::own ? 2 : 3);
    }
  }
  close(fd);
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  if (dlsym(RTLD_DEFAULT, "fake_drm_flip_log") == nullptr) {
    std::fprintf(stderr, "kms_present_bench: preload libsigncom_fake_drm.so (LD_PRELOAD)\n");
    return 2;
  }
  const int frames = argc > 1 ? std::atoi(argv[1]) : 240;
  const double period_ms = argc > 2 ? std::atof(argv[2]) : 16.667;
  const double draw_ms = argc > 3 ? std::atof(argv[3]) : 4.0;
  const bool frames_ok = frames >= 5 && frames <= static_cast<int>(FakeDrmFlipLog::kCapacity);
  if (!frames_ok || period_ms <= 0.0 || draw_ms < 0.0) {
    std::fprintf(stderr, "usage: kms_present_bench [FRAMES (5..%zu) [PERIOD_MS [DRAW_MS]]]\n",
                 FakeDrmFlipLog::kCapacity);
    return 2;
  }
  const auto period_ns = static_cast<std::int64_t>(period_ms * 1e6);
  const auto draw_ns = static_cast<std::int64_t>(draw_ms * 1e6);
  std::printf("%d frames, vblank period %.3f ms, drawing %.2f ms per frame (fake DRM device)\n\n", frames,
              period_ms, draw_ms);
  std::printf(
      "| present() waits for | loop paced by | blocked in present p50 / max ms | present call to its flip "
      "p50 / max ms | frame start to its flip p50 / max ms | flip interval p50 ms | missed vblanks | "
      "flips in flight at return | buffers locked |\n|---|---|---|---|---|---|---|---|---|\n");
  bool ok = true;
  for (bool paced : {false, true})
    for (FlipWait w : {FlipWait::own, FlipWait::previous}) {
      ok = run(w, paced, frames, period_ns, draw_ns) && ok;
    }
  return ok ? 0 : 1;
}
