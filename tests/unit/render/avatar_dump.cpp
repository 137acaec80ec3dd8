// render_avatar_dump: writes what signcom::render::load_avatar made of a file, for the Python
// oracle (avatar_oracle.py) to compare with its own reading of the same file.
//
//   render_avatar_dump FILE.glb OUT_DIR
//
// OUT_DIR/manifest.txt has one line per mesh, primitive, material and image:
//   mesh M NAME primitives P targets T
//   primitive M P vertices V indices I material K
//   material K NAME base_color_image B normal_image N normal_scale S uv_offset X Y uv_scale X Y uv_rotation R
//   image I WIDTH HEIGHT srgb 0|1
//   channel A C node GLTF_NODE path translation|rotation|scale|weights keys K components N
// and raw little-endian arrays beside it: mM_pP_{positions,normals,uvs,morph_positions,morph_normals}.f32,
// mM_pP_indices.u32, imageI.rgba and aA_cC_{times,values}.f32. Exit status 1 (and the error on stderr) when
// loading fails.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "signcom/render/avatar.h"

namespace {

template <class T>
bool write_raw(const std::filesystem::path& file, const std::vector<T>& values) {
  std::ofstream out(file, std::ios::binary);
  out.write(reinterpret_cast<const char*>(values.data()),
            static_cast<std::streamsize>(values.size() * sizeof(T)));
  return static_cast<bool>(out);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace signcom::render;
  if (argc != 3) {
    std::fprintf(stderr, "usage: render_avatar_dump FILE.glb OUT_DIR\n");
    return 2;
  }
  auto avatar = load_avatar(argv[1]);
  if (!avatar) {
    std::fprintf(stderr, "render_avatar_dump: %s\n", avatar.error().to_string().c_str());
    return 1;
  }
  const std::filesystem::path dir = argv[2];
  std::filesystem::create_directories(dir);
  std::ofstream manifest(dir / "manifest.txt");
  bool ok = true;
  for (std::size_t m = 0; m < avatar->meshes.size(); ++m) {
    const Mesh& mesh = avatar->meshes[m];
    manifest << "mesh " << m << ' ' << mesh.name << " primitives " << mesh.primitives.size() << " targets "
             << mesh.target_count() << '\n';
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
      const Primitive& prim = mesh.primitives[p];
      manifest << "primitive " << m << ' ' << p << " vertices " << prim.vertex_count() << " indices "
               << prim.indices.size() << " material " << prim.material << '\n';
      const std::string stem = "m" + std::to_string(m) + "_p" + std::to_string(p) + "_";
      ok = ok && write_raw(dir / (stem + "positions.f32"), prim.positions) &&
           write_raw(dir / (stem + "normals.f32"), prim.normals) &&
           write_raw(dir / (stem + "uvs.f32"), prim.uvs) &&
           write_raw(dir / (stem + "indices.u32"), prim.indices) &&
           write_raw(dir / (stem + "morph_positions.f32"), prim.morph_positions) &&
           write_raw(dir / (stem + "morph_normals.f32"), prim.morph_normals);
    }
  }
  for (std::size_t k = 0; k < avatar->materials.size(); ++k) {
    const Material& mat = avatar->materials[k];
    manifest << "material " << k << ' ' << mat.name << " base_color_image " << mat.base_color_image
             << " normal_image " << mat.normal_image << " normal_scale " << mat.normal_scale << " uv_offset "
             << mat.base_uv_offset.x << ' ' << mat.base_uv_offset.y << " uv_scale " << mat.base_uv_scale.x
             << ' ' << mat.base_uv_scale.y << " uv_rotation " << mat.base_uv_rotation << '\n';
  }
  for (std::size_t i = 0; i < avatar->images.size(); ++i) {
    const ImageRgba8& img = avatar->images[i];
    manifest << "image " << i << ' ' << img.width << ' ' << img.height << " srgb " << (img.srgb ? 1 : 0)
             << '\n';
    ok = ok && write_raw(dir / ("image" + std::to_string(i) + ".rgba"), img.pixels);
  }
  static constexpr const char* kPaths[] = {"translation", "rotation", "scale", "weights"};
  for (std::size_t a = 0; a < avatar->animations.size(); ++a) {
    for (std::size_t c = 0; c < avatar->animations[a].channels.size(); ++c) {
      const AnimationChannel& ch = avatar->animations[a].channels[c];
      manifest << "channel " << a << ' ' << c << " node "
               << avatar->nodes[static_cast<std::size_t>(ch.node)].gltf_index << " path "
               << kPaths[static_cast<int>(ch.path)] << " keys " << ch.times.size() << " components "
               << ch.components << '\n';
      const std::string stem = "a" + std::to_string(a) + "_c" + std::to_string(c) + "_";
      ok = ok && write_raw(dir / (stem + "times.f32"), ch.times) &&
           write_raw(dir / (stem + "values.f32"), ch.values);
    }
  }
  if (!ok || !manifest) {
    std::fprintf(stderr, "render_avatar_dump: cannot write into %s\n", dir.string().c_str());
    return 1;
  }
  return 0;
}
