// Semantic query budget (docs/architecture.md: <= 2 us): one-gloss find and a two-gloss AND query,
// on a realistic index (50 glosses x 6 instances) and a large one (5000 glosses x 6 instances).
// Also the one-off parse of the index blob, which copies into compact arrays.

#include <benchmark/benchmark.h>

#include <array>
#include <random>
#include <string>
#include <vector>

#include "signcom/index/gloss_index.h"

namespace {

using signcom::index::GlossIndex;
using signcom::index::GlossIndexBuilder;
using signcom::index::MotionId;

constexpr signcom::PartMask kRight =
    signcom::part_bit(signcom::BodyPart::RightUpper) | signcom::part_bit(signcom::BodyPart::RightFingers);
constexpr signcom::PartMask kLeft =
    signcom::part_bit(signcom::BodyPart::LeftUpper) | signcom::part_bit(signcom::BodyPart::LeftFingers);

std::string gloss_name(int g) {
  return "GLOSS_" + std::to_string(g * 7919 % 100000);
}

// `glosses` glosses with 6 instances each, spread over 40 takes of 6000 frames; the right-hand and
// left-hand tiers alternate, with a phonetic and a grammatical field on each instance.
GlossIndexBuilder make_builder(int glosses) {
  std::mt19937 gen(42);
  auto rng = [&gen] { return static_cast<std::uint32_t>(gen()); };
  GlossIndexBuilder b;
  for (int g = 0; g < glosses; ++g)
    for (int i = 0; i < 6; ++i) {
      const std::uint32_t seq = rng() % 40;
      const std::uint32_t in = rng() % 5900;
      const bool right = (g + i) % 2 == 0;
      b.add({gloss_name(g),
             seq,
             in,
             in + 30 + rng() % 60,
             right ? kRight : kLeft,
             right ? "RH-gloss" : "LH-gloss",
             {{"phonetic", "B"}, {"grammatical", "none"}}});
    }
  // One pair that surely co-occurs, so that the AND query finds a match.
  b.add({"PAIR_A", 3, 100, 160, kRight, "RH-gloss", {}});
  b.add({"PAIR_B", 3, 120, 200, kLeft, "LH-gloss", {}});
  return b;
}

const GlossIndex& index_of(int glosses) {
  static const GlossIndex small = make_builder(50).build().value();
  static const GlossIndex large = make_builder(5000).build().value();
  return glosses <= 50 ? small : large;
}

void BM_FindOneGloss(benchmark::State& state) {
  const GlossIndex& idx = index_of(static_cast<int>(state.range(0)));
  std::vector<std::string> names;
  for (int g = 0; g < 64; ++g) names.push_back(gloss_name(g * static_cast<int>(state.range(0)) / 64));
  std::size_t k = 0;
  for (auto _ : state) {
    auto r = idx.find(names[k++ & 63]);
    benchmark::DoNotOptimize(r.data());
    benchmark::DoNotOptimize(r.size());
  }
}
BENCHMARK(BM_FindOneGloss)->Arg(50)->Arg(5000);

void BM_AndTwoGlosses(benchmark::State& state) {
  const GlossIndex& idx = index_of(static_cast<int>(state.range(0)));
  const std::array<std::string_view, 2> q = {"PAIR_A", "PAIR_B"};
  std::array<MotionId, 32> out{};
  std::size_t n = 0;
  for (auto _ : state) {
    n = idx.query_all(q, {}, out);
    benchmark::DoNotOptimize(out.data());
  }
  if (n != 1) state.SkipWithError("expected one match");
}
BENCHMARK(BM_AndTwoGlosses)->Arg(50)->Arg(5000);

// Two ordinary glosses of the table (6 instances each, usually no co-occurrence): the cost of the
// full search when nothing matches.
void BM_AndTwoGlossesNoMatch(benchmark::State& state) {
  const GlossIndex& idx = index_of(static_cast<int>(state.range(0)));
  const std::string a = gloss_name(1), b = gloss_name(2);
  const std::array<std::string_view, 2> q = {a, b};
  std::array<MotionId, 32> out{};
  for (auto _ : state) {
    benchmark::DoNotOptimize(idx.query_all(q, {}, out));
  }
}
BENCHMARK(BM_AndTwoGlossesNoMatch)->Arg(50)->Arg(5000);

void BM_OrTwoGlossesRightHand(benchmark::State& state) {
  const GlossIndex& idx = index_of(static_cast<int>(state.range(0)));
  const std::string a = gloss_name(1), b = gloss_name(2);
  const std::array<std::string_view, 2> q = {a, b};
  std::array<MotionId, 32> out{};
  for (auto _ : state) {
    benchmark::DoNotOptimize(idx.query_any(q, {kRight, signcom::index::PartMatch::within}, out));
  }
}
BENCHMARK(BM_OrTwoGlossesRightHand)->Arg(50)->Arg(5000);

void BM_ParseIndex(benchmark::State& state) {
  const auto blob = make_builder(static_cast<int>(state.range(0))).serialise().value();
  for (auto _ : state) {
    auto idx = GlossIndex::parse(blob);
    benchmark::DoNotOptimize(idx->motion_count());
  }
  state.counters["blob_bytes"] = static_cast<double>(blob.size());
}
BENCHMARK(BM_ParseIndex)->Arg(50)->Arg(5000)->Unit(benchmark::kMicrosecond);

}  // namespace
