#pragma once
// Per-frame durations kept for the statistics in bounded memory. A socket session runs for a day
// (kSocketSessionSeconds): one float per frame for every frame would grow by 20 MiB a day at 60 Hz.
// FrameTimes keeps the last kWindow values in a ring (the percentiles are over those) and the
// maximum over every value added. Storage is allocated once, in the constructor; add() never
// allocates.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace signcom::app {

class FrameTimes {
 public:
  // 2^16 frames: 18 minutes at 60 Hz.
  static constexpr std::size_t kWindow = std::size_t{1} << 16;

  // `expected`: the frames the run will have, if known (storage is min(expected, kWindow) values).
  explicit FrameTimes(std::uint64_t expected)
      : ring_(static_cast<std::size_t>(std::clamp<std::uint64_t>(expected, 1, kWindow))) {}

  void add(float value) {
    ring_[static_cast<std::size_t>(count_ % ring_.size())] = value;
    ++count_;
    max_ = count_ == 1 ? value : std::max(max_, value);
  }

  // Starts over: no value, no maximum (the storage stays).
  void reset() {
    count_ = 0;
    max_ = 0.0f;
  }

  // Values added since construction or reset() (the window holds the last min(count, capacity)).
  std::uint64_t count() const { return count_; }
  std::size_t capacity() const { return ring_.size(); }
  // Largest value added since construction or reset() (0 when none).
  double max() const { return count_ == 0 ? 0.0 : static_cast<double>(max_); }
  // The q-quantile (q in [0, 1]) of the values in the window by nearest rank: the smallest value
  // with at least q x n values at or below it (as latency::nearest_rank); 0 when none.
  // Allocates a copy of the window: for the end of a run or a stats request, not per frame.
  double percentile(double q) const {
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(count_, ring_.size()));
    if (n == 0) return 0.0;
    std::vector<float> v(ring_.begin(), ring_.begin() + static_cast<std::ptrdiff_t>(n));
    const double rank = std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(n));
    const std::size_t k = rank < 1.0 ? 0 : std::min(static_cast<std::size_t>(rank) - 1, n - 1);
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return static_cast<double>(v[k]);
  }

 private:
  std::vector<float> ring_;
  std::uint64_t count_ = 0;
  float max_ = 0.0f;
};

}  // namespace signcom::app
