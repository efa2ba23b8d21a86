#include "analysis/stats/holm.h"

#include <algorithm>
#include <numeric>
#include <string>

#include "common/error.h"

namespace slb::analysis {

std::vector<double> HolmAdjust(const std::vector<double>& p) {
  if (p.empty()) throw Error("Holm adjustment: no p-values");
  for (size_t i = 0; i < p.size(); ++i)
    if (!(p[i] >= 0.0 && p[i] <= 1.0))
      throw Error("Holm adjustment: p-value " + std::to_string(i + 1) + " is not in [0, 1]");
  const size_t m = p.size();
  std::vector<size_t> order(m);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t i, size_t j) { return p[i] < p[j]; });
  std::vector<double> adjusted(m);
  double running = 0.0;
  for (size_t rank = 0; rank < m; ++rank) {
    const double scaled = static_cast<double>(m - rank) * p[order[rank]];
    running = std::max(running, std::min(1.0, scaled));
    adjusted[order[rank]] = running;
  }
  return adjusted;
}

}  // namespace slb::analysis
