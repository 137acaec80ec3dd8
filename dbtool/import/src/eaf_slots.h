#pragma once
// Private to signcom::import: times for EAF time slots, including slots written without TIME_VALUE.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace signcom::import::eaf_detail {

// The two TIME_ORDER indices of one ALIGNABLE_ANNOTATION (TIME_SLOT_REF1, TIME_SLOT_REF2).
struct SlotSpan {
  std::size_t begin = 0;
  std::size_t end = 0;
};

// The times of all slots of one document, indexed in TIME_ORDER order.
class SlotTimes {
 public:
  // `declared[i]` is slot i's TIME_VALUE as read, empty when the file gave none.
  explicit SlotTimes(std::vector<std::optional<std::int64_t>> declared);

  // Gives a time to every slot referenced by `spans` that has none yet. `spans` are one tier's alignable
  // annotations; slot indices must be below size(). Slots already timed (declared, or proposed for an
  // earlier tier, so parents go first) are kept and act as anchors.
  void propose_for_tier(std::span<const SlotSpan> spans);

  std::size_t size() const { return times_.size(); }
  // The slot's declared or proposed time; 0 for a slot no tier referenced while it had no TIME_VALUE.
  std::int64_t time(std::size_t slot) const { return times_[slot].value_or(0); }
  // Whether the slot carried a TIME_VALUE in the file.
  bool declared(std::size_t slot) const { return declared_[slot]; }

 private:
  std::int64_t anchor_before(std::size_t slot) const;
  std::int64_t anchor_after(std::size_t slot, std::int64_t otherwise) const;

  std::vector<std::optional<std::int64_t>> times_;
  std::vector<bool> declared_;
  // Nearest declared time at or before / at or after each slot in TIME_ORDER, empty when none.
  std::vector<std::optional<std::int64_t>> before_;
  std::vector<std::optional<std::int64_t>> after_;
};

}  // namespace signcom::import::eaf_detail
