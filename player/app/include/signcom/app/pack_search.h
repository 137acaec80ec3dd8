#pragma once
// Where signcom-player looks for a pack when neither --pack nor [pack] path gives one
// (docs/player.md): the installed default pack first, then the sample pack that `make demo` writes
// into a source checkout (build/demo/sample.scpk).

#include <filesystem>
#include <vector>

#include "signcom/core/error.h"

namespace signcom::app {

// What the search starts from. The player fills it from the process (pack_search_origin()); tests
// give their own folders.
struct PackSearchOrigin {
  std::filesystem::path executable;      // absolute path of the running signcom-player
  std::filesystem::path current_dir;     // the working directory
  std::filesystem::path install_prefix;  // CMAKE_INSTALL_PREFIX the build was configured with
};

// The running executable (/proc/self/exe), the working directory and the configured install prefix.
PackSearchOrigin pack_search_origin();

// The nearest folder at or above `from` that holds the project's source tree (assets/corpus/
// corpus.toml and CMakePresets.json); empty when there is none.
std::filesystem::path find_checkout(const std::filesystem::path& from);

// The paths searched, in this order, each once:
//   1. <executable's folder>/../share/signcom/default.scpk   (an installed tree, the Debian package)
//   2. <install prefix>/share/signcom/default.scpk
//   3. <checkout above the executable>/build/demo/sample.scpk (a build inside a checkout)
//   4. <checkout at or above the working directory>/build/demo/sample.scpk
// 3 and 4 are left out when there is no checkout there.
std::vector<std::filesystem::path> default_pack_candidates(const PackSearchOrigin& origin);

// The first candidate that is a regular file. Error not_found (where = "--pack") otherwise: the
// message lists every path searched and says how to make a pack (`make demo`, signcom-dbtool pack).
Result<std::filesystem::path> find_default_pack(const PackSearchOrigin& origin);

}  // namespace signcom::app
