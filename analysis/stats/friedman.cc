#include "analysis/stats/friedman.h"

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <numeric>
#include <string>

#include "common/error.h"

namespace slb::analysis {

std::vector<double> AverageRanks(const std::vector<double>& values) {
  const size_t n = values.size();
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t i, size_t j) { return values[i] < values[j]; });
  std::vector<double> ranks(n);
  for (size_t start = 0; start < n;) {
    size_t end = start + 1;
    while (end < n && values[order[end]] == values[order[start]]) ++end;
    const double rank = 0.5 * static_cast<double>(start + 1 + end);  // mean of start+1 .. end
    for (size_t m = start; m < end; ++m) ranks[order[m]] = rank;
    start = end;
  }
  return ranks;
}

FriedmanResult Friedman(const std::vector<std::vector<double>>& columns) {
  const int k = static_cast<int>(columns.size());
  if (k < 2) throw Error("Friedman test needs at least 2 columns (conditions), got " + std::to_string(k));
  const int n = static_cast<int>(columns[0].size());
  for (int j = 1; j < k; ++j)
    if (static_cast<int>(columns[j].size()) != n)
      throw Error("Friedman test: columns of unequal length (" + std::to_string(n) + " and " +
                  std::to_string(columns[j].size()) + ")");
  if (n < 2) throw Error("Friedman test needs at least 2 rows (participants), got " + std::to_string(n));
  FriedmanResult r;
  r.n = n;
  r.k = k;
  r.df = k - 1;
  r.rank_sums.assign(k, 0.0);
  double ties = 0.0;  // T = sum over tie groups (t^3 - t)
  std::vector<double> row(k);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < k; ++j) {
      row[j] = columns[j][i];
      if (!std::isfinite(row[j])) throw Error("Friedman test: row " + std::to_string(i + 1) + " has a non-finite value");
    }
    const std::vector<double> ranks = AverageRanks(row);
    for (int j = 0; j < k; ++j) r.rank_sums[j] += ranks[j];
    std::vector<double> sorted = row;
    std::sort(sorted.begin(), sorted.end());
    for (int s = 0; s < k;) {
      int e = s + 1;
      while (e < k && sorted[e] == sorted[s]) ++e;
      const double t = e - s;
      ties += t * t * t - t;
      s = e;
    }
  }
  const double dn = n, dk = k;
  // R's form: chi2 = 12 sum_j (R_j - n(k+1)/2)^2 / (n k (k+1) - T/(k-1)); equal to the formula in
  // the header comment, but centred, so no cancellation for large n.
  double ss = 0.0;
  for (double rj : r.rank_sums) ss += (rj - dn * (dk + 1.0) / 2.0) * (rj - dn * (dk + 1.0) / 2.0);
  const double denom = dn * dk * (dk + 1.0) - ties / (dk - 1.0);
  if (denom <= 1e-9 * dn * dk * (dk + 1.0))
    throw Error("Friedman test: every row has all values identical (the statistic is undefined)");
  r.chi2 = 12.0 * ss / denom;
  r.p = boost::math::cdf(boost::math::complement(boost::math::chi_squared_distribution<double>(r.df), r.chi2));
  r.kendall_w = r.chi2 / (dn * (dk - 1.0));
  return r;
}

}  // namespace slb::analysis
