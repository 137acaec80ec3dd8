// Proposed times for unaligned EAF time slots.
//
// ELAN writes a TIME_SLOT without TIME_VALUE for a boundary the user never placed, typically between the
// annotations of a Time_Subdivision tier. ELAN shows such a boundary at a virtual ("proposed") time: the
// annotations of one tier that are chained through unaligned slots (the end slot of one is the begin
// slot of the next) share evenly the interval between the aligned slots at both ends of the chain. This
// reader does the same:
//  - a chain starts at an annotation whose begin slot has a time, or whose begin slot ends no other
//    annotation of the tier, and runs on through successors while the end slot has no time;
//  - with anchors t0 (first begin) and tn (last end) and n annotations, the k-th inner boundary gets
//    t0 + (tn - t0) * k / n, in integer milliseconds rounded toward zero;
//  - tiers are processed parents first, so a slot proposed for a parent tier is an anchor for its
//    children and both show the same boundary;
//  - a chain whose end has no time at all (ill-formed, ELAN never writes it) is anchored on the nearest
//    slot with a TIME_VALUE before (begin) or after (end) it in TIME_ORDER, else on the other anchor, else 0.
// Cycles of unaligned slots (also ill-formed) are walked once and timed like any chain.

#include <unordered_map>
#include <utility>

#include "eaf_slots.h"

namespace signcom::import::eaf_detail {

SlotTimes::SlotTimes(std::vector<std::optional<std::int64_t>> declared)
    : times_(std::move(declared)), declared_(times_.size()), before_(times_.size()), after_(times_.size()) {
  std::optional<std::int64_t> last;
  for (std::size_t i = 0; i < times_.size(); ++i) {
    declared_[i] = times_[i].has_value();
    if (times_[i]) last = times_[i];
    before_[i] = last;
  }
  last.reset();
  for (std::size_t i = times_.size(); i-- > 0;) {
    if (times_[i]) last = times_[i];
    after_[i] = last;
  }
}

std::int64_t SlotTimes::anchor_before(std::size_t slot) const {
  if (times_[slot]) return *times_[slot];
  return before_[slot].value_or(after_[slot].value_or(0));
}

std::int64_t SlotTimes::anchor_after(std::size_t slot, std::int64_t otherwise) const {
  if (times_[slot]) return *times_[slot];
  return after_[slot].value_or(otherwise);
}

void SlotTimes::propose_for_tier(std::span<const SlotSpan> spans) {
  // The annotation of this tier that begins at a slot, and whether a slot ends one of them.
  std::unordered_map<std::size_t, std::size_t> begins_at;
  std::unordered_map<std::size_t, bool> ends_one;
  for (std::size_t i = 0; i < spans.size(); ++i) {
    begins_at.try_emplace(spans[i].begin, i);
    ends_one[spans[i].end] = true;
  }
  std::vector<bool> visited(spans.size(), false);
  std::vector<std::size_t> chain;

  auto walk = [&](std::size_t head) {
    chain.clear();
    for (std::size_t cur = head;;) {
      chain.push_back(cur);
      visited[cur] = true;
      const std::size_t end_slot = spans[cur].end;
      if (times_[end_slot]) break;
      const auto next = begins_at.find(end_slot);
      if (next == begins_at.end() || visited[next->second]) break;
      cur = next->second;
    }
    const std::size_t first = spans[chain.front()].begin;
    const std::size_t last = spans[chain.back()].end;
    const std::int64_t t0 = anchor_before(first);
    const std::int64_t tn = anchor_after(last, t0);
    const auto n = static_cast<std::int64_t>(chain.size());
    const std::int64_t span = tn - t0;
    // Splitting quotient and remainder keeps (tn - t0) * k from overflowing.
    const std::int64_t q = span / n;
    const std::int64_t r = span % n;
    if (!times_[first]) times_[first] = t0;
    for (std::size_t k = 1; k < chain.size(); ++k) {
      const std::size_t slot = spans[chain[k]].begin;
      const auto kk = static_cast<std::int64_t>(k);
      if (!times_[slot]) times_[slot] = t0 + q * kk + (r * kk) / n;
    }
    if (!times_[last]) times_[last] = tn;
  };

  for (std::size_t i = 0; i < spans.size(); ++i) {
    if (visited[i]) continue;
    const bool head = times_[spans[i].begin].has_value() || !ends_one.contains(spans[i].begin);
    if (head) walk(i);
  }
  for (std::size_t i = 0; i < spans.size(); ++i) {
    if (!visited[i]) walk(i);
  }
}

}  // namespace signcom::import::eaf_detail
