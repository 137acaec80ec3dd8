#include "image_decode.h"

#include <webp/decode.h>

#include <cstring>

#include "signcom/core/strfmt.h"

namespace signcom::render::detail {
namespace {

// The header alone sets the allocation: refuse more than 8192 x 8192 pixels before allocating.
constexpr std::size_t kMaxWebpPixels = std::size_t{1} << 26;

bool is_webp(const unsigned char* bytes, int size) {
  return size >= 12 && std::memcmp(bytes, "RIFF", 4) == 0 && std::memcmp(bytes + 8, "WEBP", 4) == 0;
}

// Decodes WebP `bytes` into `image` as RGBA8 (libwebp's default, "fancy" chroma upsampling);
// an error message when libwebp refuses them. libwebp's worker thread (options.use_threads) is
// left off: on the 2-core machine it saved no wall time (bench_avatar_load).
std::optional<std::string> decode_webp(tinygltf::Image& image, const unsigned char* bytes, int size) {
  WebPDecoderConfig config;
  if (size <= 0 || WebPInitDecoderConfig(&config) == 0 ||
      WebPGetFeatures(bytes, static_cast<std::size_t>(size), &config.input) != VP8_STATUS_OK ||
      config.input.width <= 0 || config.input.height <= 0) {
    return strfmt("{} bytes are not a WebP image libwebp can read", size);
  }
  if (config.input.has_animation != 0)
    return strfmt("an animated WebP ({} bytes): only still images are read", size);
  const int width = config.input.width;
  const int height = config.input.height;
  if (static_cast<std::size_t>(width) * static_cast<std::size_t>(height) > kMaxWebpPixels) {
    return strfmt("a {}x{} WebP image: more than the {} pixels read", width, height, kMaxWebpPixels);
  }
  const std::size_t row = static_cast<std::size_t>(width) * 4;
  image.image.resize(row * static_cast<std::size_t>(height));
  config.output.colorspace = MODE_RGBA;
  config.output.is_external_memory = 1;
  config.output.u.RGBA.rgba = image.image.data();
  config.output.u.RGBA.stride = static_cast<int>(row);
  config.output.u.RGBA.size = image.image.size();
  const VP8StatusCode status = WebPDecode(bytes, static_cast<std::size_t>(size), &config);
  WebPFreeDecBuffer(&config.output);
  if (status != VP8_STATUS_OK) {
    image.image.clear();
    return strfmt("libwebp could not decode the {}x{} WebP image ({} bytes): status {}", width, height, size,
                  static_cast<int>(status));
  }
  image.width = width;
  image.height = height;
  image.component = 4;
  image.bits = 8;
  image.pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  return std::nullopt;
}

}  // namespace

bool decode_image(tinygltf::Image* image, int image_index, std::string* err, std::string* warn,
                  int want_width, int want_height, const unsigned char* bytes, int size, void* user) {
  auto& state = *static_cast<ImageDecoding*>(user);
  const std::string where = strfmt("{} image {} '{}'", state.source, image_index, image->name);
  if (is_webp(bytes, size) || image->mimeType == "image/webp") {
    if (auto problem = decode_webp(*image, bytes, size)) {
      state.failure = Error{ErrorCode::decode, where, *problem};
      return false;
    }
  } else {
    std::string stb_err;
    if (!tinygltf::LoadImageData(image, image_index, &stb_err, warn, 0, 0, bytes, size, nullptr)) {
      state.failure =
          Error{ErrorCode::decode, where,
                strfmt("{} bytes decode neither as WebP nor with stb_image (PNG, JPEG, ...)", size)};
      if (err != nullptr) *err += stb_err;
      return false;
    }
  }
  if ((want_width > 0 && want_width != image->width) || (want_height > 0 && want_height != image->height)) {
    state.failure = Error{ErrorCode::mismatch, where,
                          strfmt("decodes to {}x{}, the file declares {}x{}", image->width, image->height,
                                 want_width, want_height)};
    return false;
  }
  return true;
}

}  // namespace signcom::render::detail
