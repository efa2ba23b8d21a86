#include "analysis/metrics/runs.h"

#include <algorithm>

namespace slb::analysis {

std::vector<std::pair<int, int>> ValidRuns(const std::vector<std::uint8_t>& valid,
                                           const std::vector<std::int64_t>& utime, std::int64_t max_gap_us) {
  std::vector<std::pair<int, int>> runs;
  const int n = static_cast<int>(valid.size());
  int begin = -1;
  for (int i = 0; i < n; ++i) {
    const bool gap = i > 0 && utime[i] - utime[i - 1] > max_gap_us;
    if (begin >= 0 && (!valid[i] || gap)) {
      runs.emplace_back(begin, i);
      begin = -1;
    }
    if (valid[i] && begin < 0) begin = i;
  }
  if (begin >= 0) runs.emplace_back(begin, n);
  return runs;
}

void FilterRuns(const TransferFunction& tf, PadConvention pad, const std::vector<std::pair<int, int>>& runs,
                std::vector<double>* x, std::vector<std::uint8_t>* valid) {
  const int pad_length = FiltFiltPadLength(tf, pad);
  std::vector<double> segment;
  for (const auto& [begin, end] : runs) {
    if (end - begin <= pad_length) {
      for (int i = begin; i < end; ++i) (*valid)[i] = 0;
      continue;
    }
    segment.assign(x->begin() + begin, x->begin() + end);
    const std::vector<double> y = FiltFilt(tf, segment, pad);
    std::copy(y.begin(), y.end(), x->begin() + begin);
  }
}

bool Bracket(const std::vector<std::int64_t>& times, std::int64_t t, std::int64_t max_gap_us, std::size_t* cursor,
             std::size_t* i0, double* w) {
  const std::size_t n = times.size();
  if (n == 0 || t < times.front() || t > times.back()) return false;
  std::size_t c = std::min(*cursor, n - 1);
  if (times[c] > t) c = 0;
  while (c + 1 < n && times[c + 1] <= t) ++c;
  *cursor = c;
  *i0 = c;
  if (times[c] == t) {
    *w = 0.0;
    return true;
  }
  if (c + 1 >= n) return false;
  const std::int64_t span = times[c + 1] - times[c];
  if (span > max_gap_us || span <= 0) return false;
  *w = static_cast<double>(t - times[c]) / static_cast<double>(span);
  return true;
}

}  // namespace slb::analysis
