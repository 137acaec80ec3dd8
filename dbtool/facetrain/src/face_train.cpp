// Face model training and evaluation (face_train.h): conditioning, normalisation,
// hyperparameters, the sparse online GP, and the baselines scored on the same held-out frames.

#include "signcom/facetrain/face_train.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "signcom/face/face_evaluator.h"
#include "signcom/face/marker_conditioner.h"

namespace signcom::facetrain {
namespace {

using Clock = std::chrono::steady_clock;

inline double dbl(float v) {
  return static_cast<double>(v);
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool held_out(std::uint32_t frame, const FaceTrainOptions& o) {
  return o.hold_out_every > 0 && o.hold_out_block > 0 &&
         (frame / o.hold_out_block) % o.hold_out_every == o.hold_out_every - 1;
}

// Conditioned (not normalised) features of every frame of a take.
std::vector<float> condition_take(face::MarkerConditioner& c, const FaceTake& take, std::size_t n,
                                  std::uint64_t* swaps, std::uint64_t* filled) {
  c.reset();
  const std::size_t d = c.feature_dim();
  std::vector<float> out(std::size_t{take.frames} * d);
  for (std::uint32_t f = 0; f < take.frames; ++f) {
    const face::ConditionStatus st =
        c.condition({take.markers.data() + std::size_t{f} * n, n},
                    {take.valid.data() + std::size_t{f} * n, n}, {out.data() + std::size_t{f} * d, d});
    if (swaps) *swaps += st.swaps_fixed;
    if (filled) *filled += st.filled;
  }
  return out;
}

// Everything the methods share: the model's conditioning and normalisation, and the training rows.
struct Prepared {
  face::FaceModel model;                                 // without basis and alpha
  std::vector<std::vector<float>> features;              // per take, frames x d (conditioned)
  std::vector<std::uint32_t> train_frames, held_frames;  // frames of the training take
  DenseMatrix x, y;                                      // training rows, normalised
  std::uint64_t swaps = 0, filled = 0;
};

Result<Prepared> prepare(const FaceDataset& ds, const FaceTrainOptions& opt) {
  const std::size_t n = ds.marker_names.size(), k = ds.blendshape_names.size();
  if (n < 4 || ds.reference_marker >= n || k == 0 || ds.training_take >= ds.takes.size())
    return fail(ErrorCode::bad_value, "face training",
                "need at least 4 markers, a reference marker, blendshapes and a training take");
  const FaceTake& tt = ds.takes[ds.training_take];
  const std::uint32_t ref = ds.reference_marker;
  Prepared p;
  face::FaceModel& m = p.model;
  m.marker_names = ds.marker_names;
  m.reference_marker = ref;
  m.blendshape_names = ds.blendshape_names;
  m.conditioning = opt.conditioning;

  // Template, first guess: per-coordinate median of each marker relative to the reference.
  std::vector<float> tmpl(3 * n, 0.0f), vals;
  for (std::size_t mk = 0; mk < n; ++mk) {
    if (mk == ref) continue;
    for (int c = 0; c < 3; ++c) {
      vals.clear();
      for (std::uint32_t f = 0; f < tt.frames; ++f) {
        const std::size_t i = std::size_t{f} * n;
        if (tt.valid[i + mk] && tt.valid[i + ref])
          vals.push_back(tt.markers[i + mk][c] - tt.markers[i + ref][c]);
      }
      if (vals.empty())
        return fail(
            ErrorCode::bad_value, "face training",
            "marker '" + ds.marker_names[mk] + "' is never seen with the reference in the training take");
      std::nth_element(vals.begin(), vals.begin() + static_cast<std::ptrdiff_t>(vals.size() / 2), vals.end());
      tmpl[3 * mk + static_cast<std::size_t>(c)] = vals[vals.size() / 2];
    }
  }
  // Refined twice: the mean of the conditioned (aligned, swap-fixed) valid markers; after the first
  // pass the rigid-fit weights follow from each marker's spread: w = v0 / (v + v0) with v the
  // marker's mean squared distance to its template place and v0 a tenth of the median v.
  std::vector<float> weights(n, 1.0f);
  for (int pass = 0; pass < 2; ++pass) {
    face::MarkerConditioner c0(tmpl, weights, ref, opt.conditioning);
    const std::vector<float> f0 = condition_take(c0, tt, n, nullptr, nullptr);
    const std::size_t d = c0.feature_dim();
    std::vector<double> sum(3 * n, 0.0), sq(n, 0.0);
    std::vector<std::size_t> cnt(n, 0);
    for (std::uint32_t f = 0; f < tt.frames; ++f)
      for (std::size_t mk = 0, j = 0; mk < n; ++mk) {
        if (mk == ref) continue;
        if (tt.valid[std::size_t{f} * n + mk]) {
          for (std::size_t c = 0; c < 3; ++c) {
            const double v = dbl(f0[std::size_t{f} * d + j + c]);
            sum[3 * mk + c] += v;
            sq[mk] += (v - dbl(tmpl[3 * mk + c])) * (v - dbl(tmpl[3 * mk + c]));
          }
          ++cnt[mk];
        }
        j += 3;
      }
    std::vector<double> spread;
    for (std::size_t mk = 0; mk < n; ++mk)
      if (mk != ref && cnt[mk] > 0) {
        for (std::size_t c = 0; c < 3; ++c)
          tmpl[3 * mk + c] = static_cast<float>(sum[3 * mk + c] / static_cast<double>(cnt[mk]));
        sq[mk] /= static_cast<double>(cnt[mk]);
        spread.push_back(sq[mk]);
      }
    if (pass == 0 && !spread.empty()) {
      std::nth_element(spread.begin(), spread.begin() + static_cast<std::ptrdiff_t>(spread.size() / 2),
                       spread.end());
      const double v0 = std::max(0.1 * spread[spread.size() / 2], 1e-12);
      for (std::size_t mk = 0; mk < n; ++mk)
        weights[mk] = mk == ref ? 1.0f : static_cast<float>(v0 / (sq[mk] + v0));
      const float top = *std::max_element(weights.begin(), weights.end());
      for (float& w : weights) w /= top;
    }
  }
  m.fit_weights = weights;
  m.marker_template = tmpl;

  face::MarkerConditioner cond(m.marker_template, m.fit_weights, ref, opt.conditioning);
  const std::size_t d = cond.feature_dim();
  for (const FaceTake& t : ds.takes) p.features.push_back(condition_take(cond, t, n, &p.swaps, &p.filled));

  for (std::uint32_t f = 0; f < tt.frames; ++f)
    (held_out(f, opt) ? p.held_frames : p.train_frames).push_back(f);
  if (p.train_frames.size() > opt.max_train_frames && opt.max_train_frames > 0) {
    std::vector<std::uint32_t> sub;
    for (std::size_t i = 0; i < opt.max_train_frames; ++i)
      sub.push_back(p.train_frames[i * p.train_frames.size() / opt.max_train_frames]);
    p.train_frames = std::move(sub);
  }
  if (p.train_frames.size() < 10)
    return fail(ErrorCode::bad_value, "face training",
                "take '" + tt.name + "' has " + std::to_string(p.train_frames.size()) +
                    " training frames; expected at least 10");

  // Normalisation: inputs centred with one scale for all coordinates (so near-static markers are
  // not amplified), outputs centred and scaled per blendshape.
  const std::vector<float>& tf = p.features[ds.training_take];
  const auto nt = static_cast<double>(p.train_frames.size());
  std::vector<double> mean(d, 0.0), var(d, 0.0), omean(k, 0.0), ovar(k, 0.0);
  for (std::uint32_t f : p.train_frames) {
    for (std::size_t j = 0; j < d; ++j) mean[j] += dbl(tf[f * d + j]);
    for (std::size_t b = 0; b < k; ++b) omean[b] += dbl(tt.weights[f * k + b]);
  }
  for (double& v : mean) v /= nt;
  for (double& v : omean) v /= nt;
  double total_var = 0.0;
  for (std::uint32_t f : p.train_frames) {
    for (std::size_t j = 0; j < d; ++j)
      total_var += (dbl(tf[f * d + j]) - mean[j]) * (dbl(tf[f * d + j]) - mean[j]);
    for (std::size_t b = 0; b < k; ++b)
      ovar[b] += (dbl(tt.weights[f * k + b]) - omean[b]) * (dbl(tt.weights[f * k + b]) - omean[b]);
  }
  const double in_scale = std::max(std::sqrt(total_var / (nt * static_cast<double>(d))), 1e-6);
  m.input_mean.resize(d);
  m.input_scale.assign(d, static_cast<float>(in_scale));
  for (std::size_t j = 0; j < d; ++j) m.input_mean[j] = static_cast<float>(mean[j]);
  m.output_mean.resize(k);
  m.output_scale.resize(k);
  for (std::size_t b = 0; b < k; ++b) {
    const double sd = std::sqrt(ovar[b] / nt);
    m.output_mean[b] = static_cast<float>(omean[b]);
    m.output_scale[b] = sd > 1e-4 ? static_cast<float>(sd) : 1.0f;
  }
  p.x = DenseMatrix(p.train_frames.size(), d);
  p.y = DenseMatrix(p.train_frames.size(), k);
  for (std::size_t r = 0; r < p.train_frames.size(); ++r) {
    const std::uint32_t f = p.train_frames[r];
    for (std::size_t j = 0; j < d; ++j)
      p.x(r, j) = dbl(tf[f * d + j] - m.input_mean[j]) / dbl(m.input_scale[j]);
    for (std::size_t b = 0; b < k; ++b)
      p.y(r, b) = dbl(tt.weights[f * k + b] - m.output_mean[b]) / dbl(m.output_scale[b]);
  }
  return p;
}

GpHyper choose_hyper(const Prepared& p, const FaceTrainOptions& opt) {
  if (opt.hyper.length_scale > 0.0) return opt.hyper;
  const std::size_t rows = std::min(opt.hyper_subsample, p.x.rows);
  DenseMatrix xs(rows, p.x.cols), ys(rows, p.y.cols);
  for (std::size_t i = 0; i < rows; ++i) {
    const std::size_t r = i * p.x.rows / rows;
    std::copy_n(p.x.row(r).begin(), p.x.cols, xs.row(i).begin());
    std::copy_n(p.y.row(r).begin(), p.y.cols, ys.row(i).begin());
  }
  return select_hyperparameters(xs, ys, opt.linear_kernel);
}

SparseGp fit_sparse(const Prepared& p, const GpHyper& h, const FaceTrainOptions& opt) {
  SparseGp gp(p.x.cols, p.y.cols, h, {opt.max_basis, opt.novelty_tolerance});
  std::vector<std::size_t> order(p.x.rows);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::uint64_t s = opt.seed * 0x9E3779B97F4A7C15ull + 1;
  for (std::size_t pass = 0; pass < std::max<std::size_t>(opt.passes, 1); ++pass) {
    for (std::size_t i = order.size(); i > 1; --i) {  // Fisher-Yates with xorshift64
      s ^= s << 13;
      s ^= s >> 7;
      s ^= s << 17;
      std::swap(order[i - 1], order[s % i]);
    }
    for (std::size_t r : order) gp.add(p.x.row(r), p.y.row(r));
  }
  return gp;
}

void put_model(face::FaceModel& m, const SparseGp& gp, const GpHyper& h) {
  const DenseMatrix b = gp.basis(), a = gp.alpha();
  m.basis_count = static_cast<std::uint32_t>(b.rows);
  m.basis.assign(b.v.begin(), b.v.end());
  m.alpha.assign(a.v.begin(), a.v.end());
  m.kernel = {static_cast<float>(h.length_scale), static_cast<float>(h.signal_variance),
              static_cast<float>(h.noise_variance)};
  // The linear kernel part collapses to one matrix: sum_i c (x . b_i) alpha_i = [x, 1] W with
  // W = c B^T alpha (and a zero bias row).
  m.linear.clear();
  if (h.linear_variance > 0.0) {
    const std::size_t d = b.cols, k = a.cols;
    m.linear.assign((d + 1) * k, 0.0f);
    for (std::size_t j = 0; j < d; ++j)
      for (std::size_t q = 0; q < k; ++q) {
        double s = 0.0;
        for (std::size_t i = 0; i < b.rows; ++i) s += b(i, j) * a(i, q);
        m.linear[j * k + q] = static_cast<float>(h.linear_variance * s);
      }
  }
}

// Error accumulator over frames x blendshapes.
struct Score {
  double sum2 = 0.0, max = 0.0;
  std::size_t count = 0;
  void add(double predicted, double truth) {
    const double e = std::clamp(predicted, 0.0, 1.0) - truth;
    sum2 += e * e;
    max = std::max(max, std::abs(e));
    ++count;
  }
  double rmse() const { return count ? std::sqrt(sum2 / static_cast<double>(count)) : 0.0; }
};

}  // namespace

const MethodScore* FaceEvalReport::find(std::string_view method) const {
  for (const MethodScore& m : methods)
    if (m.method == method) return &m;
  return nullptr;
}

Result<TrainedFace> train_face_model(const FaceDataset& ds, const FaceTrainOptions& opt) {
  const auto t0 = Clock::now();
  auto p = prepare(ds, opt);
  if (!p) return std::unexpected(p.error());
  TrainedFace out;
  out.hyper = choose_hyper(*p, opt);
  const SparseGp gp = fit_sparse(*p, out.hyper, opt);
  out.model = std::move(p->model);
  put_model(out.model, gp, out.hyper);
  out.train_frames = p->train_frames.size();
  out.removed_basis = gp.removed_count();
  out.seconds = seconds_since(t0);
  if (auto r = face::validate_face_model(out.model); !r) return std::unexpected(r.error());
  return out;
}

Result<std::vector<std::byte>> train_face_section(const corpus::Corpus& corpus,
                                                  const FaceTrainOptions& options) {
  if (!has_face_training_data(corpus)) return std::vector<std::byte>{};
  auto ds = load_face_dataset(corpus, options.training_take);
  if (!ds) return std::unexpected(ds.error());
  auto trained = train_face_model(*ds, options);
  if (!trained) return std::unexpected(trained.error());
  return write_face_section(trained->model);
}

Result<FaceEvalReport> evaluate_face_methods(const FaceDataset& ds, const FaceTrainOptions& opt,
                                             const face::FaceModel* packed) {
  const auto t0 = Clock::now();
  auto pr = prepare(ds, opt);
  if (!pr) return std::unexpected(pr.error());
  Prepared& p = *pr;
  const GpHyper h = choose_hyper(p, opt);
  const double prep_seconds = seconds_since(t0);
  const std::size_t d = p.x.cols, k = p.y.cols, n = ds.marker_names.size();
  const face::FaceModel& m = p.model;

  FaceEvalReport rep;
  rep.training_take = ds.takes[ds.training_take].name;
  rep.train_frames = p.train_frames.size();
  rep.held_out_frames = p.held_frames.size();
  rep.hyper = h;
  rep.swaps_fixed = p.swaps;
  rep.markers_filled = p.filled;
  // Evaluation rows: held-out frames of the training take, then every frame of the other takes.
  struct Row {
    std::size_t take;
    std::uint32_t frame;
  };
  std::vector<Row> rows;
  for (std::uint32_t f : p.held_frames) rows.push_back({ds.training_take, f});
  const std::size_t held_rows = rows.size();
  for (std::size_t t = 0; t < ds.takes.size(); ++t) {
    if (t == ds.training_take) continue;
    rep.held_out_takes.push_back(ds.takes[t].name);
    for (std::uint32_t f = 0; f < ds.takes[t].frames; ++f) rows.push_back({t, f});
  }
  rep.held_out_take_frames = rows.size() - held_rows;
  DenseMatrix xe(rows.size(), d);
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t j = 0; j < d; ++j)
      xe(r, j) =
          dbl(p.features[rows[r].take][rows[r].frame * d + j] - m.input_mean[j]) / dbl(m.input_scale[j]);
  auto truth = [&](std::size_t r, std::size_t b) {
    return static_cast<double>(ds.takes[rows[r].take].weights[std::size_t{rows[r].frame} * k + b]);
  };
  auto score_normalised = [&](MethodScore& s, const DenseMatrix& pred) {
    Score a, b;
    for (std::size_t r = 0; r < rows.size(); ++r)
      for (std::size_t q = 0; q < k; ++q)
        (r < held_rows ? a : b).add(dbl(m.output_mean[q]) + dbl(m.output_scale[q]) * pred(r, q), truth(r, q));
    s.rmse = a.rmse();
    s.max_err = a.max;
    s.take_rmse = b.rmse();
    s.take_max_err = b.max;
  };
  // A face model scored through the player's evaluator on the raw markers, take by take.
  auto score_model = [&](MethodScore& s, const face::FaceModel& fm) -> Result<void> {
    auto ev = face::FaceEvaluator::create(fm, fm.blendshape_names);
    if (!ev) return std::unexpected(ev.error());
    const std::vector<std::int32_t> mm = ev->marker_map(ds.marker_names);
    const std::vector<std::int32_t> bm = [&] {
      std::vector<std::int32_t> v;
      for (const std::string& b : ds.blendshape_names) {
        const auto it = std::find(fm.blendshape_names.begin(), fm.blendshape_names.end(), b);
        v.push_back(it == fm.blendshape_names.end()
                        ? -1
                        : static_cast<std::int32_t>(it - fm.blendshape_names.begin()));
      }
      return v;
    }();
    std::vector<glm::vec3> mk(fm.marker_names.size());
    std::vector<std::uint8_t> valid(fm.marker_names.size());
    std::vector<float> w(fm.blendshape_names.size());
    Score a, b;
    for (std::size_t t = 0; t < ds.takes.size(); ++t) {
      const FaceTake& take = ds.takes[t];
      ev->reset();
      for (std::uint32_t f = 0; f < take.frames; ++f) {
        for (std::size_t i = 0; i < mk.size(); ++i) {
          const std::int32_t src = mm[i];
          valid[i] = src >= 0 && take.valid[std::size_t{f} * n + static_cast<std::size_t>(src)];
          mk[i] =
              src >= 0 ? take.markers[std::size_t{f} * n + static_cast<std::size_t>(src)] : glm::vec3(0.0f);
        }
        ev->evaluate_blendshapes(mk, valid, w);
        const bool in_train_take = t == ds.training_take;
        if (in_train_take && !held_out(f, opt)) continue;
        for (std::size_t q = 0; q < k; ++q)
          (in_train_take ? a : b)
              .add(bm[q] >= 0 ? dbl(w[static_cast<std::size_t>(bm[q])]) : 0.0,
                   dbl(take.weights[std::size_t{f} * k + q]));
      }
    }
    s.rmse = a.rmse();
    s.max_err = a.max;
    s.take_rmse = b.rmse();
    s.take_max_err = b.max;
    return {};
  };

