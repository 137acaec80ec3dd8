// `verify PACK [--manifest corpus.toml] [--json]`: every checksum, every fragment decoded; with the
// manifest, the error against the sources (rotations in degrees, model-space joint and end-site
// positions and face markers in millimetres).

#include <cmath>
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "args.h"
#include "commands.h"
#include "pack_decode.h"
#include "pack_input.h"
#include "report.h"
#include "signcom/corpus/corpus.h"
#include "signcom/pack/pack_reader.h"

namespace signcom::tool {
namespace {

struct SourceError {
  double rotation_deg = 0.0;
  double position_mm = 0.0;
  double marker_mm = 0.0;
  std::string worst_joint;
};

double angle_deg(const glm::quat& a, const glm::quat& b) {
  const double d = std::min(1.0, std::abs(static_cast<double>(glm::dot(a, b))));
  return 2.0 * std::acos(d) * 180.0 / 3.14159265358979323846;
}

// Compares a decoded sequence with its source take.
void compare(const corpus::Take& take, const DecodedRange& decoded, double mm_per_unit, SourceError& err) {
  const Motion& src = take.motion;
  const Motion& dec = decoded.motion;
  const Skeleton& sk = src.skeleton;
  const std::size_t joints = sk.joint_count();
  std::vector<glm::vec3> a(joints + sk.end_sites.size()), b(a.size());
  const std::uint32_t frames = std::min(src.frame_count, dec.frame_count);
  for (std::uint32_t f = 0; f < frames; ++f) {
    const auto ra = src.frame_rotations(f), rb = dec.frame_rotations(f);
    for (std::size_t j = 0; j < joints; ++j)
      err.rotation_deg = std::max(err.rotation_deg, angle_deg(ra[j], rb[j]));
    model_space_positions(sk, ra, src.frame_translations(f), a);
    model_space_positions(sk, rb, dec.frame_translations(f), b);
    for (std::size_t i = 0; i < a.size(); ++i) {
      const double e = glm::length(glm::dvec3(a[i] - b[i])) * mm_per_unit;
      if (e > err.position_mm) {
        err.position_mm = e;
        err.worst_joint = i < joints ? sk.names[i] : sk.names[sk.end_sites[i - joints].parent] + " end site";
      }
    }
  }
  if (take.markers && !take.face_markers.empty()) {
    const MarkerSet grid = markers_on_motion_grid(take);
    const MarkerSet& dm = decoded.markers;
    const std::size_t n = std::min(grid.positions.size(), dm.positions.size());
    for (std::size_t i = 0; i < n; ++i)
      if (grid.valid[i] && dm.valid[i])
        err.marker_mm = std::max(err.marker_mm,
                                 static_cast<double>(glm::length(grid.positions[i] - dm.positions[i])) *
                                     take.marker_mm_per_unit);  // markers have their own unit
  }
}

// The pose solver's fit of one take solved from keypoints (docs/pose-import.md, "Fit").
nlohmann::json fit_json(const corpus::Take& take) {
  auto stats = [](const posesolve::ErrorStats& e) {
    return nlohmann::json{{"median", e.median}, {"p95", e.p95}, {"max", e.max}, {"count", e.count}};
  };
  const posesolve::FitReport& f = *take.fit;
  return {{"take", take.name},
          {"source", take.source},
          {"frames", f.frames},
          {"flagged_frames", f.flagged_frames},
          {"upper_arm_deg", stats(f.upper_arm)},
          {"forearm_deg", stats(f.forearm)},
          {"palm_deg", stats(f.palm)},
          {"phalanx_deg", stats(f.phalanx)},
          {"fingertip_hand_length", stats(f.fingertip)},
          {"finger_joints", f.finger_joints},
          {"finger_joints_at_limit", f.finger_joints_at_limit}};
}
}  // namespace

int cmd_verify(const Argv& argv) {
  auto args = Args::parse(argv, {"json"}, {"manifest"});
  if (!args) return print_error(args.error()), 2;
  if (args->positionals().size() != 1) return usage_error("verify", "PACK [--manifest corpus.toml] [--json]");
  const bool as_json = args->has("json");

  nlohmann::json errors = nlohmann::json::array();
  nlohmann::json fits = nlohmann::json::array();
  std::size_t fragments_checked = 0;
  SourceError err;
  bool measured = false;

  auto reader = pack::PackReader::open(args->positionals()[0]);
  if (!reader) {
    errors.push_back({{"where", reader.error().where},
                      {"what", reader.error().message},
                      {"code", std::string(to_string(reader.error().code))}});
  } else {
    fragments_checked = reader->fragments().size();
    for (const pack::VerifyIssue& issue : reader->verify())
      errors.push_back(
          {{"where", issue.where}, {"what", issue.what}, {"code", std::string(to_string(issue.code))}});
    if (const auto manifest_path = args->value("manifest"); manifest_path && errors.empty()) {
      auto manifest = corpus::load_manifest(*manifest_path);
      auto corpus = manifest ? corpus::load_corpus(*manifest) : std::unexpected(manifest.error());
      if (!corpus) {
        errors.push_back({{"where", corpus.error().where},
                          {"what", corpus.error().message},
                          {"code", std::string(to_string(corpus.error().code))}});
      } else {
        const double mm = millimetres_per_unit(corpus->manifest.unit);
        for (const corpus::Take& take : corpus->takes) {
          if (take.fit) fits.push_back(fit_json(take));
          const auto s = reader->find_sequence(take.name);
          if (!s) {
            errors.push_back({{"where", "sequence '" + take.name + "'"},
                              {"what", "the manifest's take is missing from the pack"},
                              {"code", "not_found"}});
            continue;
          }
          if (reader->sequences()[*s].frame_count != take.motion.frame_count) {
            errors.push_back(
                {{"where", "sequence '" + take.name + "'"},
                 {"what", "frame count " + std::to_string(reader->sequences()[*s].frame_count) +
                              " differs from the source's " + std::to_string(take.motion.frame_count)},
                 {"code", "mismatch"}});
            continue;
          }
          auto decoded = decode_range(*reader, *s, 0, take.motion.frame_count);
          if (!decoded) {
            errors.push_back({{"where", decoded.error().where},
                              {"what", decoded.error().message},
                              {"code", std::string(to_string(decoded.error().code))}});
            continue;
          }
          compare(take, *decoded, mm, err);
          measured = true;
        }
      }
    }
  }

  const bool ok = errors.empty();
  if (as_json) {
    nlohmann::json j = {{"ok", ok}, {"fragments_checked", fragments_checked}, {"errors", errors}};
    if (!fits.empty()) j["pose_fit"] = fits;
    if (measured) {
      j["max_rotation_error_deg"] = err.rotation_deg;
      j["max_position_error_mm"] = err.position_mm;
      j["max_marker_error_mm"] = err.marker_mm;
      j["worst_joint"] = err.worst_joint;
    }
    std::cout << j.dump(2) << "\n";
  } else {
    for (const auto& e : errors)
      std::printf("error: %s: %s\n", e["where"].get<std::string>().c_str(),
                  e["what"].get<std::string>().c_str());
    std::printf("%s: %zu fragments checked, %zu error%s\n", ok ? "ok" : "FAILED", fragments_checked,
                errors.size(), errors.size() == 1 ? "" : "s");
    if (!fits.empty()) {
      std::printf(
          "pose solver fit (bone directions, deg: median / p95; fingertips, %% of hand length; "
          "finger joints the signer bent 12 deg or more past their limits, %%):\n");
      std::printf("  %-28s %6s %6s %13s %13s %13s %13s %13s %8s\n", "take", "frames", "flagd", "upper arm",
                  "forearm", "palm", "phalanx", "fingertip", "at limit");
      for (const auto& f : fits) {
        auto pair = [&](const char* k, double scale) {
          const auto& e = f[k];
          if (e["count"].get<std::uint32_t>() == 0) return std::string("            -");
          char b[32];
          std::snprintf(b, sizeof b, "%6.1f /%6.1f", e["median"].get<double>() * scale,
                        e["p95"].get<double>() * scale);
          return std::string(b);
        };
        const auto joints = f["finger_joints"].get<std::uint64_t>();
        char at_limit[16] = "       -";
        if (joints > 0)
          std::snprintf(at_limit, sizeof at_limit, "%8.1f",
                        100.0 * static_cast<double>(f["finger_joints_at_limit"].get<std::uint64_t>()) /
                            static_cast<double>(joints));
        std::printf("  %-28s %6u %6u %s %s %s %s %s %s\n", f["take"].get<std::string>().c_str(),
                    f["frames"].get<std::uint32_t>(), f["flagged_frames"].get<std::uint32_t>(),
                    pair("upper_arm_deg", 1).c_str(), pair("forearm_deg", 1).c_str(),
                    pair("palm_deg", 1).c_str(), pair("phalanx_deg", 1).c_str(),
                    pair("fingertip_hand_length", 100).c_str(), at_limit);
      }
    }
    if (measured)
      std::printf(
          "against the sources: max rotation error %.4f deg, max joint position error %.4f mm (%s), "
          "max face marker error %.4f mm\n",
          err.rotation_deg, err.position_mm, err.worst_joint.c_str(), err.marker_mm);
  }
  return ok ? 0 : 1;
}

}  // namespace signcom::tool
