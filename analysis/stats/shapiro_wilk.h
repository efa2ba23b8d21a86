// Shapiro-Wilk test of normality, Royston's algorithm AS R94 (Applied Statistics 44(4), 1995) in
// double precision, transcribed from the version R's shapiro.test uses (src/library/stats/src/
// swilk.c), so W and p agree with R. Valid for 3 <= n <= 5000.
//
// W = (sum_i a_i x_(i))^2 / sum_i (x_i - mean)^2 with the x_(i) sorted and a the AS R94
// approximation of the normalised expected normal order-statistic coefficients (sum a_i^2 = 1,
// a antisymmetric). p: n = 3 exact, p = (6/pi)(asin(sqrt(W)) - pi/3); 4 <= n <= 11 and n >= 12
// Royston's normalising transformations of log(1 - W), upper normal tail.
#pragma once

#include <vector>

namespace slb::analysis {

struct ShapiroWilkResult {
  int n = 0;
  double w = 0.0;
  double p = 0.0;
};

/// Throws slb::Error for n < 3, n > 5000, a non-finite value, or a range below 1e-10 (all values
/// identical; R's rule).
ShapiroWilkResult ShapiroWilk(const std::vector<double>& x);

/// The AS R94 coefficients for a sorted sample of size n (3 <= n <= 5000), length n, ascending
/// order: a[i] = -a[n-1-i], a[n-1] > 0, sum a^2 = 1 (to rounding).
std::vector<double> ShapiroWilkCoefficients(int n);

}  // namespace slb::analysis
