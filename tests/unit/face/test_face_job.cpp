// The face job: markers taken through the labels' map (reordered, missing, invalid), the same
// weights as the evaluator on the same markers, the blink laid over the eyelids only, and no
// allocation per frame.

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "alloc_counter.h"
#include "face_test_model.h"
#include "signcom/face/face_evaluator.h"
#include "signcom/face/face_job.h"

namespace signcom::face {
namespace {

std::vector<glm::vec3> template_points(const FaceModel& m) {
  std::vector<glm::vec3> p;
  for (std::size_t i = 0; i < m.marker_names.size(); ++i)
    p.emplace_back(m.marker_template[3 * i], m.marker_template[3 * i + 1], m.marker_template[3 * i + 2]);
  return p;
}

// A model whose blendshapes include both eyelids (ARKit names 0..k-1 hold eyeBlinkLeft/Right).
FaceModel blink_model() {
  FaceModel m = test::random_face_model(6, 12, 7);
  const auto& names = m.blendshape_names;
  EXPECT_NE(std::find(names.begin(), names.end(), kBlinkLeft), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), kBlinkRight), names.end());
  return m;
}

TEST(FaceJob, ReadsMarkersThroughTheLabelsAndMatchesTheEvaluator) {
  const FaceModel model = blink_model();
  const std::size_t n = model.marker_names.size();
  // The frame's labels: the model's markers reversed, one extra label, the last model marker absent.
  std::vector<std::string> labels{"unrelated"};
  for (std::size_t i = n - 1; i-- > 0;) labels.push_back(model.marker_names[i]);
  auto job = FaceJob::create(model, labels);
  ASSERT_TRUE(job) << job.error().to_string();
  ASSERT_EQ(job->marker_map().size(), n);
  EXPECT_EQ(job->marker_map()[0], static_cast<std::int32_t>(n - 1));
  EXPECT_EQ(job->marker_map()[n - 1], -1);
  EXPECT_EQ(std::vector<std::string>(job->blendshape_names().begin(), job->blendshape_names().end()),
            model.blendshape_names);

  auto ev = FaceEvaluator::create(model, {});
  ASSERT_TRUE(ev);
  const std::vector<glm::vec3> face = template_points(model);
  std::vector<glm::vec3> frame(labels.size(), glm::vec3(0.0f));
  std::vector<std::uint8_t> valid(labels.size(), 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    frame[static_cast<std::size_t>(job->marker_map()[i])] = face[i] * 1.02f;
  }
  valid[static_cast<std::size_t>(job->marker_map()[2])] = 0;  // an invalid marker stays invalid
  std::vector<glm::vec3> model_order(n, glm::vec3(0.0f));
  std::vector<std::uint8_t> model_valid(n, 1);
  for (std::size_t i = 0; i + 1 < n; ++i) model_order[i] = face[i] * 1.02f;
  model_valid[2] = 0;
  model_valid[n - 1] = 0;  // absent from the labels

  std::vector<float> got(job->blendshape_count()), want(model.blendshape_names.size());
  job->run(frame, valid, 0.0f, got);
  ev->evaluate_blendshapes(model_order, model_valid, want);
  for (std::size_t q = 0; q < want.size(); ++q) EXPECT_FLOAT_EQ(got[q], want[q]) << model.blendshape_names[q];
}

TEST(FaceJob, BlinkClosesTheEyelidsOnly) {
  const FaceModel model = blink_model();
  auto job = FaceJob::create(model, model.marker_names);
  auto ref = FaceJob::create(model, model.marker_names);
  ASSERT_TRUE(job && ref);
  const std::vector<glm::vec3> face = template_points(model);
  std::vector<float> open(job->blendshape_count()), closed(job->blendshape_count());
  ref->run(face, {}, 0.0f, open);
  job->run(face, {}, 1.0f, closed);
  for (std::size_t q = 0; q < open.size(); ++q) {
    const std::string& name = model.blendshape_names[q];
    if (name == kBlinkLeft || name == kBlinkRight) {
      EXPECT_FLOAT_EQ(closed[q], 1.0f) << name;
    } else {
      EXPECT_FLOAT_EQ(closed[q], open[q]) << name;
    }
  }
}

TEST(FaceJob, NoAllocationPerFrame) {
  const FaceModel model = blink_model();
  auto job = FaceJob::create(model, model.marker_names);
  ASSERT_TRUE(job);
  const std::vector<glm::vec3> face = template_points(model);
  std::vector<float> w(job->blendshape_count());
  job->run(face, {}, 0.0f, w);
  const test::AllocationScope allocations;
  for (int k = 0; k < 100; ++k) job->run(face, {}, static_cast<float>(k % 10) * 0.1f, w);
  EXPECT_EQ(allocations.total_count(), 0u);
}

TEST(FaceJob, RefusesAnInvalidModel) {
  FaceModel model = blink_model();
  model.input_scale.pop_back();
  auto job = FaceJob::create(model, model.marker_names);
  ASSERT_FALSE(job);
  EXPECT_EQ(job.error().code, ErrorCode::bad_value);
}

}  // namespace
}  // namespace signcom::face
