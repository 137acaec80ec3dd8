// Face section parser (docs/face.md): a cursor that checks every read against the blob's end.

#include "signcom/face/face_model.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <set>

namespace signcom::face {
namespace {

std::string at(std::size_t offset) {
  return "face section@byte " + std::to_string(offset);
}

class Cursor {
 public:
  explicit Cursor(std::span<const std::byte> bytes) : bytes_(bytes) {}
  std::size_t offset() const { return pos_; }
  std::size_t left() const { return bytes_.size() - pos_; }

  Result<std::uint32_t> u32(std::string_view what) {
    if (left() < 4) return truncated(what, 4);
    std::uint32_t v = 0;
    for (int i = 3; i >= 0; --i)
      v = (v << 8) | std::to_integer<std::uint32_t>(bytes_[pos_ + static_cast<std::size_t>(i)]);
    pos_ += 4;
    return v;
  }
  Result<float> f32(std::string_view what) {
    auto v = u32(what);
    if (!v) return std::unexpected(v.error());
    return std::bit_cast<float>(*v);
  }
  Result<std::string> name(std::string_view what) {
    if (left() < 1) return truncated(what, 1);
    const std::size_t n = std::to_integer<std::size_t>(bytes_[pos_]);
    if (n == 0)
      return fail(ErrorCode::bad_value, at(pos_), std::string(what) + " is empty; expected 1-255 bytes");
    if (left() < 1 + n) return truncated(what, 1 + n);
    std::string s(reinterpret_cast<const char*>(bytes_.data() + pos_ + 1), n);
    pos_ += 1 + n;
    return s;
  }
  // Reads `count` floats (count already bounded by the caller), checking each is finite.
  Result<void> floats(std::vector<float>& out, std::size_t count, std::string_view what) {
    if (left() / 4 < count) return truncated(what, count * 4);
    out.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      const std::size_t o = pos_;
      auto v = f32(what);
      if (!std::isfinite(*v))
        return fail(ErrorCode::bad_value, at(o),
                    std::string(what) + " holds a non-finite value; expected finite");
      out[i] = *v;
    }
    return {};
  }

 private:
  std::unexpected<Error> truncated(std::string_view what, std::size_t need) const {
    return fail(
        ErrorCode::truncated, at(pos_),
        std::string(what) + " needs " + std::to_string(need) + " bytes, " + std::to_string(left()) + " left");
  }
  std::span<const std::byte> bytes_;
  std::size_t pos_ = 0;
};

#define SIGNCOM_TRY(var, expr) \
  auto var = (expr);           \
  if (!var) return std::unexpected(std::move(var.error()))

Result<void> check_names(const std::vector<std::string>& names, std::string_view what) {
  std::set<std::string_view> seen;
  for (const std::string& n : names) {
    if (n.empty() || n.size() > kMaxNameBytes)
      return fail(ErrorCode::bad_value, "face model",
                  std::string(what) + " name of " + std::to_string(n.size()) + " bytes; expected 1-255");
    if (!seen.insert(n).second)
      return fail(ErrorCode::bad_value, "face model", std::string(what) + " '" + n + "' appears twice");
  }
  return {};
}

Result<void> check_positive(const std::vector<float>& v, std::string_view what) {
  for (float x : v)
    if (!(x > 0.0f) || !std::isfinite(x))
      return fail(ErrorCode::bad_value, "face model",
                  std::string(what) + " holds " + std::to_string(x) + "; expected a finite value > 0");
  return {};
}

}  // namespace

