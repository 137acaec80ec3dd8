// signcom-render-check: renders a glTF avatar headless at a pose or an animation time into a PNG,
// or prints the joint matrices of a skin (for the Python oracle test).
//
//   signcom-render-check AVATAR.glb [--out FILE.png] [--size WxH] [--samples N]
//       [--animation NAME|INDEX --time SECONDS] [--framing upper_body|face|full_body|node:NAME]
//       [--weight NAME=VALUE]... [--dump-joints SKIN]

#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "signcom/platform/display.h"
#include "signcom/render/avatar.h"
#include "signcom/render/image.h"
#include "signcom/render/pose.h"
#include "signcom/render/renderer.h"

namespace {

int usage(const char* msg) {
  std::fprintf(stderr, "signcom-render-check: %s\n", msg);
  std::fprintf(stderr,
               "usage: signcom-render-check AVATAR.glb [--out FILE.png] [--size WxH] [--samples N] "
               "[--animation NAME|INDEX --time S] [--framing upper_body|face|full_body|node:NAME] "
               "[--weight NAME=VALUE]... [--dump-joints SKIN]\n");
  return 2;
}

bool parse_int(std::string_view s, int& out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace signcom;
  if (argc < 2) return usage("no avatar given");
  std::string avatar_path = argv[1];
  std::string out;
  std::string animation;
  float time = 0.0f;
  int width = 320;
  int height = 240;
  int dump_skin = -1;
  render::RenderOptions options;
  std::vector<std::pair<std::string, float>> weights;
  for (int i = 2; i < argc; ++i) {
    const std::string_view a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--out" && has_value) {
      out = argv[++i];
    } else if (a == "--size" && has_value) {
      const std::string_view v = argv[++i];
      const std::size_t x = v.find('x');
      if (x == std::string_view::npos || !parse_int(v.substr(0, x), width) ||
          !parse_int(v.substr(x + 1), height)) {
        return usage("--size wants WxH");
      }
    } else if (a == "--samples" && has_value) {
      if (!parse_int(argv[++i], options.samples)) return usage("--samples wants an integer");
    } else if (a == "--animation" && has_value) {
      animation = argv[++i];
    } else if (a == "--time" && has_value) {
      time = std::strtof(argv[++i], nullptr);
    } else if (a == "--framing" && has_value) {
      const std::string_view v = argv[++i];
      using F = render::CameraOptions::Framing;
      if (v == "upper_body") {
        options.camera.framing = F::upper_body;
      } else if (v == "face") {
        options.camera.framing = F::face;
      } else if (v == "full_body") {
        options.camera.framing = F::full_body;
      } else if (v.starts_with("node:")) {
        options.camera.framing = F::node;
        options.camera.node = std::string(v.substr(5));
      } else {
        return usage("unknown --framing");
      }
    } else if (a == "--weight" && has_value) {
      const std::string_view v = argv[++i];
      const std::size_t eq = v.find('=');
      if (eq == std::string_view::npos) return usage("--weight wants NAME=VALUE");
      weights.emplace_back(std::string(v.substr(0, eq)),
                           std::strtof(std::string(v.substr(eq + 1)).c_str(), nullptr));
    } else if (a == "--dump-joints" && has_value) {
      if (!parse_int(argv[++i], dump_skin)) return usage("--dump-joints wants a skin index");
    } else {
      return usage(("unknown or incomplete option " + std::string(a)).c_str());
    }
  }
  auto avatar = render::load_avatar(avatar_path);
  if (!avatar) {
    std::fprintf(stderr, "signcom-render-check: %s\n", avatar.error().to_string().c_str());
    return 1;
  }
  render::AvatarPose pose = render::AvatarPose::rest(*avatar);
  if (!animation.empty()) {
    int index = avatar->find_animation(animation);
    if (index == render::kNone && parse_int(animation, index) &&
        (index < 0 || static_cast<std::size_t>(index) >= avatar->animations.size())) {
      index = render::kNone;
    }
    if (index == render::kNone) {
      std::fprintf(stderr, "signcom-render-check: no animation '%s'\n", animation.c_str());
      return 1;
    }
    render::sample_animation(*avatar, index, time, pose);
  }
  for (const auto& [name, value] : weights) {
    bool found = false;
    for (std::size_t m = 0; m < avatar->meshes.size(); ++m) {
      for (std::size_t t = 0; t < avatar->meshes[m].target_names.size(); ++t) {
        if (avatar->meshes[m].target_names[t] == name) {
          pose.weights[m][t] = value;
          found = true;
        }
      }
    }
    if (!found) std::fprintf(stderr, "signcom-render-check: warning: no morph target '%s'\n", name.c_str());
  }
  if (dump_skin >= 0) {
    if (static_cast<std::size_t>(dump_skin) >= avatar->skins.size()) {
      std::fprintf(stderr, "signcom-render-check: no skin %d\n", dump_skin);
      return 1;
    }
    std::vector<glm::mat4> world(avatar->nodes.size());
    render::world_matrices(*avatar, pose, world);
    const render::Skin& skin = avatar->skins[static_cast<std::size_t>(dump_skin)];
    std::vector<glm::mat4> jm(skin.joints.size());
    render::joint_matrices(*avatar, dump_skin, world, jm);
    for (std::size_t j = 0; j < jm.size(); ++j) {
      std::printf("%s", avatar->nodes[static_cast<std::size_t>(skin.joints[j])].name.c_str());
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) std::printf(" %.7g", static_cast<double>(jm[j][c][r]));
      std::printf("\n");
    }
    if (out.empty()) return 0;
  }
  if (out.empty()) return usage("nothing to do: give --out or --dump-joints");
  platform::DisplayOptions dopt;
  dopt.width = width;
  dopt.height = height;
  auto display = platform::open_display(platform::DisplayKind::headless, dopt);
  if (!display) {
    std::fprintf(stderr, "signcom-render-check: %s\n", display.error().to_string().c_str());
    return 1;
  }
  auto renderer = render::Renderer::create(*avatar, width, height, options);
  if (!renderer) {
    std::fprintf(stderr, "signcom-render-check: %s\n", renderer.error().to_string().c_str());
    return 1;
  }
  renderer->draw(pose, (*display)->framebuffer());
  render::Image image;
  renderer->read_back((*display)->framebuffer(), image);
  if (auto r = render::write_png(out, image); !r) {
    std::fprintf(stderr, "signcom-render-check: %s\n", r.error().to_string().c_str());
    return 1;
  }
  std::printf("%s: %dx%d, %u draw calls, %u active morph targets, %d MSAA samples, %s\n", out.c_str(), width,
              height, renderer->last_frame().draw_calls, renderer->last_frame().active_morph_targets,
              renderer->samples(), (*display)->gl_info().renderer.c_str());
  return 0;
}
