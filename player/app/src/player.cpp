#include "signcom/app/player.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "probe_run.h"
#include "signcom/anim/script.h"
#include "signcom/app/render_sink.h"
#include "signcom/face/face_job.h"
#include "signcom/plan/plan_json.h"
#include "socket_session.h"
#include "watchdog.h"

namespace signcom::app {
namespace {

Result<std::string> read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return fail(ErrorCode::io, path, "cannot open the file for reading");
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

Result<void> write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) return fail(ErrorCode::io, path, "cannot open the file for writing");
  f << text << '\n';
  if (!f) return fail(ErrorCode::io, path, "write failed");
  return {};
}

}  // namespace

std::uint64_t resident_bytes_max() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("VmHWM:", 0) == 0) {
      std::istringstream s(line.substr(6));
      std::uint64_t kb = 0;
      s >> kb;
      return kb * 1024;
    }
  }
  return 0;
}

Result<Session> open_session(const PlayerOptions& options, std::ostream& log) {
  if (options.display != "none" && options.display != "headless" && options.display != "x11" &&
      options.display != "kms")
    return fail(ErrorCode::bad_value, "--display",
                "found '" + options.display + "', expected headless, x11, kms or none");
  if (options.display == "none" &&
      (!options.out_y4m.empty() || !options.strip.empty() || options.snapshot_at))
    return fail(ErrorCode::bad_value, "--display",
                "--out, --strip and --snapshot-at need --display headless, x11 or kms");
  Session s;
  auto pack = pack::PackReader::open(options.pack);
  if (!pack) return std::unexpected(pack.error());
  s.pack = std::make_unique<pack::PackReader>(std::move(*pack));
  for (const pack::FragmentDamage& d : s.pack->damaged_fragments())
    log << "signcom-player: warning: damaged fragment record: " << d.error.to_string()
        << " (that part holds its last pose there)\n";
  auto planner = plan::Planner::create(*s.pack);
  if (!planner) return std::unexpected(planner.error());
  s.planner = std::make_unique<plan::Planner>(std::move(*planner));
  s.planner->set_gaze(options.gaze);
  for (const std::string& w : s.planner->warnings()) log << "signcom-player: warning: " << w << '\n';

  if (options.socket && !options.say && !options.script) {
    // --socket alone: idle until the first utterance arrives (socket_session.h).
    auto tl = s.planner->build_timeline(plan::Plan{});
    if (!tl) return std::unexpected(tl.error());
    s.timeline = std::make_unique<anim::Timeline>(std::move(*tl));
  } else if (options.say) {
    auto u = plan::parse_utterance(*options.say, "--say");
    if (!u) return std::unexpected(u.error());
    plan::PlanOptions po;
    po.fingerspell = options.fingerspell;
    auto p = s.planner->plan(*u, po);
    if (!p) return std::unexpected(p.error());
    for (const std::string& w : p->fingerspelled) log << "signcom-player: fingerspelling '" << w << "'\n";
    auto tl = s.planner->build_timeline(*p);
    if (!tl) return std::unexpected(tl.error());
    s.timeline = std::make_unique<anim::Timeline>(std::move(*tl));
    s.duration = p->duration + 0.5;
    s.plan = std::move(*p);
  } else {
    auto text = read_text(*options.script);
    if (!text) return std::unexpected(text.error());
    anim::ScriptOptions so;
    so.name = *options.script;
    so.lookup = anim::index_lookup(s.planner->index(),
                                   s.pack->sequences().empty() ? 100.0 : s.pack->sequences()[0].rate);
    so.timeline = s.planner->timeline_options();
    auto tl = anim::parse_script(*text, s.pack->skeleton(), so);
    if (!tl) return std::unexpected(tl.error());
    s.timeline = std::make_unique<anim::Timeline>(std::move(*tl));
    s.duration = s.timeline->end_time() + 0.5;
  }
  if (options.duration) s.duration = *options.duration;
  if (options.socket && !options.duration) s.duration = kSocketSessionSeconds;

  stream::StreamerConfig sc;
  sc.pool_budget_bytes = options.stream_pool_mb << 20;
  auto damaged = s.damaged_events;
  sc.on_event = [damaged](const stream::StreamEvent& e) {
    // Damaged fragments are reported on the streaming thread (it may allocate); underruns come on
    // the frame thread and are only counted (stats).
    if (e.kind == stream::StreamEventKind::damaged) {
      damaged->fetch_add(1, std::memory_order_relaxed);
      std::fprintf(stderr, "signcom-player: damaged fragment: %s (holding the last pose)\n",
                   e.error ? e.error->to_string().c_str() : "unknown");
    }
  };
  auto streamer = stream::Streamer::create(*s.pack, std::move(sc));
  if (!streamer) return std::unexpected(streamer.error());
  s.streamer = std::move(*streamer);
  s.timeline->set_source(s.streamer.get());
  return s;
}

