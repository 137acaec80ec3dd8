#include "signcom/plan/min_cost_path.h"

#include <cassert>
#include <limits>

namespace signcom::plan {

PathResult min_cost_path(std::span<const std::uint32_t> layer_sizes, const UnaryCost& unary,
                         const JoinCost& join) {
  PathResult r;
  if (layer_sizes.empty()) return r;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const std::size_t n = layer_sizes.size();
  std::vector<std::vector<double>> best(n);
  std::vector<std::vector<std::uint32_t>> back(n);
  for (std::size_t i = 0; i < n; ++i) {
    assert(layer_sizes[i] >= 1);
    best[i].assign(layer_sizes[i], kInf);
    back[i].assign(layer_sizes[i], 0);
    for (std::uint32_t b = 0; b < layer_sizes[i]; ++b) {
      const double u = unary(i, b);
      if (i == 0) {
        best[0][b] = u;
        continue;
      }
      for (std::uint32_t a = 0; a < layer_sizes[i - 1]; ++a) {
        const double c = best[i - 1][a] + join(i, a, b) + u;
        if (c < best[i][b]) {
          best[i][b] = c;
          back[i][b] = a;
        }
      }
    }
  }
  std::uint32_t last = 0;
  for (std::uint32_t b = 1; b < layer_sizes[n - 1]; ++b)
    if (best[n - 1][b] < best[n - 1][last]) last = b;
  r.cost = best[n - 1][last];
  r.choice.assign(n, 0);
  r.choice[n - 1] = last;
  for (std::size_t i = n - 1; i > 0; --i) r.choice[i - 1] = back[i][r.choice[i]];
  return r;
}

}  // namespace signcom::plan
