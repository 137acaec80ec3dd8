// Built where EGL / GLES were not found (no signcom::render): every display but none is refused.

#include <ostream>

#include "signcom/app/render_sink.h"

namespace signcom::app {

Result<std::unique_ptr<RenderSink>> RenderSink::open(const PlayerOptions& options, const pack::PackReader*,
                                                     std::uint64_t, std::ostream&) {
  return fail(ErrorCode::unsupported, "--display",
              "display " + options.display + " needs the renderer, which this build lacks (EGL / GLESv2 not found)");
}

std::filesystem::path default_avatar_path() { return "assets/avatars/VALID_White_F_1_Casual.glb"; }

int side_by_side_cli(std::span<const std::string_view>, std::ostream&, std::ostream& err) {
  err << "signcom-player: side-by-side needs the renderer library, which this build lacks (EGL / GLESv2 not found)\n";
  return 1;
}

int describe_avatar(const PlayerOptions&, std::ostream&, std::ostream& err) {
  err << "signcom-player: --describe-avatar needs the renderer, which this build lacks (EGL / GLESv2 not found)\n";
  return 1;
}

}  // namespace signcom::app
