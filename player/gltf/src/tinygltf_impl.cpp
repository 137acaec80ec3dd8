// The one tinygltf implementation of the project, in namespace signcom_tinygltf (see
// include/signcom/gltf/tiny_gltf.h for why). stb_image / stb_image_write come from Debian's libstb.
#define TINYGLTF_IMPLEMENTATION
#include "signcom/gltf/tiny_gltf.h"
