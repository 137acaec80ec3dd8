// `face-eval PACK [--manifest corpus.toml] [--json] [--trace OUT.csv] [--sweep M1,M2,...]`: the
// pack's face model, and with the manifest the held-out accuracy of the sparse GP, the exact GP,
// RBF interpolation and linear least squares trained on the corpus's face-training take, plus the
// packed model itself ("packed"). --trace writes the packed (else a freshly trained) model's
// predicted and true weights on the first held-out take; --sweep repeats the sparse GP at other M.

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "args.h"
#include "commands.h"
#include "report.h"
#include "signcom/corpus/corpus.h"
#include "signcom/face/face_model.h"
#include "signcom/facetrain/face_train.h"
#include "signcom/pack/pack_reader.h"

namespace signcom::tool {
namespace {

nlohmann::json score_json(const facetrain::MethodScore& m) {
  return {{"rmse", m.rmse},
          {"max_err", m.max_err},
          {"basis", m.basis},
          {"train_seconds", m.train_seconds},
          {"held_out_take", {{"rmse", m.take_rmse}, {"max_err", m.take_max_err}}}};
}

Result<std::vector<std::size_t>> parse_sweep(const std::string& text) {
  std::vector<std::size_t> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t v = 0;
    try {
      v = std::stoul(item);
    } catch (...) {
      v = 0;
    }
    if (v < 1 || v > 4000)
      return fail(ErrorCode::bad_value, "--sweep", "'" + item + "'; expected basis sizes 1-4000");
    out.push_back(v);
  }
  return out;
}

Result<void> write_trace(const std::string& path, const face::FaceModel& model,
                         const facetrain::FaceDataset& ds) {
  const std::size_t t = ds.takes.size() > 1 ? (ds.training_take == 0 ? 1 : 0) : ds.training_take;
  const facetrain::FaceTrace tr = facetrain::trace_take(model, ds.takes[t], ds);
  std::ofstream out(path);
  if (!out) return fail(ErrorCode::io, path, "cannot write the trace");
  const std::size_t k = model.blendshape_names.size();
  out << "# take " << ds.takes[t].name << "\nframe";
  for (const std::string& n : model.blendshape_names) out << ",pred_" << n << ",true_" << n;
  out << "\n";
  for (std::uint32_t f = 0; f < tr.frames; ++f) {
    out << f;
    for (std::size_t q = 0; q < k; ++q) out << "," << tr.predicted[f * k + q] << "," << tr.truth[f * k + q];
    out << "\n";
  }
  return {};
}

}  // namespace

