// The V4L2 camera entry point where libjpeg was not found: opening fails with ErrorCode::unsupported.

#include "signcom/platform/camera.h"

namespace signcom::platform {

Result<std::unique_ptr<Camera>> open_v4l2_camera(const CameraConfig& config) {
  return fail(ErrorCode::unsupported, config.device,
              "this build has no V4L2 camera backend (libjpeg was not found)");
}

}  // namespace signcom::platform
