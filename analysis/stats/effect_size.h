// Effect sizes for paired samples x, y (rows = participants), FACTS.md section 4:
//   d_z   = mean(d) / SD(d),  d = x - y                         (Cohen's d of the differences)
//   d_av  = (mean(x) - mean(y)) / sqrt((s_x^2 + s_y^2) / 2)       (pingouin compute_effsize paired)
//   g_av  = d_av * (1 - 3 / (4 (n_x + n_y) - 9))                  (Hedges' small-sample correction)
// SDs use n - 1. Dimensionless.
#pragma once

#include <vector>

namespace slb::analysis {

struct CohenDResult {
  int n = 0;
  double d_z = 0.0;
  double d_av = 0.0;
  double hedges_g = 0.0;  // Hedges' g of d_av
};

/// Throws slb::Error for samples of unequal length, n < 2, non-finite values, all differences
/// equal (SD(d) = 0, d_z undefined) or both samples constant (d_av undefined).
CohenDResult CohenDPaired(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace slb::analysis
