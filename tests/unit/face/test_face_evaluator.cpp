// The device side: marker conditioning (reference, rigid fit, swaps, missing markers), the
// vectorised kernel against the plain loop and a double reference, clamping and morph-target
// mapping, and no allocation per frame.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <glm/gtc/quaternion.hpp>

#include "alloc_counter.h"
#include "face_test_model.h"
#include "signcom/face/face_evaluator.h"
#include "signcom/face/gp_kernel.h"
#include "signcom/face/marker_conditioner.h"
#include "tolerances.h"

namespace signcom::face {
namespace {

std::vector<glm::vec3> template_points(const FaceModel& m) {
  std::vector<glm::vec3> p;
  for (std::size_t i = 0; i < m.marker_names.size(); ++i)
    p.emplace_back(m.marker_template[3 * i], m.marker_template[3 * i + 1], m.marker_template[3 * i + 2]);
  return p;
}

std::vector<glm::vec3> posed(const std::vector<glm::vec3>& local, const glm::quat& r, const glm::vec3& t) {
  std::vector<glm::vec3> out;
  for (const glm::vec3& p : local) out.push_back(t + r * p);
  return out;
}

float max_diff(std::span<const float> a, std::span<const float> b) {
  float m = 0.0f;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

TEST(FaceConditioner, HornRecoversARotation) {
  const glm::quat r = glm::angleAxis(0.7f, glm::normalize(glm::vec3(1, 2, -1)));
  const glm::vec3 p[4] = {{1, 0, 0}, {0, 2, 0}, {0, 0, 3}, {1, 1, 1}};
  double s[9] = {};
  for (const glm::vec3& v : p) {
    const glm::vec3 q = r * v;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) s[3 * a + b] += static_cast<double>(v[a]) * static_cast<double>(q[b]);
  }
  double out[4];
  horn_rotation(s, out);
  EXPECT_NEAR(out[0], r.w, 1e-6);
  EXPECT_NEAR(out[1], r.x, 1e-6);
  EXPECT_NEAR(out[2], r.y, 1e-6);
  EXPECT_NEAR(out[3], r.z, 1e-6);
}

TEST(FaceConditioner, HeadPoseIsRemoved) {
  const FaceModel m = test::random_face_model(4, 3, 1);
  MarkerConditioner c(m);
  const std::vector<glm::vec3> local = template_points(m);
  std::vector<float> a(c.feature_dim()), b(c.feature_dim());
  c.condition(local, {}, a);
  c.reset();
  c.condition(posed(local, glm::angleAxis(0.35f, glm::normalize(glm::vec3(0.2f, 1, 0.1f))), {30, 1600, -4}),
              {}, b);
  EXPECT_LT(max_diff(a, b), 1e-3f);
  EXPECT_LT(max_diff(a, std::span(m.marker_template).subspan(3)), 1e-3f);
}

TEST(FaceConditioner, SwappedNeighboursAreExchangedBack) {
  const FaceModel m = test::random_face_model(4, 3, 1);
  MarkerConditioner c(m);
  const std::vector<glm::vec3> local = template_points(m);
  std::vector<float> first(c.feature_dim()), second(c.feature_dim());
  c.condition(local, {}, first);
  // Marker 5 and its nearest neighbour exchange labels.
  std::size_t a = 5, b = 0;
  float best = 1e9f;
  for (std::size_t i = 1; i < local.size(); ++i)
    if (i != a && glm::length(local[i] - local[a]) < best) best = glm::length(local[i] - local[a]), b = i;
  std::vector<glm::vec3> swapped = posed(local, glm::angleAxis(0.02f, glm::vec3(0, 1, 0)), {0, 0, 0});
  std::swap(swapped[a], swapped[b]);
  const ConditionStatus st = c.condition(swapped, {}, second);
  EXPECT_EQ(st.swaps_fixed, 1u);
  EXPECT_LT(max_diff(first, second), 1.0f);  // mm: only the small head turn's residual remains
  // Without the fix the two markers would be `best` apart from their places.
  MarkerConditioner off(m.marker_template, m.fit_weights, m.reference_marker, {0.5f, 0});
  std::vector<float> raw(c.feature_dim());
  off.condition(swapped, {}, raw);
  EXPECT_GT(max_diff(first, raw), 0.9f * best);
}

TEST(FaceConditioner, MissingMarkersHoldTheirLastPositionAndTheReferenceIsFitted) {
  const FaceModel m = test::random_face_model(4, 3, 1);
  MarkerConditioner c(m);
  std::vector<glm::vec3> local = template_points(m);
  local[7] += glm::vec3(2, -1, 0.5f);  // an expression moved marker 7
  std::vector<float> first(c.feature_dim()), second(c.feature_dim()), third(c.feature_dim());
  const glm::quat r = glm::angleAxis(0.2f, glm::vec3(1, 0, 0));
  c.condition(posed(local, r, {5, 5, 5}), {}, first);
  std::vector<std::uint8_t> valid(local.size(), 1);
  valid[7] = 0;
  std::vector<glm::vec3> lost = posed(local, r, {5, 5, 5});
  lost[7] = glm::vec3(0.0f);  // what importers write for a missing sample
  ConditionStatus st = c.condition(lost, valid, second);
  EXPECT_EQ(st.filled, 1u);
  // No spike: marker 7 keeps its last place; the others move by the change of the rigid fit
  // without marker 7 (hundredths of a millimetre).
  EXPECT_LT(max_diff(first, second), 0.05f);
  valid[7] = 1;
  valid[0] = 0;  // the reference
  st = c.condition(posed(local, r, {5, 5, 5}), valid, third);
  EXPECT_TRUE(st.reference_fitted);
  EXPECT_LT(max_diff(first, third), 0.2f);
  std::vector<std::uint8_t> few(local.size(), 0);
  few[1] = few[2] = 1;
  st = c.condition(posed(local, r, {5, 5, 5}), few, third);
  EXPECT_TRUE(st.held);
}

TEST(FaceKernel, VectorisedLoopMatchesThePlainLoopAndDouble) {
  for (std::size_t m : {1u, 37u, 200u}) {
    const FaceModel fm = test::random_face_model(m, 50, static_cast<unsigned>(m));
    const std::size_t d = fm.feature_dim(), k = 50;
    const GpBasis gp(fm.basis, fm.alpha, m, d, k, fm.kernel);
    std::vector<float> scratch(gp.scratch_size()), fast(k), plain(k), x(d);
    std::mt19937 rng(5);
    std::normal_distribution<float> g(0.0f, 0.7f);
    for (float& v : x) v = g(rng);
    // A basis vector near x so that kernel values span the whole range.
    for (std::size_t j = 0; j < d; ++j) x[j] = 0.5f * x[j] + 0.5f * fm.basis[j];
    gp.predict(x, scratch, fast);
    gp_predict_scalar(fm.basis, fm.alpha, m, d, k, fm.kernel, x, plain);
    for (std::size_t q = 0; q < k; ++q) {
      double ref = 0.0;
      for (std::size_t i = 0; i < m; ++i) {
        double s = 0.0;
        for (std::size_t j = 0; j < d; ++j)
          s += std::pow(static_cast<double>(x[j] - fm.basis[i * d + j]), 2.0);
        const auto l = static_cast<double>(fm.kernel.length_scale);
        ref += std::exp(-s / (2.0 * l * l)) * static_cast<double>(fm.alpha[i * k + q]);
      }
      EXPECT_NEAR(fast[q], ref, 1e-5 * (1.0 + std::abs(ref))) << m << " " << q;
      EXPECT_NEAR(plain[q], ref, 1e-5 * (1.0 + std::abs(ref)));
    }
  }
}

TEST(FaceEvaluator, ClampsMapsByNameAndReportsMissingTargets) {
  FaceModel fm = test::random_face_model(20, 4, 9);
  fm.output_mean = {5.0f, -5.0f, 0.5f, 0.5f};  // far outside [0, 1] for the first two
  const std::vector<std::string> avatar = {"other", fm.blendshape_names[2], fm.blendshape_names[0],
                                           "jawOpen2"};
  auto ev = FaceEvaluator::create(fm, avatar);
  ASSERT_TRUE(ev.has_value()) << ev.error().to_string();
  EXPECT_EQ(ev->missing_in_avatar(),
            (std::vector<std::string>{fm.blendshape_names[1], fm.blendshape_names[3]}));
  EXPECT_EQ(ev->morph_index()[0], 2);
  EXPECT_EQ(ev->morph_index()[1], -1);
  std::vector<float> morph(4, -7.0f), w(4);
  const std::vector<glm::vec3> local = template_points(fm);
  ev->evaluate(local, {}, morph);
  EXPECT_EQ(morph[0], -7.0f);  // not driven: untouched
  EXPECT_EQ(morph[2], 1.0f);   // blendshape 0 clamped to 1
  EXPECT_GE(morph[1], 0.0f);
  EXPECT_LE(morph[1], 1.0f);
  EXPECT_EQ(morph[3], -7.0f);
  ev->reset();
  ev->evaluate_blendshapes(local, {}, w);
  EXPECT_EQ(w[0], 1.0f);
  EXPECT_EQ(w[1], 0.0f);
  EXPECT_EQ(morph[1], w[2]);
  FaceModel bad = fm;
  bad.input_scale[0] = 0.0f;
  EXPECT_EQ(FaceEvaluator::create(bad, avatar).error().code, ErrorCode::bad_value);
  EXPECT_EQ(ev->marker_map(std::vector<std::string>{"nope", fm.marker_names[1]})[1], 1);
  EXPECT_EQ(ev->marker_map(std::vector<std::string>{"nope"})[0], -1);
}

TEST(FaceEvaluator, NoAllocationPerFrame) {
  const FaceModel fm = test::random_face_model(200, 50, 4);
  auto ev = FaceEvaluator::create(fm, fm.blendshape_names);
  ASSERT_TRUE(ev.has_value());
  std::vector<float> morph(50);
  std::vector<glm::vec3> frame = template_points(fm);
  std::vector<std::uint8_t> valid(frame.size(), 1);
  valid[3] = 0;
  std::swap(frame[10], frame[11]);
  const test::AllocationScope allocations;
  for (int f = 0; f < 100; ++f) {
    frame[5].x += 0.01f;
    ev->evaluate(frame, valid, morph);
  }
  EXPECT_EQ(allocations.total_count(), 0u);
}

}  // namespace
}  // namespace signcom::face
