#pragma once
// Face model training (sparse online GP from conditioned face markers to blendshape weights), the
// pack's face section, and the held-out evaluation of the sparse GP against its baselines
// (docs/face.md).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "signcom/core/error.h"
#include "signcom/corpus/corpus.h"
#include "signcom/face/face_model.h"
#include "signcom/facetrain/face_data.h"
#include "signcom/facetrain/gp.h"

namespace signcom::facetrain {

struct FaceTrainOptions {
  std::string training_take;    // empty: "face_training", else the first take with weights
  std::size_t max_basis = 200;  // M (default measured: docs/face.md, RMSE against M)
  std::size_t passes = 1;       // online passes over the training frames (shuffled order)
  double novelty_tolerance = 1e-6;
  // Held-out frames of the training take: 1-second blocks (100 frames at 100 Hz), every
  // `hold_out_every`-th block (0: none). The face section is trained without them too, so that
  // face-eval scores the packed model on frames it never saw.
  std::uint32_t hold_out_block = 100;
  std::uint32_t hold_out_every = 5;
  std::size_t max_train_frames = 4000;    // evenly subsampled beyond this (bounds the exact GP)
  std::size_t hyper_subsample = 400;      // frames for the marginal-likelihood grid search
  GpHyper hyper{0.0, 0.0, 0.0, 0.0};      // length_scale > 0: use these instead of the search
  face::ConditioningParams conditioning;  // swap_neighbours = 0 turns the swap fix off
  // Whether the hyperparameter search may add the linear kernel part (c > 0); false: SE only
  // (the default, measured on the first sample corpus: the linear part raised the held-out-take
  // RMSE from 0.103 to 0.117; docs/face.md).
  bool linear_kernel = false;
  std::uint64_t seed = 1;  // order of the online pass
};

struct TrainedFace {
  face::FaceModel model;
  GpHyper hyper;  // in normalised units (as model.kernel)
  std::size_t train_frames = 0;
  std::size_t removed_basis = 0;  // KL deletions during the online passes
  double seconds = 0.0;           // wall time of conditioning + hyperparameters + GP
};

// Trains on dataset.takes[dataset.training_take] (its held-out blocks excluded). Errors: bad_value
// when fewer than 10 training frames have weights.
Result<TrainedFace> train_face_model(const FaceDataset& dataset, const FaceTrainOptions& options);

// The pack's face section (docs/face.md), little-endian.
std::vector<std::byte> write_face_section(const face::FaceModel& model);

// What `pack` calls: an empty vector when no take has both markers and weights.
Result<std::vector<std::byte>> train_face_section(const corpus::Corpus& corpus,
                                                  const FaceTrainOptions& options);

struct MethodScore {
  std::string method;     // "sparse_gp", "exact_gp", "rbf", "linear", "packed" (the pack's own model)
  std::size_t basis = 0;  // basis vectors / centres / weights rows the method evaluates
  double rmse = 0.0;      // held-out frames of the training take, all blendshapes
  double max_err = 0.0;
  double take_rmse = 0.0;  // the held-out take(s): every other take with weights
  double take_max_err = 0.0;
  double train_seconds = 0.0;
};

struct FaceEvalReport {
  std::vector<MethodScore> methods;
  std::string training_take;
  std::vector<std::string> held_out_takes;
  std::size_t train_frames = 0, held_out_frames = 0, held_out_take_frames = 0;
  GpHyper hyper;
  std::uint64_t swaps_fixed = 0, markers_filled = 0;  // conditioning, over every take
  const MethodScore* find(std::string_view method) const;
};

// Trains every method on the same training frames with the same conditioning, normalisation and
// hyperparameters, and scores them on the held-out frames and takes (weights clamped to [0, 1]).
// The sparse GP is scored through signcom::face's evaluator (what the player runs). `packed`, when
// given, is scored too (as "packed").
Result<FaceEvalReport> evaluate_face_methods(const FaceDataset& dataset, const FaceTrainOptions& options,
                                             const face::FaceModel* packed = nullptr);
Result<FaceEvalReport> evaluate_face_methods(const corpus::Corpus& corpus, const FaceTrainOptions& options,
                                             const face::FaceModel* packed = nullptr);

// Predicted and true weights of one take under a model, frame by frame (for plots): rows x K each.
struct FaceTrace {
  std::vector<float> predicted, truth;
  std::uint32_t frames = 0;
};
FaceTrace trace_take(const face::FaceModel& model, const FaceTake& take, const FaceDataset& dataset);

}  // namespace signcom::facetrain
