// Training and evaluation on face-rig data with marker noise, swaps and dropouts: the sparse GP
// against the exact GP, RBF interpolation and linear least squares on held-out frames and a
// held-out take; the face section written by training and read back by the player's parser.

#include <gtest/gtest.h>

#include <cstdio>

#include "signcom/corpus/manifest.h"
#include "signcom/face/face_model.h"
#include "signcom/facetrain/face_train.h"
#include "synthetic_face.h"
#include "tolerances.h"

namespace signcom::facetrain {
namespace {

// Twelve observable blendshapes, so that 1200 training frames cover their combinations and the
// marker noise (0.6 mm), not the coverage, limits the accuracy: the case where interpolating
// fixed bases overfits. (With all 52 shapes in 1500 frames every kernel method is limited by
// coverage alike; the sample corpus's numbers are in docs/face.md.)
test::SyntheticFaceOptions take_options(std::uint32_t seed, std::uint32_t frames) {
  test::SyntheticFaceOptions o;
  o.seed = seed;
  o.frames = frames;
  o.noise_mm = 0.6f;
  o.shapes = test::observable_shapes();
  return o;
}

FaceDataset noisy_dataset() {
  test::SyntheticFaceOptions held = take_options(22, 800);
  held.head_degrees = 10.0f;
  static const FaceDataset ds = test::synthetic_face_dataset(take_options(21, 1500), held);
  return ds;
}

FaceTrainOptions small_options() {
  FaceTrainOptions o;
  o.max_basis = 150;
  o.hyper_subsample = 300;
  return o;
}

void print(const FaceEvalReport& r) {
  for (const MethodScore& m : r.methods)
    std::printf(
        "%-10s basis %4zu  held-out frames rmse %.4f max %.4f  held-out take rmse %.4f max %.4f  (%.2f s)\n",
        m.method.c_str(), m.basis, m.rmse, m.max_err, m.take_rmse, m.take_max_err, m.train_seconds);
  std::printf("hyper l=%.3f s2=%.3f sn2=%.5f swaps fixed %llu filled %llu\n", r.hyper.length_scale,
              r.hyper.signal_variance, r.hyper.noise_variance, static_cast<unsigned long long>(r.swaps_fixed),
              static_cast<unsigned long long>(r.markers_filled));
}

TEST(FaceTrain, SparseGpIsWithinTenPercentOfTheExactGpAndBeatsRbf) {
  const auto rep = evaluate_face_methods(noisy_dataset(), small_options());
  ASSERT_TRUE(rep.has_value()) << rep.error().to_string();
  print(*rep);
  const MethodScore *sparse = rep->find("sparse_gp"), *exact = rep->find("exact_gp"), *rbf = rep->find("rbf"),
                    *lin = rep->find("linear");
  ASSERT_TRUE(sparse && exact && rbf && lin);
  EXPECT_LE(sparse->basis, 150u);
  EXPECT_LE(sparse->rmse, 1.10 * exact->rmse);
  EXPECT_LE(sparse->take_rmse, 1.10 * exact->take_rmse);
  EXPECT_LT(sparse->rmse, rbf->rmse);
  EXPECT_LT(sparse->take_rmse, rbf->take_rmse);
  // Linear least squares is not asserted against: on rig data with few expression keys it
  // generalises better than every kernel method (docs/face.md).
  EXPECT_GT(rep->swaps_fixed, 0u);
  EXPECT_GT(rep->markers_filled, 0u);
}

TEST(FaceTrain, SwapFixLowersTheWorstError) {
  FaceTrainOptions with = small_options(), without = small_options();
  without.conditioning.swap_neighbours = 0;
  const auto a = evaluate_face_methods(noisy_dataset(), with);
  const auto b = evaluate_face_methods(noisy_dataset(), without);
  ASSERT_TRUE(a && b);
  std::printf("swap fix on:  take rmse %.4f max %.4f\n", a->find("sparse_gp")->take_rmse,
              a->find("sparse_gp")->take_max_err);
  std::printf("swap fix off: take rmse %.4f max %.4f\n", b->find("sparse_gp")->take_rmse,
              b->find("sparse_gp")->take_max_err);
  EXPECT_LT(a->find("sparse_gp")->take_rmse, b->find("sparse_gp")->take_rmse);
  EXPECT_EQ(b->swaps_fixed, 0u);
}

TEST(FaceTrain, TrainedSectionParsesBackAndScoresLikeTheSparseGp) {
  const FaceDataset ds = noisy_dataset();
  const auto trained = train_face_model(ds, small_options());
  ASSERT_TRUE(trained.has_value()) << trained.error().to_string();
  EXPECT_LE(trained->model.basis_count, 150u);
  EXPECT_GT(trained->removed_basis, 0u);
  const std::vector<std::byte> blob = write_face_section(trained->model);
  const auto parsed = face::parse_face_section(blob);
  ASSERT_TRUE(parsed.has_value()) << parsed.error().to_string();
  EXPECT_EQ(parsed->marker_names, ds.marker_names);
  EXPECT_EQ(parsed->blendshape_names, ds.blendshape_names);
  EXPECT_EQ(parsed->basis, trained->model.basis);
  EXPECT_EQ(parsed->alpha, trained->model.alpha);
  const auto rep = evaluate_face_methods(ds, small_options(), &*parsed);
  ASSERT_TRUE(rep.has_value());
  // Same options and seed: the packed model is the evaluation's sparse GP.
  EXPECT_NEAR(rep->find("packed")->rmse, rep->find("sparse_gp")->rmse, 1e-9);
}

// The sample corpus (assets/corpus): trained on face_training, scored on its held-out blocks and on
// take01-03 (their weights CSVs are for scoring only).
TEST(FaceTrain, SampleCorpusSparseGpAgainstTheBaselines) {
  auto manifest = corpus::load_manifest(std::string(SIGNCOM_SOURCE_DIR) + "/assets/corpus/corpus.toml");
  if (!manifest) GTEST_SKIP() << "no sample corpus: " << manifest.error().to_string();
  auto c = corpus::load_corpus(*manifest);
  ASSERT_TRUE(c.has_value()) << c.error().to_string();
  const auto rep = evaluate_face_methods(*c, FaceTrainOptions{});
  ASSERT_TRUE(rep.has_value()) << rep.error().to_string();
  print(*rep);
  EXPECT_EQ(rep->training_take, "face_training");
  EXPECT_EQ(rep->held_out_takes.size(), 3u);
  const MethodScore *sparse = rep->find("sparse_gp"), *exact = rep->find("exact_gp"), *rbf = rep->find("rbf");
  EXPECT_LE(sparse->basis, 200u);
  EXPECT_LE(sparse->rmse, 1.10 * exact->rmse);
  EXPECT_LE(sparse->take_rmse, 1.10 * exact->take_rmse);
  EXPECT_LT(sparse->rmse, rbf->rmse);
  EXPECT_LT(sparse->take_rmse, rbf->take_rmse);
  // train_face_section: what `pack` stores.
  const auto blob = train_face_section(*c, FaceTrainOptions{});
  ASSERT_TRUE(blob.has_value());
  ASSERT_FALSE(blob->empty());
  EXPECT_TRUE(face::parse_face_section(*blob).has_value());
}

TEST(FaceTrain, TooFewFramesIsAnError) {
  FaceDataset ds = test::synthetic_face_dataset(take_options(3, 8), take_options(4, 0));
  const auto r = train_face_model(ds, small_options());
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::bad_value);
}

TEST(FaceTrain, WeightsCsvParsesAndLocatesErrors) {
  const auto t = parse_weights_csv("frame,time,jawOpen,eyeBlinkLeft\n0,0,0.5,0\n1,0.01,0.25,1\n", "w.csv");
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->names.size(), 2u);
  EXPECT_EQ(t->frames, (std::vector<std::uint32_t>{0, 1}));
  EXPECT_FLOAT_EQ(t->weights[2], 0.25f);
  const auto bad = parse_weights_csv("frame,time,jawOpen\n0,0,x\n", "w.csv");
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().code, ErrorCode::syntax);
  EXPECT_EQ(bad.error().where, "w.csv:2:5");
  const auto short_row = parse_weights_csv("frame,time,jawOpen\n0,0\n", "w.csv");
  ASSERT_FALSE(short_row.has_value());
  EXPECT_EQ(short_row.error().where, "w.csv:2:1");
  EXPECT_FALSE(parse_weights_csv("", "w.csv").has_value());
}

}  // namespace
}  // namespace signcom::facetrain