Result<void> validate_face_model(const FaceModel& m) {
  const std::size_t n = m.marker_names.size(), k = m.blendshape_names.size(), d = m.feature_dim();
  if (n < 2 || n > kMaxFaceMarkers)
    return fail(ErrorCode::bad_value, "face model", std::to_string(n) + " markers; expected 2-1024");
  if (k < 1 || k > kMaxBlendshapes)
    return fail(ErrorCode::bad_value, "face model", std::to_string(k) + " blendshapes; expected 1-1024");
  if (m.reference_marker >= n)
    return fail(ErrorCode::bad_value, "face model",
                "reference marker index " + std::to_string(m.reference_marker) +
                    " is not below the marker count " + std::to_string(n));
  if (m.basis_count > kMaxBasis)
    return fail(ErrorCode::bad_value, "face model",
                std::to_string(m.basis_count) + " basis vectors; expected <= 65536");
  if (auto r = check_names(m.marker_names, "marker"); !r) return r;
  if (auto r = check_names(m.blendshape_names, "blendshape"); !r) return r;
  if (m.marker_template.size() != 3 * n || m.fit_weights.size() != n || m.input_mean.size() != d ||
      m.input_scale.size() != d || m.output_mean.size() != k || m.output_scale.size() != k ||
      m.basis.size() != std::size_t{m.basis_count} * d || m.alpha.size() != std::size_t{m.basis_count} * k ||
      (!m.linear.empty() && m.linear.size() != (d + 1) * k))
    return fail(ErrorCode::bad_value, "face model", "array sizes do not match N, K, d and M");
  for (float w : m.fit_weights)
    if (!(w >= 0.0f && w <= 1.0f))
      return fail(ErrorCode::bad_value, "face model",
                  "fit weight " + std::to_string(w) + "; expected a value in [0, 1]");
  if (auto r = check_positive(m.input_scale, "input scale"); !r) return r;
  if (auto r = check_positive(m.output_scale, "output scale"); !r) return r;
  const KernelParams& kp = m.kernel;
  if (!(kp.length_scale > 0.0f) || !(kp.signal_variance > 0.0f) || !(kp.noise_variance >= 0.0f) ||
      !std::isfinite(kp.length_scale) || !std::isfinite(kp.signal_variance) ||
      !std::isfinite(kp.noise_variance))
    return fail(
        ErrorCode::bad_value, "face model",
        "kernel length scale and signal variance must be finite and > 0, noise variance finite and >= 0");
  if (!(m.conditioning.swap_ratio >= 0.0f && m.conditioning.swap_ratio <= 1.0f) ||
      m.conditioning.swap_neighbours > 16)
    return fail(ErrorCode::bad_value, "face model",
                "swap ratio must lie in [0, 1] and swap neighbours in 0..16");
  return {};
}

