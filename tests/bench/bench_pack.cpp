// Pack budgets (docs/pack-format.md, "Figures"): reading and decoding one 64-frame gloss, all parts,
// with pread into a pool buffer (version 2: one read per block; version 1: one per fragment) and a
// decode of the gloss's frames of each fragment (PackReader::decode_payload_frames), from
// the page cache and cold (POSIX_FADV_DONTNEED before each iteration); packing throughput; size and
// padding overhead against fragment_frames, for both format versions in the same run.
// The corpus is synthetic: ~70 joints over the seven leaf parts, 43 face markers, 8 sequences of
// 20 to 55 s at 100 Hz (tests/unit/pack/pack_test_data.h).

#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "../unit/pack/pack_test_data.h"
#include "signcom/pack/pack_reader.h"
#include "signcom/packer/pack_writer.h"

namespace {

namespace fs = std::filesystem;
using signcom::BodyPart;
using signcom::pack::FragmentView;
using signcom::pack::PackReader;

struct Corpus {
  signcom::Skeleton skeleton = signcom::test::wide_skeleton(70);
  std::vector<signcom::Motion> motions;
  std::vector<signcom::MarkerSet> faces;
  Corpus() {
    for (int s = 0; s < 8; ++s) {
      const auto frames = static_cast<std::uint32_t>(2000 + 500 * s + 37 * s * s);
      motions.push_back(signcom::test::synthetic_motion(skeleton, frames));
      faces.push_back(signcom::test::synthetic_markers(43, frames));
    }
  }
  signcom::packer::PackInput input(std::uint32_t fragment_frames, std::uint32_t version) const {
    signcom::packer::PackInput in;
    in.skeleton = skeleton;
    for (std::size_t s = 0; s < motions.size(); ++s) {
      std::string name = "take";
      name += std::to_string(s);
      in.sequences.push_back({std::move(name), &motions[s], &faces[s]});
    }
    in.fragment_frames = fragment_frames;
    in.format_version = version;
    return in;
  }
  std::uint64_t frames() const {
    std::uint64_t n = 0;
    for (const auto& m : motions) n += m.frame_count;
    return n;
  }
};

const Corpus& corpus() {
  static const Corpus c;
  return c;
}

fs::path bench_dir() {
  static const fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("signcom_bench_pack_" + std::to_string(::getpid()));
    fs::create_directories(p);
    std::atexit([] {
      fs::remove_all(fs::temp_directory_path() / ("signcom_bench_pack_" + std::to_string(::getpid())));
    });
    return p;
  }();
  return d;
}

// One written pack per (fragment_frames, version), opened once.
const PackReader& pack_for(std::uint32_t fragment_frames, std::uint32_t version) {
  static std::map<std::pair<std::uint32_t, std::uint32_t>, std::unique_ptr<PackReader>> packs;
  auto& slot = packs[{fragment_frames, version}];
  if (!slot) {
    const fs::path out =
        bench_dir() / ("ff" + std::to_string(fragment_frames) + "-v" + std::to_string(version) + ".scpk");
    auto st = signcom::packer::write_pack(corpus().input(fragment_frames, version), out);
    if (!st) {
      std::fprintf(stderr, "%s\n", st.error().to_string().c_str());
      std::abort();
    }
    auto r = PackReader::open(out);
    if (!r) std::abort();
    slot = std::make_unique<PackReader>(std::move(*r));
  }
  return *slot;
}

// The streaming thread's pool: one page-rounded read buffer and decoded outputs, sized at load.
struct Pool {
  std::vector<std::byte> read;
  std::vector<glm::quat> rotations;
  std::vector<glm::vec3> translations, markers;
  std::vector<std::uint8_t> valid;
  explicit Pool(const PackReader& r) {
    const auto m = r.max_fragment_shape();
    read.resize(signcom::pack::format::align_up(std::max(m.payload_bytes, m.block_bytes), 4096) + 4096);
    rotations.resize(m.rotations);
    translations.resize(m.translations);
    markers.resize(m.markers);
    valid.resize(m.markers);
  }
};

// Reads [begin, end) of the pack, in whole pages (the last one up to the end of the file), into the
// pool buffer; the offset of `begin` in it.
std::size_t read_pages(const PackReader& r, Pool& pool, std::uint64_t begin, std::uint64_t end) {
  const std::uint64_t at = begin / 4096 * 4096;
  const std::uint64_t to =
      std::min<std::uint64_t>(signcom::pack::format::align_up(end, 4096), r.bytes().size());
  const ssize_t n = ::pread(r.native_handle(), pool.read.data(), to - at, static_cast<off_t>(at));
  if (n < static_cast<ssize_t>(end - at)) std::abort();
  return static_cast<std::size_t>(begin - at);
}

// How a gloss decodes the fragments it touches: the frames it uses (as the player asks for them),
// or every frame of each fragment.
enum class Decode { gloss_frames, whole_fragments };

// Decodes fragment i, read to pool.read + at: frames [first, end) of the sequence where they fall in
// the fragment (`how` == gloss_frames), or all of it.
void decode_from(const PackReader& r, Pool& pool, std::uint32_t i, std::size_t at, std::uint32_t first,
                 std::uint32_t end, Decode how) {
  const auto& f = r.fragments()[i];
  FragmentView v = r.fragment_shape(i);
  signcom::pack::FrameRange range{0, v.frame_count};
  if (how == Decode::gloss_frames) {
    range.first = std::max(first, f.first_frame) - f.first_frame;
    range.count = std::min(end, f.first_frame + v.frame_count) - f.first_frame - range.first;
  }
  v.rotations = std::span(pool.rotations).first(std::size_t{range.count} * v.joint_count);
  v.translations = std::span(pool.translations).first(std::size_t{range.count} * v.translated_count);
  v.markers = std::span(pool.markers).first(std::size_t{range.count} * v.marker_count);
  v.marker_valid = std::span(pool.valid).first(std::size_t{range.count} * v.marker_count);
  if (!r.decode_payload_frames(i, std::span(pool.read).subspan(at, f.size), v, range)) std::abort();
  benchmark::DoNotOptimize(pool.rotations.data());
}

