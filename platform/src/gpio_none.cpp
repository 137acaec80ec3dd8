// The GPIO backend built where libgpiod is not found: every open fails with ErrorCode::unsupported.

#include "signcom/platform/gpio.h"

namespace signcom::platform {

Result<std::unique_ptr<Gpio>> open_gpio(const GpioConfig& config) {
  return fail(ErrorCode::unsupported, config.chip,
              "this build has no GPIO backend (libgpiod 1.6 was not found)");
}

std::string_view gpio_backend_name() {
  return "none";
}

}  // namespace signcom::platform