std::string stats_to_json(const LoopStats& st, const PlayerOptions& options, double duration) {
  nlohmann::json j = {{"frames", st.frames},
                      {"underruns", st.underruns},
                      {"stream_underruns", st.stream_underruns},
                      {"damaged", st.damaged},
                      {"late_frames", st.late_frames},
                      {"anim_us_p50", st.anim_us_p50},
                      {"anim_us_p99", st.anim_us_p99},
                      {"anim_us_max", st.anim_us_max},
                      {"face_us_p50", st.face_us_p50},
                      {"face_us_p99", st.face_us_p99},
                      {"resident_bytes_max", resident_bytes_max()},
                      {"fps", options.fps},
                      {"duration_s", duration},
                      {"realtime", options.realtime},
                      {"display", options.display}};
  if (options.display != "none") {
    j["rendered_frames"] = st.rendered_frames;
    j["frame_ms_p50"] = st.frame_ms_p50;
    j["frame_ms_p99"] = st.frame_ms_p99;
    j["frame_ms_max"] = st.frame_ms_max;
    j["render_cpu_us_p50"] = st.render_cpu_us_p50;
    j["render_cpu_us_p99"] = st.render_cpu_us_p99;
    j["present_interval_ms_p50"] = st.present_interval_ms_p50;
    j["present_interval_ms_p99"] = st.present_interval_ms_p99;
  }
  return j.dump(2);
}

int run_player(const PlayerOptions& options, std::ostream& out, std::ostream& err) {
  if (options.gltf_animation) return run_gltf_animation(options, out, err);
  auto session = open_session(options, err);
  if (!session) {
    err << "signcom-player: " << session.error().to_string() << '\n';
    return 1;
  }
  Session& s = *session;
  if (!options.plan_json.empty()) {
    const std::string text =
        s.plan ? plan::plan_to_json(*s.plan, *s.planner) : std::string("{\"script\": true, \"signs\": []}");
    if (auto w = write_text(options.plan_json, text); !w) {
      err << "signcom-player: " << w.error().to_string() << '\n';
      return 1;
    }
  }
  // The face model, a job of every frame (with --display none too): the pack's face section.
  std::optional<face::FaceJob> face_job;
  if (options.face) {
    auto f = face::FaceJob::from_pack(*s.pack);
    if (!f) {
      err << "signcom-player: " << f.error().to_string() << '\n';
      return 1;
    }
    face_job = std::move(*f);
  }
  NullSink null_sink;
  std::unique_ptr<RenderSink> render_sink;
  if (options.display != "none") {
    const auto frames = static_cast<std::uint64_t>(std::floor(std::max(0.0, s.duration) * options.fps)) + 1;
    const std::span<const std::string> face_names =
        face_job ? face_job->blendshape_names() : std::span<const std::string>();
    auto r = RenderSink::open(options, s.pack.get(), face_names, frames, err);
    if (!r) {
      err << "signcom-player: " << r.error().to_string() << '\n';
      return 1;
    }
    render_sink = std::move(*r);
  }
  FrameSink& sink = render_sink ? static_cast<FrameSink&>(*render_sink) : null_sink;
  FrameParts parts;
  if (face_job) parts.face = &*face_job;
  std::unique_ptr<ProbeRun> probe;  // --probe-log (probe_run.h)
  if (!options.probe_log.empty()) {
    auto p = ProbeRun::open(options, err);
    if (!p) {
      err << "signcom-player: " << p.error().to_string() << '\n';
      return 1;
    }
    probe = std::move(*p);
    parts.probe = probe.get();
  }
  std::unique_ptr<FrameWatchdog> watchdog;  // --watchdog-timeout: a stuck frame loop exits (watchdog.h)
  if (options.watchdog_s > 0) {
    auto w = FrameWatchdog::start(options.watchdog_s);
    if (!w) {
      err << "signcom-player: " << w.error().to_string() << '\n';
      return 1;
    }
    watchdog = std::move(*w);
    parts.watchdog = watchdog.get();
  }
  std::unique_ptr<SocketSession> socket;  // --socket: served from the frame loop until SIGTERM
  if (options.socket) {
    auto r = start_socket(options, s, err);
    if (!r) {
      err << "signcom-player: " << r.error().to_string() << '\n';
      return 1;
    }
    socket = std::move(*r);
    socket->attach(parts);
  }
  FrameLoopConfig fc;
  fc.fps = options.fps;
  fc.duration = s.duration;
  fc.realtime = options.realtime;
  FrameLoop loop(*s.timeline, sink, s.streamer.get(), fc, parts);
  LoopStats st = loop.run();
  watchdog.reset();  // finishing the outputs is not a frame
  if (probe) out << probe->summary() << '\n';
  if (render_sink) {
    if (auto f = render_sink->finish(); !f) {
      err << "signcom-player: " << f.error().to_string() << '\n';
      return 1;
    }
    add_render_stats(st, render_sink->stats());
    out << render_summary(render_sink->stats()) << '\n';
  }
  out << "signcom-player: " << st.frames << " frames, " << st.underruns << " underruns, anim p50 "
      << st.anim_us_p50 << " us, p99 " << st.anim_us_p99 << " us\n";
  if (!options.stats_json.empty()) {
    if (auto w = write_text(options.stats_json, stats_to_json(st, options, s.duration)); !w) {
      err << "signcom-player: " << w.error().to_string() << '\n';
      return 1;
    }
  }
  return 0;
}

}  // namespace signcom::app