Result<FaceModel> parse_face_section(std::span<const std::byte> bytes) {
  if (bytes.size() < 4)
    return fail(
        ErrorCode::truncated, at(0),
        "the face section is " + std::to_string(bytes.size()) + " bytes; expected at least the 4-byte magic");
  if (std::memcmp(bytes.data(), kFaceMagic, 4) != 0)
    return fail(ErrorCode::bad_magic, at(0), "the face section does not start with \"SCFM\"");
  Cursor c(bytes.subspan(0));
  c.u32("magic").value();
  const std::size_t version_at = c.offset();
  SIGNCOM_TRY(version, c.u32("version"));
  if (*version != kFaceVersion)
    return fail(ErrorCode::bad_version, at(version_at),
                "face section version " + std::to_string(*version) + " is unsupported; expected 1");
  FaceModel m;
  const std::size_t counts_at = c.offset();
  SIGNCOM_TRY(n, c.u32("marker count"));
  SIGNCOM_TRY(ref, c.u32("reference marker"));
  SIGNCOM_TRY(k, c.u32("blendshape count"));
  SIGNCOM_TRY(d, c.u32("feature dimension"));
  SIGNCOM_TRY(mb, c.u32("basis count"));
  if (*n < 2 || *n > kMaxFaceMarkers)
    return fail(ErrorCode::bad_value, at(counts_at),
                "marker count " + std::to_string(*n) + "; expected 2-1024");
  if (*ref >= *n)
    return fail(
        ErrorCode::bad_value, at(counts_at + 4),
        "reference marker " + std::to_string(*ref) + " is not below the marker count " + std::to_string(*n));
  if (*k < 1 || *k > kMaxBlendshapes)
    return fail(ErrorCode::bad_value, at(counts_at + 8),
                "blendshape count " + std::to_string(*k) + "; expected 1-1024");
  if (*d != 3 * (*n - 1))
    return fail(ErrorCode::bad_value, at(counts_at + 12),
                "feature dimension " + std::to_string(*d) +
                    "; expected 3 x (markers - 1) = " + std::to_string(3 * (*n - 1)));
  if (*mb > kMaxBasis)
    return fail(ErrorCode::bad_value, at(counts_at + 16),
                "basis count " + std::to_string(*mb) + "; expected <= 65536");
  m.reference_marker = *ref;
  m.basis_count = *mb;
  SIGNCOM_TRY(ls, c.f32("length scale"));
  SIGNCOM_TRY(sv, c.f32("signal variance"));
  SIGNCOM_TRY(nv, c.f32("noise variance"));
  SIGNCOM_TRY(sr, c.f32("swap ratio"));
  SIGNCOM_TRY(sn, c.u32("swap neighbours"));
  const std::size_t linear_at = c.offset();
  SIGNCOM_TRY(lr, c.u32("linear rows"));
  if (*lr != 0 && *lr != *d + 1)
    return fail(ErrorCode::bad_value, at(linear_at),
                "linear rows " + std::to_string(*lr) + "; expected 0 or d + 1 = " + std::to_string(*d + 1));
  m.kernel = {*ls, *sv, *nv};
  m.conditioning = {*sr, *sn};
  // Check the fixed-size tail fits before allocating names and arrays.
  const std::size_t floats = std::size_t{4} * *n + 2 * std::size_t{*d} + 2 * std::size_t{*k} +
                             std::size_t{*mb} * (std::size_t{*d} + *k) + std::size_t{*lr} * *k;
  if (c.left() / 4 < floats + (*n + *k) / 4)
    return fail(ErrorCode::truncated, at(c.offset()),
                "names and arrays need at least " + std::to_string(floats * 4 + *n + *k) + " bytes, " +
                    std::to_string(c.left()) + " left");
  m.marker_names.reserve(*n);
  for (std::uint32_t i = 0; i < *n; ++i) {
    SIGNCOM_TRY(s, c.name("marker name"));
    m.marker_names.push_back(std::move(*s));
  }
  m.blendshape_names.reserve(*k);
  for (std::uint32_t i = 0; i < *k; ++i) {
    SIGNCOM_TRY(s, c.name("blendshape name"));
    m.blendshape_names.push_back(std::move(*s));
  }
  struct Array {
    std::vector<float>* out;
    std::size_t count;
    const char* what;
  };
  const Array arrays[] = {{&m.marker_template, std::size_t{3} * *n, "marker template"},
                          {&m.fit_weights, *n, "fit weights"},
                          {&m.input_mean, *d, "input mean"},
                          {&m.input_scale, *d, "input scale"},
                          {&m.output_mean, *k, "output mean"},
                          {&m.output_scale, *k, "output scale"},
                          {&m.basis, std::size_t{*mb} * *d, "basis"},
                          {&m.alpha, std::size_t{*mb} * *k, "alpha"},
                          {&m.linear, std::size_t{*lr} * *k, "linear mean"}};
  for (const Array& a : arrays)
    if (auto r = c.floats(*a.out, a.count, a.what); !r) return std::unexpected(r.error());
  if (c.left() != 0)
    return fail(ErrorCode::mismatch, at(c.offset()),
                std::to_string(c.left()) + " bytes follow the last array; expected none");
  if (auto r = validate_face_model(m); !r)
    return std::unexpected(Error{r.error().code, at(0), r.error().message});
  return m;
}

}  // namespace signcom::face
