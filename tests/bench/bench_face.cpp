// Face GP evaluation budget (docs/architecture.md: <= 5 us at M = 200, d = 123, K = 50): the
// vectorised kernel against the plain scalar loop in the same run, the whole per-frame evaluator
// (conditioning of 43 markers included), and training on the sample corpus.
// Run: build/<dir>/tests/bench/bench_face (Release), medians of 9 repetitions.

#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "signcom/corpus/corpus.h"
#include "signcom/face/face_evaluator.h"
#include "signcom/face/gp_kernel.h"
#include "signcom/facetrain/face_train.h"

namespace {

using namespace signcom;

struct RandomBasis {
  std::size_t m, d, k;
  std::vector<float> basis, alpha, x;
  face::KernelParams kernel;
};

RandomBasis random_basis(std::size_t m, std::size_t d, std::size_t k) {
  std::mt19937 rng(7);
  std::normal_distribution<float> g(0.0f, 1.0f);
  RandomBasis r{m, d, k, {}, {}, {}, {std::sqrt(static_cast<float>(d)), 1.0f, 0.01f}};
  for (std::size_t i = 0; i < m * d; ++i) r.basis.push_back(g(rng));
  for (std::size_t i = 0; i < m * k; ++i) r.alpha.push_back(g(rng));
  for (std::size_t i = 0; i < d; ++i) r.x.push_back(g(rng));
  return r;
}

void BM_FaceKernelVectorised(benchmark::State& state) {
  const RandomBasis r = random_basis(200, 123, 50);
  const face::GpBasis gp(r.basis, r.alpha, r.m, r.d, r.k, r.kernel);
  std::vector<float> scratch(gp.scratch_size()), out(r.k);
  for (auto _ : state) {
    gp.predict(r.x, scratch, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FaceKernelVectorised)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);

void BM_FaceKernelScalarLoop(benchmark::State& state) {
  const RandomBasis r = random_basis(200, 123, 50);
  std::vector<float> out(r.k);
  for (auto _ : state) {
    face::gp_predict_scalar(r.basis, r.alpha, r.m, r.d, r.k, r.kernel, r.x, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_FaceKernelScalarLoop)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);

// The sample corpus's dataset, loaded once (empty when the corpus is missing).
const facetrain::FaceDataset* sample_dataset() {
  static const std::optional<facetrain::FaceDataset> ds = []() -> std::optional<facetrain::FaceDataset> {
    auto man = corpus::load_manifest(std::string(SIGNCOM_SOURCE_DIR) + "/assets/corpus/corpus.toml");
    if (!man) return std::nullopt;
    auto c = corpus::load_corpus(*man);
    if (!c) return std::nullopt;
    auto d = facetrain::load_face_dataset(*c);
    if (!d) return std::nullopt;
    return std::move(*d);
  }();
  return ds ? &*ds : nullptr;
}

// One frame through the player's evaluator with a model trained on the sample corpus at M = 200:
// 43 markers (d = 126), 52 blendshapes, conditioning (rigid fit, swap check) included.
void BM_FaceEvaluatorFrame(benchmark::State& state) {
  const facetrain::FaceDataset* ds = sample_dataset();
  if (!ds) return state.SkipWithError("no sample corpus");
  facetrain::FaceTrainOptions o;
  o.max_basis = 200;
  auto trained = facetrain::train_face_model(*ds, o);
  if (!trained) return state.SkipWithError("training failed");
  auto ev = face::FaceEvaluator::create(trained->model, trained->model.blendshape_names);
  const facetrain::FaceTake& take = ds->takes[1 % ds->takes.size()];
  const std::size_t n = ds->marker_names.size();
  std::vector<float> morph(trained->model.blendshape_names.size());
  std::uint32_t f = 0;
  for (auto _ : state) {
    ev->evaluate({take.markers.data() + std::size_t{f} * n, n}, {take.valid.data() + std::size_t{f} * n, n},
                 morph);
    benchmark::DoNotOptimize(morph.data());
    f = (f + 1) % take.frames;
  }
  state.counters["basis"] = static_cast<double>(trained->model.basis_count);
}
BENCHMARK(BM_FaceEvaluatorFrame)->Unit(benchmark::kMicrosecond)->Repetitions(9)->ReportAggregatesOnly(true);

// Training on the sample corpus's face-training take (conditioning, hyperparameter search, online
// GP at the default M).
void BM_FaceTrainSampleCorpus(benchmark::State& state) {
  const facetrain::FaceDataset* ds = sample_dataset();
  if (!ds) return state.SkipWithError("no sample corpus");
  for (auto _ : state) {
    auto trained = facetrain::train_face_model(*ds, facetrain::FaceTrainOptions{});
    benchmark::DoNotOptimize(trained);
  }
}
BENCHMARK(BM_FaceTrainSampleCorpus)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(3);

}  // namespace
