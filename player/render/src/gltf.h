#pragma once
// tinygltf for this library, under a private namespace name. Debian's libdraco.so exports its own
// bundled tinygltf (another version, another struct layout) under the same symbol names as
// libtinygltf.so; in a program that links both (the player links pack -> draco), whichever library
// the dynamic linker meets first would serve calls compiled against the other's header, and
// corrupt memory. So this library compiles Debian's tiny_gltf.h implementation itself
// (tinygltf_impl.cpp) as namespace signcom_render_tinygltf: no symbol can clash.
// Include this header instead of <tiny_gltf.h> everywhere in player/render.

#define tinygltf signcom_render_tinygltf
#include <tiny_gltf.h>
