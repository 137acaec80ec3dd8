// Built where the renderer was not (no signcom::render: EGL or the GL ES library missing): every
// display but none is refused.

#include <ostream>

#include "signcom/app/render_sink.h"

namespace signcom::app {
namespace {

constexpr const char* kNoRenderer = "needs the renderer, which this build lacks (EGL or OpenGL ES not found)";

}  // namespace

Result<std::unique_ptr<RenderSink>> RenderSink::open(const PlayerOptions& options, const pack::PackReader*,
                                                     std::span<const std::string>, std::uint64_t,
                                                     std::ostream&) {
  return fail(ErrorCode::unsupported, "--display", "display " + options.display + " " + kNoRenderer);
}

std::filesystem::path default_avatar_path() {
  return "assets/avatars/VALID_White_F_1_Casual.glb";
}

int side_by_side_cli(std::span<const std::string_view>, std::ostream&, std::ostream& err) {
  err << "signcom-player: side-by-side " << kNoRenderer << '\n';
  return 1;
}

int describe_avatar(const PlayerOptions&, std::ostream&, std::ostream& err) {
  err << "signcom-player: --describe-avatar " << kNoRenderer << '\n';
  return 1;
}

}  // namespace signcom::app
