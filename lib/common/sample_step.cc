#include "common/sample_step.h"

#include <algorithm>
#include <vector>

namespace slb {

std::int64_t MedianStepUs(std::span<const std::int64_t> utime) {
  std::vector<std::int64_t> t(utime.begin(), utime.end());
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  if (t.size() < 2) return 0;
  std::vector<std::int64_t> steps(t.size() - 1);
  for (std::size_t k = 1; k < t.size(); ++k) steps[k - 1] = t[k] - t[k - 1];
  const auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  return *mid;
}

}  // namespace slb
