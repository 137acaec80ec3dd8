// The default-pack search of signcom-player (signcom/app/pack_search.h).

#include "signcom/app/pack_search.h"

#include <algorithm>
#include <system_error>

#ifndef SIGNCOM_INSTALL_PREFIX
#define SIGNCOM_INSTALL_PREFIX "/usr/local"
#endif

namespace signcom::app {
namespace {

namespace fs = std::filesystem;

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

void add_once(std::vector<fs::path>& list, fs::path p) {
  p = p.lexically_normal();
  if (std::find(list.begin(), list.end(), p) == list.end()) list.push_back(std::move(p));
}

}  // namespace

PackSearchOrigin pack_search_origin() {
  PackSearchOrigin o;
  std::error_code ec;
  o.executable = fs::read_symlink("/proc/self/exe", ec);
  if (ec) o.executable.clear();
  o.current_dir = fs::current_path(ec);
  if (ec) o.current_dir.clear();
  o.install_prefix = SIGNCOM_INSTALL_PREFIX;
  return o;
}

fs::path find_checkout(const fs::path& from) {
  if (from.empty()) return {};
  for (fs::path d = from.lexically_normal();; d = d.parent_path()) {
    if (is_file(d / "assets/corpus/corpus.toml") && is_file(d / "CMakePresets.json")) return d;
    if (d == d.parent_path() || d.parent_path().empty()) return {};
  }
}

std::vector<fs::path> default_pack_candidates(const PackSearchOrigin& origin) {
  std::vector<fs::path> out;
  const fs::path exe_dir = origin.executable.parent_path();
  if (!exe_dir.empty()) add_once(out, exe_dir.parent_path() / "share/signcom/default.scpk");
  if (!origin.install_prefix.empty()) add_once(out, origin.install_prefix / "share/signcom/default.scpk");
  if (const fs::path c = find_checkout(exe_dir); !c.empty()) add_once(out, c / "build/demo/sample.scpk");
  if (const fs::path c = find_checkout(origin.current_dir); !c.empty())
    add_once(out, c / "build/demo/sample.scpk");
  return out;
}

Result<fs::path> find_default_pack(const PackSearchOrigin& origin) {
  const std::vector<fs::path> candidates = default_pack_candidates(origin);
  for (const fs::path& p : candidates)
    if (is_file(p)) return p;
  std::string looked;
  for (const fs::path& p : candidates) looked += "\n  " + p.string();
  const bool in_checkout =
      !find_checkout(origin.executable.parent_path()).empty() || !find_checkout(origin.current_dir).empty();
  const std::string no_checkout =
      in_checkout ? "" : "; no checkout was found above the executable or the working directory";
  return fail(ErrorCode::not_found, "--pack",
              "no pack given and none found; looked in:" + looked +
                  "\nmake one with `make demo` in the source checkout (it writes build/demo/sample.scpk" +
                  no_checkout + "),\nor with `signcom-dbtool pack MANIFEST.toml -o FILE.scpk`" +
                  " and give it with --pack FILE.scpk");
}

}  // namespace signcom::app
