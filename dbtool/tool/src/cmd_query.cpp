// `query PACK --gloss G [--gloss G2 ...] [--any] [--parts P1,P2] [--json]`.
// Several glosses: by default all of them at once (co-occurring in one sequence); --any: any of them.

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

Result<PartMask> parse_parts(std::string_view list) {
  PartMask mask = 0;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string_view name = list.substr(start, comma - start);
    const auto m = parse_part_mask(name);
    if (!m)
      return fail(ErrorCode::bad_value, "--parts",
                  "unknown body part '" + std::string(name) +
                      "', expected LowerBody, Spine, Head, RightUpper, RightFingers, LeftUpper, LeftFingers, "
                      "Face, UpperBody or All");
    mask = static_cast<PartMask>(mask | *m);
    start = comma + 1;
  }
  return mask;
}

nlohmann::json parts_json(PartMask mask) {
  nlohmann::json a = nlohmann::json::array();
  for (int p = 0; p < kBodyPartCount; ++p)
    if (mask & part_bit(static_cast<BodyPart>(p)))
      a.push_back(std::string(to_string(static_cast<BodyPart>(p))));
  return a;
}

}  // namespace

int cmd_query(const Argv& argv) {
  constexpr std::string_view kUsage = "PACK --gloss G [--gloss G2 ...] [--any] [--parts P1,P2] [--json]";
  auto args = Args::parse(argv, {"json", "any"}, {"gloss", "parts"});
  if (!args) return print_error(args.error()), 2;
  const auto gloss_args = args->values("gloss");
  if (args->positionals().size() != 1 || gloss_args.empty()) return usage_error("query", kUsage);
  if (gloss_args.size() > index::kMaxQueryGlosses) {
    print_error({ErrorCode::bad_value, "--gloss",
                 "at most " + std::to_string(index::kMaxQueryGlosses) + " glosses per query, found " +
                     std::to_string(gloss_args.size())});
    return 2;
  }
  index::PartFilter filter;
  if (const auto parts = args->value("parts")) {
    auto mask = parse_parts(*parts);
    if (!mask) return print_error(mask.error()), 2;
    filter.mask = *mask;
  }

  auto reader = pack::PackReader::open(args->positionals()[0]);
  if (!reader) return print_error(reader.error()), 1;
  auto idx = index::GlossIndex::parse(reader->index_section());
  if (!idx) return print_error(idx.error()), 1;

  std::vector<std::string_view> glosses(gloss_args.begin(), gloss_args.end());
  const bool any = args->has("any") || glosses.size() == 1;
  const std::vector<index::MotionId> found =
      any ? idx->any_of(glosses, filter) : idx->all_of(glosses, filter);
  const auto all = idx->motions();

  nlohmann::json results = nlohmann::json::array();
  for (const index::MotionId& m : found) {
    // The MotionID number is the instance's position in the index's motion table.
    const auto id = static_cast<std::size_t>(std::find(all.begin(), all.end(), m) - all.begin());
    nlohmann::json fields = nlohmann::json::object();
    for (std::uint32_t k = 0; k < m.field_count; ++k) {
      const index::Field f = idx->field(m, k);
      fields[std::string(f.key)] = std::string(f.value);
    }
    results.push_back(
        {{"gloss", std::string(idx->gloss_name(m.gloss))},
         {"motion_id", id},
         {"sequence",
          m.sequence < reader->sequences().size() ? reader->sequences()[m.sequence].name : std::string("?")},
         {"sequence_index", m.sequence},
         {"frame_in", m.frame_in},
         {"frame_out", m.frame_out},
         {"parts", parts_json(m.parts)},
         {"tier", std::string(idx->tier_name(m.tier))},
         {"fields", fields}});
  }
  if (args->has("json")) {
    std::cout << nlohmann::json{{"results", results}}.dump(2) << "\n";
  } else {
    for (const auto& r : results)
      std::printf("%-14s motion %-5zu %-12s frames %6u-%-6u %s\n", r["gloss"].get<std::string>().c_str(),
                  r["motion_id"].get<std::size_t>(), r["sequence"].get<std::string>().c_str(),
                  r["frame_in"].get<unsigned>(), r["frame_out"].get<unsigned>(), r["parts"].dump().c_str());
    std::printf("%zu result%s\n", results.size(), results.size() == 1 ? "" : "s");
  }
  return found.empty() ? 1 : 0;
}

}  // namespace signcom::tool
