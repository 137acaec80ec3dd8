// Streaming budgets (docs/streaming.md): a large synthetic pack played as random utterances at
// 60 Hz for N seconds of simulated time, with real threads and a fast simulated clock: underruns,
// decoded pool against its budget, resident memory (VmRSS / VmHWM); and a sample() microbenchmark.
//
// Environment:
//   SIGNCOM_BENCH_PACK_MB   pack size in MiB (default 256; the figure is 1024)
//   SIGNCOM_BENCH_SECONDS   simulated seconds of playback (default 60)
//   SIGNCOM_BENCH_SPEEDUP   simulated seconds per real second (default 20; 1 = real time)
// The pack is written once to $TMPDIR (or /tmp) as signcom_bench_stream_<MB>MB-v<format>.scpk by a child
// process (so that building it does not count in this process's resident memory) and reused by
// later runs; it is never committed. Delete it by hand when done.

#include <benchmark/benchmark.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "../unit/pack/pack_test_data.h"
#include "signcom/pack/pack_reader.h"
#include "signcom/packer/pack_writer.h"
#include "signcom/stream/streamer.h"

namespace {

namespace fs = std::filesystem;
using signcom::kAllPartsMask;
using signcom::pack::PackReader;
using signcom::stream::ReadMode;
using signcom::stream::Streamer;
using signcom::stream::StreamerConfig;

long env_long(const char* name, long fallback) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return fallback;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  return (end != nullptr && *end == '\0' && x > 0) ? x : fallback;
}

// VmRSS or VmHWM of this process in bytes, from /proc/self/status.
std::uint64_t proc_status_kb(const std::string& key) {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind(key + ":", 0) == 0)
      return std::strtoull(line.c_str() + key.size() + 1, nullptr, 10) * 1024;
  return 0;
}

// Resets VmHWM to the current VmRSS (Linux: "5" to clear_refs).
void reset_peak_rss() {
  std::ofstream f("/proc/self/clear_refs");
  f << "5";
}

constexpr std::size_t kJoints = 70;
constexpr std::size_t kMarkers = 43;

// The synthetic corpus: 8 distinct takes of 40 to 75 s, repeated under new names until the pack
// reaches the size asked for (the motions are shared, the fragments are all written).
signcom::packer::PackInput corpus_input(const signcom::Skeleton& skeleton,
                                        const std::vector<signcom::Motion>& motions,
                                        const std::vector<signcom::MarkerSet>& faces, std::size_t sequences) {
  signcom::packer::PackInput in;
  in.skeleton = skeleton;
  for (std::size_t s = 0; s < sequences; ++s) {
    std::string name = "take";
    name += std::to_string(s);
    in.sequences.push_back({std::move(name), &motions[s % motions.size()], &faces[s % faces.size()]});
  }
  return in;
}

int build_pack(const fs::path& out, std::uint64_t target_bytes) {
  const signcom::Skeleton skeleton = signcom::test::wide_skeleton(kJoints);
  std::vector<signcom::Motion> motions;
  std::vector<signcom::MarkerSet> faces;
  for (int k = 0; k < 8; ++k) {
    const auto frames = static_cast<std::uint32_t>(4000 + 500 * k);
    motions.push_back(signcom::test::synthetic_motion(skeleton, frames));
    faces.push_back(signcom::test::synthetic_markers(kMarkers, frames));
  }
  // Bytes of the 8 distinct takes, to size the repeat count.
  signcom::packer::PackStats st;
  auto probe = signcom::packer::build_pack_bytes(corpus_input(skeleton, motions, faces, 8), &st);
  if (!probe) return 1;
  const double per_seq = static_cast<double>(st.file_bytes - st.metadata_bytes) / 8.0;
  const auto n = static_cast<std::size_t>(std::max(1.0, static_cast<double>(target_bytes) / per_seq));
  std::fprintf(stderr, "bench_stream: writing %zu sequences (~%.0f MiB) to %s\n", n,
               per_seq * static_cast<double>(n) / 1048576.0, out.c_str());
  auto w = signcom::packer::write_pack(corpus_input(skeleton, motions, faces, n), out);
  if (!w) {
    std::fprintf(stderr, "%s\n", w.error().to_string().c_str());
    return 1;
  }
  return 0;
}

