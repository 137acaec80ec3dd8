#pragma once
// tinygltf under a private namespace name. Include this header instead of <tiny_gltf.h>
// everywhere, and link signcom::gltf instead of libtinygltf (TinyGLTF::TinyGLTF).
//
// Why: Debian's libdraco.so exports its own bundled copy of tinygltf (another version, another
// struct layout) under the same `tinygltf::` symbol names as Debian's libtinygltf.so. In a program
// that links both (signcom-dbtool and the player link draco through signcom::pack and
// signcom::packer), whichever library the dynamic linker meets first serves every `tinygltf::` call,
// including calls compiled against the other library's header, and memory is corrupted. So
// signcom::gltf compiles Debian's tiny_gltf.h implementation itself (src/tinygltf_impl.cpp) with
// `tinygltf` renamed to `signcom_tinygltf`: no symbol of ours can bind to draco's copy. Code keeps
// writing `tinygltf::Model` etc.; the macro below renames it. The ctest
// NoTinygltfSymbolsImported checks that the built programs import no `tinygltf::` symbol.

#ifdef TINY_GLTF_H_
#error \
    "<tiny_gltf.h> was included before <signcom/gltf/tiny_gltf.h>: its declarations are in namespace tinygltf, which clashes with libdraco's copy; include only <signcom/gltf/tiny_gltf.h>"
#endif

#define tinygltf signcom_tinygltf
#include <tiny_gltf.h>
