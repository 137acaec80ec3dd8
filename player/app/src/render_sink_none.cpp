// Built where EGL / GLES were not found (no signcom::render): every display but none is refused.

#include <ostream>

#include "signcom/app/render_sink.h"

namespace signcom::app {

Result<std::unique_ptr<RenderSink>> RenderSink::open(const PlayerOptions& options, const pack::PackReader*,
                                                     std::uint64_t, std::ostream&) {
  return fail(ErrorCode::unsupported, "--display",
              "display " + options.display + " needs the renderer, which this build lacks (EGL / GLESv2 not found)");
}

std::filesystem::path default_avatar_path() { return "assets/avatar/signer.glb"; }

}  // namespace signcom::app
