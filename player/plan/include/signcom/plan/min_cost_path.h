#pragma once
// The planner's dynamic programme (Viterbi): choose one candidate per layer so that the sum of the
// unary costs and of the join costs between consecutive layers is smallest over the whole sequence.

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace signcom::plan {

// unary(layer, candidate) and join(layer, previous candidate, candidate) for layer >= 1; both finite
// and >= 0 (an infinite value forbids the candidate or the join).
using UnaryCost = std::function<double(std::size_t layer, std::uint32_t candidate)>;
using JoinCost = std::function<double(std::size_t layer, std::uint32_t previous, std::uint32_t candidate)>;

struct PathResult {
  std::vector<std::uint32_t> choice;  // one candidate per layer
  double cost = 0.0;                  // total; infinity when every path is forbidden
};

// O(sum of n_i x n_(i+1)) time. Every layer size must be >= 1 (assert). Ties go to the smaller
// candidate index, so the result is deterministic.
PathResult min_cost_path(std::span<const std::uint32_t> layer_sizes, const UnaryCost& unary,
                         const JoinCost& join);

}  // namespace signcom::plan
