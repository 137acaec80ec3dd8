// `export PACK (--motion ID | --gloss G[#k]) -o out.bvh`: a MotionID's frames decoded back to BVH.
// G#k is the k-th instance of G in query order, counting from 0 (G alone is G#0).

#include <charconv>
#include <cstdio>
#include <fstream>

#include "args.h"
#include "commands.h"
#include "pack_decode.h"
#include "report.h"
#include "signcom/import/bvh.h"
#include "signcom/index/gloss_index.h"
#include "signcom/pack/pack_reader.h"

namespace signcom::tool {
namespace {

Result<std::uint32_t> parse_number(std::string_view s, std::string_view where) {
  std::uint32_t n = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), n);
  if (ec != std::errc{} || ptr != s.data() + s.size() || s.empty())
    return fail(ErrorCode::bad_value, std::string(where),
                "expected a non-negative integer, found '" + std::string(s) + "'");
  return n;
}

Result<index::MotionId> select_motion(const index::GlossIndex& idx, const Args& args) {
  if (const auto id = args.value("motion")) {
    auto n = parse_number(*id, "--motion");
    if (!n) return std::unexpected(n.error());
    if (*n >= idx.motion_count())
      return fail(
          ErrorCode::not_found, "--motion",
          "MotionID " + *id + " does not exist (the pack has " + std::to_string(idx.motion_count()) + ")");
    return idx.motions()[*n];
  }
  const std::string spec = *args.value("gloss");
  const std::size_t hash = spec.rfind('#');
  const std::string gloss = hash == std::string::npos ? spec : spec.substr(0, hash);
  std::uint32_t k = 0;
  if (hash != std::string::npos) {
    auto n = parse_number(std::string_view(spec).substr(hash + 1), "--gloss");
    if (!n) return std::unexpected(n.error());
    k = *n;
  }
  const auto found = idx.find(gloss);
  if (found.empty()) return fail(ErrorCode::not_found, "--gloss", "no gloss '" + gloss + "' in the pack");
  if (k >= found.size())
    return fail(ErrorCode::not_found, "--gloss",
                "'" + gloss + "' has " + std::to_string(found.size()) + " instances, #" + std::to_string(k) +
                    " asked (instances count from 0)");
  return found[k];
}

}  // namespace

int cmd_export(const Argv& argv) {
  constexpr std::string_view kUsage = "PACK (--motion ID | --gloss G[#k]) -o out.bvh";
  auto args = Args::parse(argv, {}, {"motion", "gloss", "o", "output"});
  if (!args) return print_error(args.error()), 2;
  const auto out = args->value("o") ? args->value("o") : args->value("output");
  if (args->positionals().size() != 1 || !out ||
      (args->value("motion").has_value() == args->value("gloss").has_value()))
    return usage_error("export", kUsage);

  auto reader = pack::PackReader::open(args->positionals()[0]);
  if (!reader) return print_error(reader.error()), 1;
  auto idx = index::GlossIndex::parse(reader->index_section());
  if (!idx) return print_error(idx.error()), 1;
  auto motion = select_motion(*idx, *args);
  if (!motion) return print_error(motion.error()), 1;
  if (motion->sequence >= reader->sequences().size()) {
    print_error({ErrorCode::out_of_bounds, "index",
                 "MotionID names sequence " + std::to_string(motion->sequence) + " but the pack has " +
                     std::to_string(reader->sequences().size())});
    return 1;
  }
  auto decoded = decode_range(*reader, motion->sequence, motion->frame_in, motion->frame_out);
  if (!decoded) return print_error(decoded.error()), 1;

  const std::string tmp = *out + ".tmp";
  {
    std::ofstream file(tmp, std::ios::binary | std::ios::trunc);
    if (!file) return print_error({ErrorCode::io, tmp, "cannot create the file"}), 1;
    import::write_bvh(decoded->motion, file);
    file.flush();
    if (!file) return std::remove(tmp.c_str()), print_error({ErrorCode::io, tmp, "write failed"}), 1;
  }
  if (std::rename(tmp.c_str(), out->c_str()) != 0)
    return std::remove(tmp.c_str()), print_error({ErrorCode::io, *out, "cannot rename the temporary file"}),
           1;
  std::printf("%s: %s, %s frames %u-%u (%u frames)\n", out->c_str(),
              std::string(idx->gloss_name(motion->gloss)).c_str(),
              reader->sequences()[motion->sequence].name.c_str(), motion->frame_in, motion->frame_out,
              motion->frame_out - motion->frame_in);
  return 0;
}

}  // namespace signcom::tool
