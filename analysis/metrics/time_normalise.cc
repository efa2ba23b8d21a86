#include "analysis/metrics/time_normalise.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace slb::analysis {

std::vector<double> NormaliseTime(const std::vector<double>& t_s, const std::vector<double>& value,
                                  int points) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> out(std::max(points, 0), nan);
  const std::size_t n = std::min(t_s.size(), value.size());
  if (n < 2 || points < 2) return out;
  const double t0 = t_s.front(), t1 = t_s[n - 1];
  if (!(t1 > t0)) return out;
  for (int i = 0; i < points; ++i) {
    const double t = i == points - 1 ? t1 : t0 + (t1 - t0) * i / (points - 1);
    // k: the last frame at or before t.
    std::size_t k = static_cast<std::size_t>(std::upper_bound(t_s.begin(), t_s.begin() + n, t) - t_s.begin());
    k = k == 0 ? 0 : k - 1;
    if (t == t_s[k] || k + 1 >= n) {
      out[i] = t == t_s[k] ? value[k] : nan;
      continue;
    }
    const double a = value[k], b = value[k + 1];
    if (!std::isfinite(a) || !std::isfinite(b)) continue;
    const double w = (t - t_s[k]) / (t_s[k + 1] - t_s[k]);
    out[i] = a + w * (b - a);
  }
  return out;
}

PointwiseStats MeanOfAvailable(const std::vector<std::vector<double>>& curves) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  PointwiseStats out;
  std::size_t points = 0;
  for (const auto& c : curves) points = std::max(points, c.size());
  out.mean.assign(points, nan);
  out.sd.assign(points, nan);
  out.n.assign(points, 0);
  for (std::size_t i = 0; i < points; ++i) {
    double sum = 0.0;
    int n = 0;
    for (const auto& c : curves) {
      if (i < c.size() && std::isfinite(c[i])) {
        sum += c[i];
        ++n;
      }
    }
    out.n[i] = n;
    if (n == 0) continue;
    const double mean = sum / n;
    out.mean[i] = mean;
    if (n < 2) continue;
    double ss = 0.0;
    for (const auto& c : curves) {
      if (i < c.size() && std::isfinite(c[i])) ss += (c[i] - mean) * (c[i] - mean);
    }
    out.sd[i] = std::sqrt(ss / (n - 1));
  }
  return out;
}

}  // namespace slb::analysis