// Reads and decodes frames [first, first + 64) of sequence 3, every part, checksum and decode: in
// version 2 one pread per block the gloss touches, in version 1 one per fragment.
void read_decode_gloss(const PackReader& r, Pool& pool, std::uint32_t first,
                       Decode how = Decode::gloss_frames) {
  const std::uint32_t seq = 3;
  const std::uint32_t end = first + 64;
  const auto& q = r.sequences()[seq];
  for (std::uint32_t k = first / r.fragment_frames(); k <= (end - 1) / r.fragment_frames(); ++k) {
    if (const auto b = r.block_extent(seq, k)) {
      const std::size_t at = read_pages(r, pool, b->offset, b->offset + b->size);
      for (std::uint32_t pf : q.part_first)
        if (pf != signcom::pack::format::kNoFragment)
          decode_from(r, pool, pf + k,
                      at + static_cast<std::size_t>(r.fragments()[pf + k].offset - b->offset), first, end,
                      how);
      continue;
    }
    for (std::uint32_t pf : q.part_first) {
      if (pf == signcom::pack::format::kNoFragment) continue;
      const auto& f = r.fragments()[pf + k];
      decode_from(r, pool, pf + k, read_pages(r, pool, f.offset, f.offset + f.size), first, end, how);
    }
  }
}

// A gloss at frame 1000 (not fragment-aligned: it spans two fragments per part for 64-frame blocks).
constexpr std::uint32_t kGlossFirst = 1000;

void BM_GlossReadDecodeWarm(benchmark::State& state) {
  const PackReader& r =
      pack_for(static_cast<std::uint32_t>(state.range(0)), static_cast<std::uint32_t>(state.range(1)));
  Pool pool(r);
  read_decode_gloss(r, pool, kGlossFirst);  // warm the page cache
  for (auto _ : state) read_decode_gloss(r, pool, kGlossFirst);
}
BENCHMARK(BM_GlossReadDecodeWarm)
    ->ArgsProduct({{64, 128, 256}, {1, 2}})
    ->ArgNames({"ff", "v"})
    ->Unit(benchmark::kMicrosecond);

// The same reads, every fragment decoded whole: what decoding only the gloss's frames saves.
void BM_GlossReadDecodeWholeFragmentsWarm(benchmark::State& state) {
  const PackReader& r =
      pack_for(static_cast<std::uint32_t>(state.range(0)), static_cast<std::uint32_t>(state.range(1)));
  Pool pool(r);
  read_decode_gloss(r, pool, kGlossFirst, Decode::whole_fragments);
  for (auto _ : state) read_decode_gloss(r, pool, kGlossFirst, Decode::whole_fragments);
}
BENCHMARK(BM_GlossReadDecodeWholeFragmentsWarm)
    ->ArgsProduct({{64, 128, 256}, {2}})
    ->ArgNames({"ff", "v"})
    ->Unit(benchmark::kMicrosecond);

void BM_GlossReadDecodeCold(benchmark::State& state) {
  const PackReader& r =
      pack_for(static_cast<std::uint32_t>(state.range(0)), static_cast<std::uint32_t>(state.range(1)));
  Pool pool(r);
  for (auto _ : state) {
    state.PauseTiming();
    ::posix_fadvise(r.native_handle(), 0, 0, POSIX_FADV_DONTNEED);
    state.ResumeTiming();
    read_decode_gloss(r, pool, kGlossFirst);
  }
}
BENCHMARK(BM_GlossReadDecodeCold)
    ->ArgsProduct({{64, 128, 256}, {1, 2}})
    ->ArgNames({"ff", "v"})
    ->Unit(benchmark::kMicrosecond);

// Packing (encode + layout, in memory) with the size figures as counters.
void BM_PackThroughput(benchmark::State& state) {
  const auto ff = static_cast<std::uint32_t>(state.range(0));
  const auto input = corpus().input(ff, static_cast<std::uint32_t>(state.range(1)));
  signcom::packer::PackStats st;
  for (auto _ : state) {
    auto bytes = signcom::packer::build_pack_bytes(input, &st);
    if (!bytes) std::abort();
    benchmark::DoNotOptimize(bytes->data());
  }
  const auto frames = static_cast<double>(corpus().frames());
  state.counters["frames_per_s"] = benchmark::Counter(frames, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["file_MiB"] = static_cast<double>(st.file_bytes) / (1024.0 * 1024.0);
  state.counters["padding_pct"] =
      100.0 * static_cast<double>(st.padding_bytes) / static_cast<double>(st.file_bytes);
  state.counters["raw_to_packed"] = static_cast<double>(st.raw_bytes) / static_cast<double>(st.packed_bytes);
  state.counters["raw_to_file"] = static_cast<double>(st.raw_bytes) / static_cast<double>(st.file_bytes);
  state.counters["motion_ratio"] =
      static_cast<double>(st.raw_motion_bytes) / static_cast<double>(st.packed_bytes - st.packed_face_bytes);
  state.counters["fragments"] = static_cast<double>(st.fragments);
}
BENCHMARK(BM_PackThroughput)
    ->ArgsProduct({{32, 64, 128, 256, 512}, {1, 2}})
    ->ArgNames({"ff", "v"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