int cmd_face_eval(const Argv& argv) {
  auto args = Args::parse(argv, {"json"}, {"manifest", "trace", "sweep"});
  if (!args) return print_error(args.error()), 2;
  const std::string usage = "PACK [--manifest corpus.toml] [--json] [--trace OUT.csv] [--sweep M1,M2,...]";
  if (args->positionals().size() != 1) return usage_error("face-eval", usage);
  auto reader = pack::PackReader::open(args->positionals()[0]);
  if (!reader) return print_error(reader.error()), 1;
  std::optional<face::FaceModel> packed;
  if (!reader->face_section().empty()) {
    auto m = face::parse_face_section(reader->face_section());
    if (!m) return print_error(m.error()), 1;
    packed = std::move(*m);
  }
  nlohmann::json j;
  if (packed)
    j["model"] = {{"markers", packed->marker_names.size()},
                  {"reference_marker", packed->marker_names[packed->reference_marker]},
                  {"blendshapes", packed->blendshape_names.size()},
                  {"basis", packed->basis_count},
                  {"length_scale", packed->kernel.length_scale},
                  {"signal_variance", packed->kernel.signal_variance},
                  {"noise_variance", packed->kernel.noise_variance},
                  {"bytes", reader->face_section().size()}};
  else
    j["model"] = nullptr;

  const auto manifest_path = args->value("manifest");
  if (!manifest_path) {
    if (args->has("json")) {
      std::cout << j.dump(2) << "\n";
    } else if (packed) {
      std::printf("face model: %zu markers (reference %s), %zu blendshapes, %u basis vectors, %zu bytes\n",
                  packed->marker_names.size(), packed->marker_names[packed->reference_marker].c_str(),
                  packed->blendshape_names.size(), packed->basis_count, reader->face_section().size());
      std::printf("(give --manifest corpus.toml to measure held-out accuracy)\n");
    } else {
      std::printf("the pack has no face model\n");
    }
    return 0;
  }
  auto manifest = corpus::load_manifest(*manifest_path);
  if (!manifest) return print_error(manifest.error()), 1;
  auto corpus = corpus::load_corpus(*manifest);
  if (!corpus) return print_error(corpus.error()), 1;
  auto ds = facetrain::load_face_dataset(*corpus);
  if (!ds) return print_error(ds.error()), 1;
  const facetrain::FaceTrainOptions options;
  auto rep = facetrain::evaluate_face_methods(*ds, options, packed ? &*packed : nullptr);
  if (!rep) return print_error(rep.error()), 1;
  for (const facetrain::MethodScore& m : rep->methods) j[m.method] = score_json(m);
  j["training_take"] = rep->training_take;
  j["held_out_takes"] = rep->held_out_takes;
  j["frames"] = {{"train", rep->train_frames},
                 {"held_out", rep->held_out_frames},
                 {"held_out_takes", rep->held_out_take_frames}};
  j["hyper"] = {{"length_scale", rep->hyper.length_scale},
                {"signal_variance", rep->hyper.signal_variance},
                {"noise_variance", rep->hyper.noise_variance}};
  j["conditioning"] = {{"swaps_fixed", rep->swaps_fixed}, {"markers_filled", rep->markers_filled}};
  if (const auto sweep = args->value("sweep")) {
    auto ms = parse_sweep(*sweep);
    if (!ms) return print_error(ms.error()), 2;
    nlohmann::json rows = nlohmann::json::array();
    for (std::size_t m : *ms) {
      facetrain::FaceTrainOptions o = options;
      o.max_basis = m;
      auto r = facetrain::evaluate_face_methods(*ds, o);
      if (!r) return print_error(r.error()), 1;
      const facetrain::MethodScore* s = r->find("sparse_gp");
      rows.push_back({{"max_basis", m},
                      {"basis", s->basis},
                      {"rmse", s->rmse},
                      {"take_rmse", s->take_rmse},
                      {"rbf_rmse", r->find("rbf")->rmse},
                      {"rbf_take_rmse", r->find("rbf")->take_rmse},
                      {"train_seconds", s->train_seconds}});
    }
    j["sweep"] = rows;
  }
  if (const auto trace = args->value("trace")) {
    face::FaceModel model;
    if (packed) {
      model = *packed;
    } else {
      auto t = facetrain::train_face_model(*ds, options);
      if (!t) return print_error(t.error()), 1;
      model = std::move(t->model);
    }
    if (auto r = write_trace(*trace, model, *ds); !r) return print_error(r.error()), 1;
  }
  if (args->has("json")) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf(
      "face model trained on '%s' (%zu frames), scored on %zu held-out frames and %zu frames of %zu other "
      "take%s\n",
      rep->training_take.c_str(), rep->train_frames, rep->held_out_frames, rep->held_out_take_frames,
      rep->held_out_takes.size(), rep->held_out_takes.size() == 1 ? "" : "s");
  std::printf("%-10s %6s %10s %10s %10s %10s\n", "method", "basis", "rmse", "max_err", "take_rmse",
              "take_max");
  for (const facetrain::MethodScore& m : rep->methods)
    std::printf("%-10s %6zu %10.4f %10.4f %10.4f %10.4f\n", m.method.c_str(), m.basis, m.rmse, m.max_err,
                m.take_rmse, m.take_max_err);
  return 0;
}

}  // namespace signcom::tool
