// Friedman rank-sum test for k related samples (rows = blocks/participants, columns =
// treatments/conditions) with the tie correction, and Kendall's coefficient of concordance W,
// as R's friedman.test (FACTS.md section 4):
//   rank within each row (average ranks for exact ties), R_j = column rank sums,
//   chi2 = [12/(n k (k+1)) sum_j R_j^2 - 3 n (k+1)] / [1 - T/(n k (k^2-1))], T = sum (t^3 - t)
//   over the tie groups of all rows, df = k - 1, p = P(chi2_{k-1} >= chi2), W = chi2/(n (k-1)).
// Ties are exact equality of the values (as R's rank); values read from the same decimal text are
// identical doubles, so no rounding rule is needed here (differences are not formed).
#pragma once

#include <vector>

namespace slb::analysis {

struct FriedmanResult {
  int n = 0;  // rows
  int k = 0;  // columns
  double chi2 = 0.0;
  int df = 0;
  double p = 0.0;
  double kendall_w = 0.0;
  std::vector<double> rank_sums;  // R_j per column
};

/// `columns[j][i]`: value of row i in column j. Throws slb::Error for k < 2, n < 2, columns of
/// unequal length, a non-finite value, or every row entirely tied (the statistic is undefined).
FriedmanResult Friedman(const std::vector<std::vector<double>>& columns);

/// Average ranks (1-based, ties get the mean of their positions) of `values` by exact equality.
std::vector<double> AverageRanks(const std::vector<double>& values);

}  // namespace slb::analysis