  {
    MethodScore s{.method = "sparse_gp"};
    const auto t1 = Clock::now();
    const SparseGp gp = fit_sparse(p, h, opt);
    face::FaceModel fm = m;
    put_model(fm, gp, h);
    s.train_seconds = seconds_since(t1) + prep_seconds;
    s.basis = gp.basis_count();
    if (auto r = score_model(s, fm); !r) return std::unexpected(r.error());
    rep.methods.push_back(s);
  }
  {
    MethodScore s{.method = "exact_gp"};
    const auto t1 = Clock::now();
    ExactGp gp;
    if (!gp.fit(p.x, p.y, h))
      return fail(ErrorCode::bad_value, "face training",
                  "the exact GP's kernel matrix is not positive definite");
    s.train_seconds = seconds_since(t1);
    s.basis = p.x.rows;
    score_normalised(s, gp.predict(xe));
    rep.methods.push_back(s);
  }
  {
    MethodScore s{.method = "rbf"};
    const auto t1 = Clock::now();
    const RbfModel rbf = fit_rbf(p.x, p.y, opt.max_basis, h.length_scale);
    s.train_seconds = seconds_since(t1);
    s.basis = rbf.centres.rows;
    score_normalised(s, rbf.predict(xe));
    rep.methods.push_back(s);
  }
  {
    MethodScore s{.method = "linear"};
    const auto t1 = Clock::now();
    const LinearModel lin = fit_linear(p.x, p.y);
    s.train_seconds = seconds_since(t1);
    s.basis = lin.w.rows;
    score_normalised(s, lin.predict(xe));
    rep.methods.push_back(s);
  }
  if (packed) {
    MethodScore s{.method = "packed"};
    s.basis = packed->basis_count;
    if (auto r = score_model(s, *packed); !r) return std::unexpected(r.error());
    rep.methods.push_back(s);
  }
  return rep;
}

Result<FaceEvalReport> evaluate_face_methods(const corpus::Corpus& corpus, const FaceTrainOptions& options,
                                             const face::FaceModel* packed) {
  auto ds = load_face_dataset(corpus, options.training_take);
  if (!ds) return std::unexpected(ds.error());
  return evaluate_face_methods(*ds, options, packed);
}

FaceTrace trace_take(const face::FaceModel& model, const FaceTake& take, const FaceDataset& ds) {
  FaceTrace tr;
  auto ev = face::FaceEvaluator::create(model, model.blendshape_names);
  if (!ev) return tr;
  const std::vector<std::int32_t> mm = ev->marker_map(ds.marker_names);
  const std::size_t n = ds.marker_names.size(), k = model.blendshape_names.size();
  std::vector<glm::vec3> mk(mm.size());
  std::vector<std::uint8_t> valid(mm.size());
  tr.frames = take.frames;
  tr.predicted.resize(std::size_t{take.frames} * k);
  tr.truth.assign(take.weights.begin(), take.weights.end());
  for (std::uint32_t f = 0; f < take.frames; ++f) {
    for (std::size_t i = 0; i < mm.size(); ++i) {
      valid[i] = mm[i] >= 0 && take.valid[std::size_t{f} * n + static_cast<std::size_t>(mm[i])];
      mk[i] =
          mm[i] >= 0 ? take.markers[std::size_t{f} * n + static_cast<std::size_t>(mm[i])] : glm::vec3(0.0f);
    }
    ev->evaluate_blendshapes(mk, valid, {tr.predicted.data() + std::size_t{f} * k, k});
  }
  return tr;
}

}  // namespace signcom::facetrain
