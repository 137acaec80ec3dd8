// `inspect FILE [--json] [--frame N]`: what one BVH, C3D, EAF or pose-format (.pose) file holds.

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "args.h"
#include "commands.h"
#include "report.h"
#include "signcom/import/bvh.h"
#include "signcom/import/c3d.h"
#include "signcom/import/eaf.h"
#include "signcom/import/pose.h"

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

// Per-component means over every frame and person of a pose-format file, of the values as stored
// (points pose-format masks, confidence 0, included), so an independent reader can check them.
struct PoseComponentStats {
  double confidence = 0.0;
  double coords[3] = {0.0, 0.0, 0.0};
};

PoseComponentStats pose_component_stats(const import::PoseFile& pose, const import::PoseComponent& c) {
  PoseComponentStats s;
  const std::size_t n = std::size_t{pose.frame_count} * pose.people_count * c.points.size();
  if (n == 0) return s;
  for (std::uint32_t f = 0; f < pose.frame_count; ++f) {
    for (std::uint32_t p = 0; p < pose.people_count; ++p) {
      for (std::uint32_t k = c.first_point; k < c.first_point + c.points.size(); ++k) {
        const glm::vec3 v = pose.point(f, p, k);
        for (std::uint32_t d = 0; d < pose.dims; ++d) {
          s.coords[d] += static_cast<double>(v[static_cast<int>(d)]);
        }
        s.confidence += static_cast<double>(pose.point_confidence(f, p, k));
      }
    }
  }
  s.confidence /= static_cast<double>(n);
  for (double& v : s.coords) v /= static_cast<double>(n);
  return s;
}

int inspect_pose(const std::filesystem::path& path, bool as_json, std::optional<long long> frame) {
  auto pose = import::read_pose_file(path);
  if (!pose) return print_error(pose.error()), 1;
  if (frame && *frame >= pose->frame_count) {
    print_error({ErrorCode::out_of_bounds, path.string(),
                 "--frame " + std::to_string(*frame) + ": the file has " + std::to_string(pose->frame_count) +
                     " frames"});
    return 2;
  }
  // The stored version is a float32 (0.1f); print it as the decimal pose-format writes.
  const double version = pose->version < 0.15f ? 0.1 : 0.2;
  if (as_json) {
    json components = json::array();
    for (const auto& c : pose->components) {
      const PoseComponentStats s = pose_component_stats(*pose, c);
      json limbs = json::array();
      for (const auto& l : c.limbs) limbs.push_back({l.from, l.to});
      json jc = {{"name", c.name},
                 {"format", c.format},
                 {"points", c.points.size()},
                 {"point_names", c.points},
                 {"limbs", limbs},
                 {"colors", c.colors.size()},
                 {"mean_confidence", s.confidence},
                 {"mean", std::vector<double>(s.coords, s.coords + pose->dims)}};
      if (frame) {
        // [person][point] -> [x, y, (z,) confidence] of the requested frame.
        json people = json::array();
        const auto f = static_cast<std::uint32_t>(*frame);
        for (std::uint32_t p = 0; p < pose->people_count; ++p) {
          json pts = json::array();
          for (std::uint32_t k = c.first_point; k < c.first_point + c.points.size(); ++k) {
            const glm::vec3 v = pose->point(f, p, k);
            json pt = json::array();
            for (std::uint32_t d = 0; d < pose->dims; ++d) pt.push_back(v[static_cast<int>(d)]);
            pt.push_back(pose->point_confidence(f, p, k));
            pts.push_back(pt);
          }
          people.push_back(pts);
        }
        jc["frame_points"] = people;
      }
      components.push_back(jc);
    }
    json j = {{"format", "pose"},
              {"version", version},
              {"width", pose->width},
              {"height", pose->height},
              {"depth", pose->depth},
              {"fps", pose->fps},
              {"frames", pose->frame_count},
              {"people", pose->people_count},
              {"points", pose->point_count},
              {"dims", pose->dims},
              {"components", components}};
    if (frame) j["frame"] = *frame;
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("%s: pose-format %.1f, %ux%ux%u, %u frames at %g fps, %u %s, %u points of %u dimensions\n",
                path.string().c_str(), version, pose->width, pose->height, pose->depth, pose->frame_count,
                static_cast<double>(pose->fps), pose->people_count,
                pose->people_count == 1 ? "person" : "people", pose->point_count, pose->dims);
    for (const auto& c : pose->components) {
      const PoseComponentStats s = pose_component_stats(*pose, c);
      std::printf("  %-24s %-5s %4zu points %4zu limbs  mean confidence %.4f\n", c.name.c_str(),
                  c.format.c_str(), c.points.size(), c.limbs.size(), s.confidence);
    }
    if (frame) {
      const auto f = static_cast<std::uint32_t>(*frame);
      std::printf("frame %u:\n", f);
      for (std::uint32_t p = 0; p < pose->people_count; ++p) {
        for (const auto& c : pose->components) {
          for (std::uint32_t i = 0; i < c.points.size(); ++i) {
            const glm::vec3 v = pose->point(f, p, c.first_point + i);
            std::printf("  %u %s %s %g %g %g %g\n", p, c.name.c_str(), c.points[i].c_str(),
                        static_cast<double>(v.x), static_cast<double>(v.y), static_cast<double>(v.z),
                        static_cast<double>(pose->point_confidence(f, p, c.first_point + i)));
          }
        }
      }
    }
  }
  return 0;
}

}  // namespace

int cmd_inspect(const Argv& argv) {
  constexpr const char* kUsage = "FILE.{bvh,c3d,eaf,pose} [--json] [--frame N (.pose)]";
  auto args = Args::parse(argv, {"json"}, {"frame"});
  if (!args) return print_error(args.error()), 2;
  if (args->positionals().size() != 1) return usage_error("inspect", kUsage);
  const std::filesystem::path path = args->positionals()[0];
  const bool as_json = args->has("json");
  const std::string ext = lower_extension(path);
  auto frame = args->integer("frame", 0, 0xffffffffLL);
  if (!frame) return print_error(frame.error()), 2;
  if (*frame && ext != ".pose") return usage_error("inspect", kUsage);
  if (ext == ".bvh") return inspect_bvh(path, as_json);
  if (ext == ".c3d") return inspect_c3d(path, as_json);
  if (ext == ".eaf") return inspect_eaf(path, as_json);
  if (ext == ".pose") return inspect_pose(path, as_json, *frame);
  print_error({ErrorCode::unsupported, path.string(),
               "expected a .bvh, .c3d, .eaf or .pose file, found '" + ext + "'"});
  return 2;
}

}  // namespace signcom::tool
