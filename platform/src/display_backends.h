#pragma once
// The table each backend file ends with; the registry lists the tables that were built.

#include <memory>

#include "signcom/platform/display.h"

namespace signcom::platform::detail {

struct DisplayBackend {
  DisplayKind kind;
  const char* name;
  // Opens the display (required).
  Result<std::unique_ptr<Display>> (*open)(const DisplayOptions& options);
};

extern const DisplayBackend kHeadlessBackend;
extern const DisplayBackend kX11Backend;
extern const DisplayBackend kKmsBackend;

}  // namespace signcom::platform::detail
