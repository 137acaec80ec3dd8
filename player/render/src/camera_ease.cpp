// A camera's move between two views (see camera_ease.h).

#include "signcom/render/camera_ease.h"

#include <algorithm>

#include <glm/common.hpp>

namespace signcom::render {

float smoothstep01(float s) {
  const float x = std::clamp(s, 0.0f, 1.0f);
  return x * x * (3.0f - 2.0f * x);
}

void CameraEase::start(const CameraView& from, const CameraView& to) {
  from_ = from;
  to_ = to;
  elapsed_ = 0.0;
  moving_ = true;
}

std::optional<CameraView> CameraEase::advance(double time) {
  const double step = !seen_frame_ ? 0.0 : time >= last_time_ ? time - last_time_ : std::max(0.0, time);
  seen_frame_ = true;
  last_time_ = time;
  if (!moving_) return std::nullopt;
  elapsed_ += step;
  if (elapsed_ >= duration_) {
    moving_ = false;
    return to_;
  }
  const float k = smoothstep01(static_cast<float>(elapsed_ / duration_));
  const float half = from_.half_height + k * (to_.half_height - from_.half_height);
  return CameraView{glm::mix(from_.centre, to_.centre, k), half};
}

}  // namespace signcom::render
