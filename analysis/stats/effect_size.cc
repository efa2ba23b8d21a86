#include "analysis/stats/effect_size.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"

namespace slb::analysis {

namespace {
// Two-pass mean and sample variance (n - 1).
void MeanVar(const std::vector<double>& v, double* mean, double* var) {
  double m = 0.0;
  for (double e : v) m += e;
  m /= static_cast<double>(v.size());
  double ss = 0.0;
  for (double e : v) ss += (e - m) * (e - m);
  *mean = m;
  *var = ss / static_cast<double>(v.size() - 1);
}
}  // namespace

CohenDResult CohenDPaired(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size())
    throw Error("Cohen's d (paired): samples of unequal length (" + std::to_string(x.size()) + " and " +
                std::to_string(y.size()) + ")");
  const int n = static_cast<int>(x.size());
  if (n < 2) throw Error("Cohen's d (paired) needs at least 2 pairs, got " + std::to_string(n));
  std::vector<double> d(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
      throw Error("Cohen's d (paired): pair " + std::to_string(i + 1) + " has a non-finite value");
    d[i] = x[i] - y[i];
  }
  double mx, vx, my, vy, md, vd;
  MeanVar(x, &mx, &vx);
  MeanVar(y, &my, &vy);
  MeanVar(d, &md, &vd);
  // Relative thresholds: a variance that is pure rounding noise counts as zero.
  double scale = 0.0;
  for (size_t i = 0; i < x.size(); ++i) scale = std::max(scale, std::max(std::abs(x[i]), std::abs(y[i])));
  const double tiny = 1e-24 * scale * scale;
  if (vd <= tiny)
    throw Error("Cohen's d (paired): all " + std::to_string(n) +
                " differences are equal (SD of the differences is 0, d_z undefined)");
  if (vx + vy <= tiny) throw Error("Cohen's d (paired): both samples are constant (d_av undefined)");
  CohenDResult r;
  r.n = n;
  r.d_z = md / std::sqrt(vd);
  r.d_av = (mx - my) / std::sqrt(0.5 * (vx + vy));
  r.hedges_g = r.d_av * (1.0 - 3.0 / (4.0 * (2.0 * n) - 9.0));
  return r;
}

}  // namespace slb::analysis
