// Rendering glue that does not depend on GL (built with or without the renderer): statistics and
// the --gltf-animation run.

#include <cstdio>
#include <fstream>
#include <ostream>
#include <sstream>

#include "signcom/app/player.h"
#include "signcom/app/render_sink.h"

namespace signcom::app {

void add_render_stats(LoopStats& stats, const RenderStats& render) {
  stats.rendered_frames = render.frames;
  stats.frame_ms_p50 = render.frame_ms_p50;
  stats.frame_ms_p99 = render.frame_ms_p99;
  stats.frame_ms_max = render.frame_ms_max;
  stats.render_cpu_us_p50 = render.cpu_us_p50;
  stats.render_cpu_us_p99 = render.cpu_us_p99;
  stats.present_interval_ms_p50 = render.present_interval_ms_p50;
  stats.present_interval_ms_p99 = render.present_interval_ms_p99;
}

std::string render_summary(const RenderStats& r) {
  char line[512];
  std::snprintf(line, sizeof line,
                "signcom-player: rendered %llu frames (%s), frame p50 %.2f ms, p99 %.2f ms, max %.2f ms; CPU "
                "outside GL "
                "p50 %.1f us, p99 %.1f us; present interval p50 %.2f ms",
                static_cast<unsigned long long>(r.frames), r.gl_renderer.c_str(), r.frame_ms_p50,
                r.frame_ms_p99, r.frame_ms_max, r.cpu_us_p50, r.cpu_us_p99, r.present_interval_ms_p50);
  return line;
}

int run_gltf_animation(const PlayerOptions& options, std::ostream& out, std::ostream& err) {
  if (options.display == "none") {
    err << "signcom-player: --gltf-animation: expected --display headless, x11 or kms (none draws nothing)\n";
    return 1;
  }
  auto sink = RenderSink::open(options, nullptr, std::span<const std::string>{}, 0, err);
  if (!sink) {
    err << "signcom-player: " << sink.error().to_string() << '\n';
    return 1;
  }
  RenderSink& s = **sink;
  const std::uint64_t frames = s.frame_count();
  for (std::uint64_t k = 0; k < frames; ++k) s.present_animation(k, static_cast<double>(k) / options.fps);
  if (auto f = s.finish(); !f) {
    err << "signcom-player: " << f.error().to_string() << '\n';
    return 1;
  }
  LoopStats st;
  st.frames = frames;
  add_render_stats(st, s.stats());
  out << render_summary(s.stats()) << '\n';
  if (!options.stats_json.empty()) {
    std::ofstream f(options.stats_json, std::ios::binary | std::ios::trunc);
    f << stats_to_json(st, options, static_cast<double>(frames - 1) / options.fps) << '\n';
    if (!f) {
      err << "signcom-player: " << options.stats_json << ": write failed\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace signcom::app
