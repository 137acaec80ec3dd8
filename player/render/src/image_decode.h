#pragma once
// The image decoder tinygltf calls for each image of a file (TinyGLTF::SetImageLoader): WebP
// (EXT_texture_webp) with Debian's libwebp, every other format with tinygltf's own stb_image
// loader. Decoded images are 8-bit RGBA (16-bit PNGs stay 16-bit, as stb gives them).
//
// Decoding is synchronous, in the callback: decoding the WebP images on a worker thread while the
// meshes load was tried and made bench_avatar_load slower on the 2-core machine (the two threads'
// page faults contend; total CPU time grew by a third).

#include <signcom/gltf/tiny_gltf.h>

#include <optional>
#include <string>

#include "signcom/core/error.h"

namespace signcom::render::detail {

// What the decoder found, kept across the images of one load (the loader's user pointer). The
// first failure stops tinygltf's parse; `failure` then names the image (source image N 'name').
struct ImageDecoding {
  std::string source;  // the file's name, for messages
  std::optional<Error> failure;
};

// tinygltf::LoadImageDataFunction; `user` is an ImageDecoding. Bytes that start as a WebP file
// ("RIFF....WEBP"), or an image whose mimeType is image/webp, go to libwebp; all else to stb.
// Returns false and sets ImageDecoding::failure when the bytes do not decode (ErrorCode::decode;
// WebP images over 8192 x 8192 pixels are refused before allocating) or the size differs from
// the width/height the file declares (ErrorCode::mismatch).
bool decode_image(tinygltf::Image* image, int image_index, std::string* err, std::string* warn,
                  int want_width, int want_height, const unsigned char* bytes, int size, void* user);

}  // namespace signcom::render::detail
