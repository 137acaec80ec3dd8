#pragma once
// The scenario script (docs/script.md): the paper's simple language for controllers and blenders
// with time stamps, parsed into a Timeline. Glosses resolve to recorded motion through a lookup
// callback (index_lookup() adapts a GlossIndex). Any input gives a Timeline or an Error whose
// `where` is "name:line:column" and whose message says what was found and what was expected.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "signcom/anim/timeline.h"
#include "signcom/core/error.h"
#include "signcom/core/skeleton.h"
#include "signcom/index/gloss_index.h"

namespace signcom::anim {

// Instance `instance` (0-based) of `gloss`, or nullopt when there is none.
using GlossLookup = std::function<std::optional<MotionRef>(std::string_view gloss, std::uint32_t instance)>;

struct ScriptOptions {
  std::string name = "script";  // file name for error locations
  GlossLookup lookup;           // required when the script plays glosses
  TimelineOptions timeline;
};

Result<Timeline> parse_script(std::string_view text, const Skeleton& skeleton, const ScriptOptions& options);

// A lookup over `index` (which must outlive it): instance k in GlossIndex::find() order, the
// MotionId's range and parts, every sequence at `rate` frames per second.
GlossLookup index_lookup(const index::GlossIndex& index, double rate = 100.0);

}  // namespace signcom::anim
