// `info PACK [--json]`: sections, counts, sizes, compression ratios, padding.

#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "args.h"
#include "commands.h"
#include "report.h"
#include "signcom/index/gloss_index.h"
#include "signcom/pack/pack_reader.h"

namespace signcom::tool {
namespace {

// Raw float32 sizes of a sequence, as the packer counts them: per frame 12 bytes of root position and
// 16 per joint (motion), 12 per face marker (face).
std::uint64_t raw_motion_bytes(const pack::PackReader& r, const pack::SequenceInfo& s) {
  return std::uint64_t{s.frame_count} * (12 + 16 * r.skeleton().joint_count());
}
std::uint64_t raw_face_bytes(const pack::SequenceInfo& s) {
  return std::uint64_t{s.frame_count} * 12 * s.marker_labels.size();
}
// The baseline codec comparisons use (ACL's, ozz-animation's): per frame and joint a float32
// quaternion and a float32 translation, 28 bytes.
std::uint64_t raw28_bytes(const pack::PackReader& r, const pack::SequenceInfo& s) {
  return std::uint64_t{s.frame_count} * r.skeleton().joint_count() * 28;
}

double ratio(std::uint64_t raw, std::uint64_t packed) {
  return packed ? static_cast<double>(raw) / static_cast<double>(packed) : 0.0;
}

}  // namespace

int cmd_info(const Argv& argv) {
  auto args = Args::parse(argv, {"json"}, {});
  if (!args) return print_error(args.error()), 2;
  if (args->positionals().size() != 1) return usage_error("info", "PACK [--json]");
  auto reader = pack::PackReader::open(args->positionals()[0]);
  if (!reader) return print_error(reader.error()), 1;
  auto index = index::GlossIndex::parse(reader->index_section());
  if (!index) return print_error(index.error()), 1;

  std::uint64_t raw_motion = 0, raw_face = 0, raw28 = 0, packed_motion = 0, packed_face = 0;
  nlohmann::json sequences = nlohmann::json::array();
  for (std::uint32_t s = 0; s < reader->sequences().size(); ++s) {
    const pack::SequenceInfo& seq = reader->sequences()[s];
    raw_motion += raw_motion_bytes(*reader, seq);
    raw_face += raw_face_bytes(seq);
    raw28 += raw28_bytes(*reader, seq);
    nlohmann::json parts = nlohmann::json::array();
    for (int p = 0; p < kBodyPartCount; ++p) {
      const auto part = static_cast<BodyPart>(p);
      const auto table = reader->fragments(s, part);
      if (table.empty()) continue;
      nlohmann::json frags = nlohmann::json::array();
      for (const pack::FragmentInfo& f : table) {
        (part == BodyPart::Face ? packed_face : packed_motion) += f.size;
        frags.push_back({{"offset", f.offset},
                         {"size", f.size},
                         {"first_frame", f.first_frame},
                         {"frames", f.frame_count}});
      }
      parts.push_back({{"part", std::string(to_string(part))}, {"fragments", frags}});
    }
    sequences.push_back({{"name", seq.name},
                         {"frames", seq.frame_count},
                         {"rate", seq.rate},
                         {"markers", seq.marker_labels.size()},
                         {"parts", parts}});
  }
  nlohmann::json sections = nlohmann::json::array();
  for (const pack::SectionInfo& sec : reader->sections())
    sections.push_back({{"name", std::string(pack::format::section_name(sec.id))},
                        {"offset", sec.offset},
                        {"size", sec.size}});
  const std::uint64_t raw = raw_motion + raw_face, packed = packed_motion + packed_face;
  const std::uint64_t file_bytes = reader->bytes().size();
  // Everything before the fragments section is metadata; the section's bytes that no payload holds
  // are padding.
  const pack::SectionInfo& frag_section =
      reader->sections()[pack::format::section_index(pack::format::SectionId::fragments)];
  const std::uint64_t metadata = frag_section.offset;
  const std::uint64_t padding = frag_section.size - packed;
  const double padding_percent =
      file_bytes ? 100.0 * static_cast<double>(padding) / static_cast<double>(file_bytes) : 0.0;

  if (args->has("json")) {
    nlohmann::json j = {{"format_version", reader->format_version()},
                        {"page_size", reader->page_size()},
                        {"unit", std::string(reader->unit())},
                        {"joints", reader->skeleton().joint_count()},
                        {"fragment_frames", reader->fragment_frames()},
                        {"raw_bytes", raw},
                        {"packed_bytes", packed},
                        {"padding_bytes", padding},
                        {"padding_percent", padding_percent},
                        {"metadata_bytes", metadata},
                        {"file_bytes", file_bytes},
                        {"compression_ratio", ratio(raw, packed)},
                        {"file_ratio", ratio(raw, file_bytes)},
                        {"raw28_bytes", raw28},
                        {"raw28_motion_ratio", ratio(raw28, packed_motion)},
                        {"raw28_file_ratio", ratio(raw28, file_bytes)},
                        {"blocks", reader->blocks().size()},
                        {"motion",
                         {{"raw_bytes", raw_motion},
                          {"packed_bytes", packed_motion},
                          {"compression_ratio", ratio(raw_motion, packed_motion)}}},
                        {"face",
                         {{"raw_bytes", raw_face},
                          {"packed_bytes", packed_face},
                          {"compression_ratio", ratio(raw_face, packed_face)}}},
                        {"glosses", index->gloss_count()},
                        {"motion_ids", index->motion_count()},
                        {"fragments", reader->fragments().size()},
                        {"sections", sections},
                        {"sequences", sequences}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("pack format %u, page %u B, %zu joints (%s), %u frames per fragment\n",
              reader->format_version(), reader->page_size(), reader->skeleton().joint_count(),
              std::string(reader->unit()).c_str(), reader->fragment_frames());
  std::printf("%zu glosses, %zu MotionIDs, %zu sequences, %zu fragments\n", index->gloss_count(),
              index->motion_count(), reader->sequences().size(), reader->fragments().size());
  std::printf("motion: raw %llu B (float32 root position + quaternion per joint), packed %llu B (%.1f:1)\n",
              static_cast<unsigned long long>(raw_motion), static_cast<unsigned long long>(packed_motion),
              ratio(raw_motion, packed_motion));
  std::printf(
      "motion against raw28 (float32 quaternion + translation per joint, %llu B): %.1f:1 payload, "
      "%.1f:1 file\n",
      static_cast<unsigned long long>(raw28), ratio(raw28, packed_motion), ratio(raw28, file_bytes));
  std::printf("face markers: raw %llu B, packed %llu B (%.1f:1)\n", static_cast<unsigned long long>(raw_face),
              static_cast<unsigned long long>(packed_face), ratio(raw_face, packed_face));
  std::printf(
      "all: raw %llu B, payload %llu B (%.1f:1), padding %llu B (%.1f%% of the file), metadata %llu B, "
      "file %llu B (%.1f:1)\n",
      static_cast<unsigned long long>(raw), static_cast<unsigned long long>(packed), ratio(raw, packed),
      static_cast<unsigned long long>(padding), padding_percent, static_cast<unsigned long long>(metadata),
      static_cast<unsigned long long>(file_bytes), ratio(raw, file_bytes));
  for (const pack::SequenceInfo& seq : reader->sequences())
    std::printf("  %-20s %6u frames at %.0f Hz, %zu face markers\n", seq.name.c_str(), seq.frame_count,
                seq.rate, seq.marker_labels.size());
  return 0;
}

}  // namespace signcom::tool