// The pack of SIGNCOM_BENCH_PACK_MB MiB, built once (in a child process) and opened once.
const PackReader& big_pack() {
  static std::unique_ptr<PackReader> pack = [] {
    const long mb = env_long("SIGNCOM_BENCH_PACK_MB", 256);
    const char* tmp = std::getenv("TMPDIR");
    const fs::path dir = tmp != nullptr && *tmp != '\0' ? fs::path(tmp) : fs::path("/tmp");
    const fs::path path = dir / ("signcom_bench_stream_" + std::to_string(mb) + "MB-v" +
                                 std::to_string(signcom::pack::format::kVersion) + ".scpk");
    auto r = PackReader::open(path);
    if (!r) {
      const auto t0 = std::chrono::steady_clock::now();
      const pid_t pid = ::fork();
      if (pid == 0) ::_exit(build_pack(path, static_cast<std::uint64_t>(mb) << 20));
      int status = 0;
      if (pid < 0 || ::waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        std::abort();
      std::fprintf(stderr, "bench_stream: pack written in %.1f s\n",
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      r = PackReader::open(path);
      if (!r) {
        std::fprintf(stderr, "%s\n", r.error().to_string().c_str());
        std::abort();
      }
    }
    return std::make_unique<PackReader>(std::move(*r));
  }();
  return *pack;
}

// One sign of a random utterance: a span of a random take.
struct Sign {
  std::uint32_t sequence = 0, first = 0, frames = 0;
};

Sign random_sign(const PackReader& r, std::mt19937_64& rng) {
  Sign s;
  s.sequence = static_cast<std::uint32_t>(rng() % r.sequences().size());
  s.frames = 40 + static_cast<std::uint32_t>(rng() % 111);  // 0.4 to 1.5 s
  const std::uint32_t n = r.sequences()[s.sequence].frame_count;
  s.first = static_cast<std::uint32_t>(rng() % (n - s.frames));
  return s;
}

// Random utterances at 60 Hz: every display frame prefetches the next 300 ms of the current sign
// (and the start of the next sign when the current one ends within that window), then samples all
// parts and the face markers. The playhead jumps to a new random sign when one ends (no transition).
void BM_StreamUtterances(benchmark::State& state) {
  const PackReader& r = big_pack();
  const auto mode = static_cast<ReadMode>(state.range(0));
  const double seconds = static_cast<double>(env_long("SIGNCOM_BENCH_SECONDS", 60));
  const double speedup = static_cast<double>(env_long("SIGNCOM_BENCH_SPEEDUP", 20));
  constexpr double kDisplayHz = 60.0;
  constexpr std::uint32_t kLookahead = 30;  // frames at 100 Hz: 300 ms
  for (auto _ : state) {
    reset_peak_rss();
    StreamerConfig config;
    config.read_mode = mode;
    auto created = Streamer::create(r, config);
    if (!created) std::abort();
    Streamer& s = **created;
    const std::size_t n = r.skeleton().joint_count();
    std::vector<glm::quat> rot(n);
    std::vector<glm::vec3> tr(n), markers(kMarkers);
    std::vector<std::uint8_t> valid(kMarkers);
    std::vector<double> sample_us;
    const auto frames = static_cast<std::size_t>(seconds * kDisplayHz);
    sample_us.reserve(frames);
    std::mt19937_64 rng(42);
    Sign cur = random_sign(r, rng), next = random_sign(r, rng);
    double pos = 0.0;  // frames into the current sign
    std::uint64_t failed = 0;
    // The utterance is known 100 ms (simulated) before its first sign plays.
    s.prefetch(cur.sequence, cur.first, cur.first + kLookahead, kAllPartsMask);
    const auto period = std::chrono::duration<double>(1.0 / (kDisplayHz * speedup));
    auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::nanoseconds>(period * 6);
    std::this_thread::sleep_until(deadline);
    for (std::size_t f = 0; f < frames; ++f) {
      s.begin_frame();
      const auto x = static_cast<std::uint32_t>(pos);
      s.prefetch(cur.sequence, cur.first + x, cur.first + std::min(cur.frames - 1, x + kLookahead),
                 kAllPartsMask);
      if (x + kLookahead >= cur.frames)
        s.prefetch(next.sequence, next.first, next.first + (x + kLookahead - cur.frames), kAllPartsMask);
      const auto t0 = std::chrono::steady_clock::now();
      const bool ok = s.sample(cur.sequence, cur.first + pos, kAllPartsMask, {rot, tr}) &&
                      s.sample_markers(cur.sequence, cur.first + pos, markers, valid);
      sample_us.push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      if (!ok) ++failed;
      benchmark::DoNotOptimize(rot.data());
      pos += 100.0 / kDisplayHz;
      if (pos >= cur.frames - 1) {
        pos = 0.0;
        cur = next;
        next = random_sign(r, rng);
      }
      deadline += std::chrono::duration_cast<std::chrono::nanoseconds>(period);
      std::this_thread::sleep_until(deadline);
    }
    const auto st = s.stats();
    std::sort(sample_us.begin(), sample_us.end());
    state.counters["frames"] = static_cast<double>(frames);
    state.counters["failed_frames"] = static_cast<double>(failed);
    state.counters["underruns"] = static_cast<double>(st.underruns);
    state.counters["underrun_events"] = static_cast<double>(st.underrun_events);
    state.counters["decoded"] = static_cast<double>(st.fragments_decoded);
    state.counters["evictions"] = static_cast<double>(st.evictions);
    state.counters["pool_full"] = static_cast<double>(st.pool_full);
    state.counters["dropped_req"] = static_cast<double>(st.requests_dropped);
    state.counters["read_MiB"] = static_cast<double>(st.bytes_read) / 1048576.0;
    state.counters["pool_MiB"] = static_cast<double>(st.pool_bytes) / 1048576.0;
    state.counters["budget_MiB"] = static_cast<double>(config.pool_budget_bytes) / 1048576.0;
    state.counters["pool_slots"] = static_cast<double>(st.pool_slots);
    state.counters["used_slots"] = static_cast<double>(st.pool_used_slots);
    state.counters["tables_MiB"] = static_cast<double>(st.table_bytes) / 1048576.0;
    state.counters["pack_MiB"] = static_cast<double>(r.bytes().size()) / 1048576.0;
    state.counters["VmRSS_MiB"] = static_cast<double>(proc_status_kb("VmRSS")) / 1048576.0;
    state.counters["VmHWM_MiB"] = static_cast<double>(proc_status_kb("VmHWM")) / 1048576.0;
    state.counters["sample_us_p50"] = sample_us[sample_us.size() / 2];
    state.counters["sample_us_p99"] = sample_us[sample_us.size() * 99 / 100];
    state.counters["sim_s"] = seconds;
    state.counters["speedup"] = speedup;
  }
}
BENCHMARK(BM_StreamUtterances)
    ->Arg(static_cast<int>(ReadMode::pread))
    ->Arg(static_cast<int>(ReadMode::mmap))
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// sample() of all parts (70 joints, root translation) at fractional frames from decoded slots: the
// frame thread's cost per layer. Arg 0: within one fragment; 1: straddling a fragment boundary.
void BM_Sample(benchmark::State& state) {
  static const auto bytes = [] {
    const signcom::Skeleton skeleton = signcom::test::wide_skeleton(kJoints);
    static const signcom::Motion m = signcom::test::synthetic_motion(skeleton, 512);
    static const signcom::MarkerSet face = signcom::test::synthetic_markers(kMarkers, 512);
    signcom::packer::PackInput in;
    in.skeleton = skeleton;
    in.sequences = {{"take", &m, &face}};
    auto b = signcom::packer::build_pack_bytes(in);
    if (!b) std::abort();
    return std::move(*b);
  }();
  auto r = PackReader::from_bytes(bytes);
  if (!r) std::abort();
  auto s = Streamer::create(*r);
  if (!s) std::abort();
  (*s)->prefetch(0, 0, 511, kAllPartsMask);
  (*s)->wait_idle();
  const std::size_t n = r->skeleton().joint_count();
  std::vector<glm::quat> rot(n);
  std::vector<glm::vec3> tr(n);
  const double base = state.range(0) == 0 ? 100.25 : 127.5;  // fragments of 64 frames
  double x = base;
  for (auto _ : state) {
    if (!(*s)->sample(0, x, kAllPartsMask, {rot, tr})) std::abort();
    benchmark::DoNotOptimize(rot.data());
    x = x == base ? base + 0.25 : base;  // stays in the same pair of frames
  }
  state.counters["joints"] = static_cast<double>(n);
}
BENCHMARK(BM_Sample)->Arg(0)->Arg(1);

// prefetch() of a gloss's frames (two fragments of every part) once they are decoded, as the
// timeline asks every display frame for each playing sign: the frame thread's cost per call.
void BM_PrefetchDecoded(benchmark::State& state) {
  static const auto bytes = [] {
    const signcom::Skeleton skeleton = signcom::test::wide_skeleton(kJoints);
    static const signcom::Motion m = signcom::test::synthetic_motion(skeleton, 512);
    static const signcom::MarkerSet face = signcom::test::synthetic_markers(kMarkers, 512);
    signcom::packer::PackInput in;
    in.skeleton = skeleton;
    in.sequences = {{"take", &m, &face}};
    auto b = signcom::packer::build_pack_bytes(in);
    if (!b) std::abort();
    return std::move(*b);
  }();
  auto r = PackReader::from_bytes(bytes);
  if (!r) std::abort();
  auto s = Streamer::create(*r);
  if (!s) std::abort();
  (*s)->prefetch(0, 100, 160, kAllPartsMask);
  (*s)->wait_idle();
  for (auto _ : state) (*s)->prefetch(0, 100, 160, kAllPartsMask);
  state.counters["queued"] = static_cast<double>((*s)->stats().requests);
}
BENCHMARK(BM_PrefetchDecoded);

}  // namespace
