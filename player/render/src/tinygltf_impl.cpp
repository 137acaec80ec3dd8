// The tinygltf implementation used by signcom::render (see gltf.h for why it is compiled here).
// stb_image / stb_image_write come from Debian's libstb.
#define TINYGLTF_IMPLEMENTATION
#include "gltf.h"
