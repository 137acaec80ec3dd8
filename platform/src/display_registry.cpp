// The registry of display backends: the only place with #if on which backends were built
// (SIGNCOM_HAVE_* are set by platform/CMakeLists.txt).

#include <array>
#include "signcom/core/strfmt.h"

#include "display_backends.h"

namespace signcom::platform {
namespace {

constexpr const detail::DisplayBackend* kBackends[] = {
#if SIGNCOM_HAVE_HEADLESS
    &detail::kHeadlessBackend,
#endif
#if SIGNCOM_HAVE_X11
    &detail::kX11Backend,
#endif
#if SIGNCOM_HAVE_KMS
    &detail::kKmsBackend,
#endif
    nullptr,
};

constexpr std::size_t kBuilt = std::size(kBackends) - 1;

const std::array<DisplayKind, kBuilt> kBuiltKinds = [] {
  std::array<DisplayKind, kBuilt> kinds{};
  for (std::size_t i = 0; i < kBuilt; ++i) kinds[i] = kBackends[i]->kind;
  return kinds;
}();

}  // namespace

std::string_view to_string(DisplayKind kind) {
  switch (kind) {
    case DisplayKind::none:
      return "none";
    case DisplayKind::headless:
      return "headless";
    case DisplayKind::x11:
      return "x11";
    case DisplayKind::kms:
      return "kms";
  }
  return "?";
}

Result<DisplayKind> parse_display_kind(std::string_view text) {
  for (DisplayKind k : {DisplayKind::none, DisplayKind::headless, DisplayKind::x11, DisplayKind::kms}) {
    if (text == to_string(k)) return k;
  }
  return fail(ErrorCode::bad_value, "--display", strfmt("'{}' (expected headless, x11, kms or none)", text));
}

std::span<const DisplayKind> built_displays() {
  return kBuiltKinds;
}

Result<std::unique_ptr<Display>> open_display(DisplayKind kind, const DisplayOptions& options) {
  if (kind == DisplayKind::none) {
    return fail(ErrorCode::unsupported, "display none", "no display was asked for (motion only)");
  }
  for (std::size_t i = 0; i < kBuilt; ++i) {
    if (kBackends[i]->kind == kind) return kBackends[i]->open(options);
  }
  return fail(ErrorCode::unsupported, strfmt("display {}", to_string(kind)), "this backend was not built");
}

}  // namespace signcom::platform
