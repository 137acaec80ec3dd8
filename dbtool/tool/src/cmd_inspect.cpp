// `inspect FILE [--json]`: what one BVH, C3D or EAF file holds.

#include <cstdio>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "args.h"
#include "commands.h"
#include "report.h"
#include "signcom/import/bvh.h"
#include "signcom/import/c3d.h"
#include "signcom/import/eaf.h"

namespace signcom::tool {
namespace {

using nlohmann::json;

std::string lower_extension(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

int inspect_bvh(const std::filesystem::path& path, bool as_json) {
  auto bvh = import::read_bvh_file(path);
  if (!bvh) return print_error(bvh.error()), 1;
  const Motion& m = bvh->motion;
  if (as_json) {
    json j = {{"format", "bvh"},
              {"joints", m.joint_count()},
              {"end_sites", m.skeleton.end_sites.size()},
              {"frames", m.frame_count},
              {"frames_announced", bvh->frames_announced},
              {"truncated", bvh->truncated},
              {"frame_time", m.frame_time}};
    json names = json::array();
    for (const auto& n : m.skeleton.names) names.push_back(n);
    j["joint_names"] = names;
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("%s: BVH, %zu joints (+%zu end sites), %u frames at %.6f s (%.2f fps)%s\n",
                path.string().c_str(), m.joint_count(), m.skeleton.end_sites.size(), m.frame_count,
                m.frame_time, m.frame_time > 0 ? 1.0 / m.frame_time : 0.0,
                bvh->truncated ? " (truncated: fewer frames than announced)" : "");
  }
  return 0;
}

int inspect_c3d(const std::filesystem::path& path, bool as_json) {
  auto c3d = import::read_c3d_file(path);
  if (!c3d) return print_error(c3d.error()), 1;
  const MarkerSet& m = c3d->markers;
  std::size_t invalid = 0;
  for (std::uint8_t v : m.valid) invalid += v == 0;
  if (as_json) {
    json j = {{"format", "c3d"},
              {"points", m.marker_count()},
              {"frames", m.frame_count},
              {"rate", m.rate},
              {"processor", std::string(import::to_string(c3d->processor))},
              {"storage", c3d->real_storage ? "real" : "int"},
              {"scale", c3d->scale},
              {"units", c3d->units},
              {"invalid_samples", invalid},
              {"labels", m.labels}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("%s: C3D (%s, %s), %zu points, %u frames at %.2f Hz, %zu invalid samples\n",
                path.string().c_str(), std::string(import::to_string(c3d->processor)).c_str(),
                c3d->real_storage ? "REAL" : "INT", m.marker_count(), m.frame_count, m.rate, invalid);
  }
  return 0;
}

int inspect_eaf(const std::filesystem::path& path, bool as_json) {
  auto eaf = import::read_eaf_file(path);
  if (!eaf) return print_error(eaf.error()), 1;
  if (as_json) {
    json tiers = json::array();
    for (const auto& t : eaf->tiers)
      tiers.push_back({{"id", t.id},
                       {"annotations", t.annotations.size()},
                       {"linguistic_type", t.linguistic_type},
                       {"parent", t.parent},
                       {"participant", t.participant}});
    json j = {{"format", "eaf"},
              {"version", eaf->version},
              {"tiers", tiers},
              {"annotations", eaf->annotation_count()}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("%s: EAF %s, %zu tiers, %zu annotations\n", path.string().c_str(), eaf->version.c_str(),
                eaf->tiers.size(), eaf->annotation_count());
    for (const auto& t : eaf->tiers)
      std::printf("  %-32s %5zu annotations%s%s\n", t.id.c_str(), t.annotations.size(),
                  t.parent.empty() ? "" : "  parent: ", t.parent.c_str());
  }
  return 0;
}

}  // namespace

int cmd_inspect(const Argv& argv) {
  auto args = Args::parse(argv, {"json"}, {});
  if (!args) return print_error(args.error()), 2;
  if (args->positionals().size() != 1) return usage_error("inspect", "FILE.{bvh,c3d,eaf} [--json]");
  const std::filesystem::path path = args->positionals()[0];
  const bool as_json = args->has("json");
  const std::string ext = lower_extension(path);
  if (ext == ".bvh") return inspect_bvh(path, as_json);
  if (ext == ".c3d") return inspect_c3d(path, as_json);
  if (ext == ".eaf") return inspect_eaf(path, as_json);
  print_error({ErrorCode::unsupported, path.string(), "expected a .bvh, .c3d or .eaf file, found '" + ext + "'"});
  return 2;
}

}  // namespace signcom::tool
