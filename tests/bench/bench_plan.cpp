// Planning a 10-gloss utterance on the sample pack: parse, candidates, the dynamic
// programme over join costs, timing and non-manuals; and building its Timeline. The pack is
// $SIGNCOM_BENCH_PLAN_PACK (default /tmp/signcom_bench_plan.scpk), made beforehand with
// `signcom-dbtool pack assets/corpus/corpus.toml -o /tmp/signcom_bench_plan.scpk`.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "signcom/plan/planner.h"

namespace {

struct Fixture {
  std::unique_ptr<signcom::pack::PackReader> pack;
  std::unique_ptr<signcom::plan::Planner> planner;
};

Fixture* fixture() {
  static Fixture* f = [] {
    auto* fx = new Fixture;
    const char* env = std::getenv("SIGNCOM_BENCH_PLAN_PACK");
    const std::string path = env ? env : "/tmp/signcom_bench_plan.scpk";
    auto p = signcom::pack::PackReader::open(path);
    if (!p) return fx;
    fx->pack = std::make_unique<signcom::pack::PackReader>(std::move(*p));
    auto pl = signcom::plan::Planner::create(*fx->pack);
    if (pl) fx->planner = std::make_unique<signcom::plan::Planner>(std::move(*pl));
    return fx;
  }();
  return f;
}

constexpr const char* kTenGlosses = "MOI INVITER AMI BEAUCOUP . AMI VENIR MAISON BOIRE COCKTAIL ?";

void BM_Plan10Glosses(benchmark::State& state) {
  Fixture* f = fixture();
  if (!f->planner) {
    state.SkipWithError("no pack: set SIGNCOM_BENCH_PLAN_PACK (see the file comment)");
    return;
  }
  for (auto _ : state) {
    auto u = signcom::plan::parse_utterance(kTenGlosses);
    auto p = f->planner->plan(*u);
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_Plan10Glosses)->Unit(benchmark::kMicrosecond);

void BM_Plan10GlossesWithTimeline(benchmark::State& state) {
  Fixture* f = fixture();
  if (!f->planner) {
    state.SkipWithError("no pack: set SIGNCOM_BENCH_PLAN_PACK (see the file comment)");
    return;
  }
  for (auto _ : state) {
    auto u = signcom::plan::parse_utterance(kTenGlosses);
    auto p = f->planner->plan(*u);
    auto t = f->planner->build_timeline(*p);
    benchmark::DoNotOptimize(t);
  }
}
BENCHMARK(BM_Plan10GlossesWithTimeline)->Unit(benchmark::kMicrosecond);

}  // namespace
