#include "analysis/stats/wilcoxon.h"

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <numeric>

#include "common/error.h"

namespace slb::analysis {

WilcoxonConvention ParseWilcoxonConvention(const std::string& word) {
  if (word == "r" || word == "R") return WilcoxonConvention::kR;
  if (word == "scipy") return WilcoxonConvention::kScipy;
  throw Error("unknown Wilcoxon convention '" + word + "' (expected r or scipy)");
}

const char* WilcoxonConventionName(WilcoxonConvention c) { return c == WilcoxonConvention::kR ? "r" : "scipy"; }

std::vector<std::uint64_t> SignedRankCounts(int n) {
  SLB_DEMAND(n >= 0 && n <= 62, "signed-rank counts need 0 <= n <= 62");
  const int max_sum = n * (n + 1) / 2;
  std::vector<std::uint64_t> counts(max_sum + 1, 0);
  counts[0] = 1;
  // Add rank r: counts_new[w] = counts[w] + counts[w - r] (subsets without / with r).
  for (int r = 1, top = 0; r <= n; ++r) {
    top += r;
    for (int w = top; w >= r; --w) counts[w] += counts[w - r];
  }
  return counts;
}

namespace {

struct Ranked {
  std::vector<double> d;      // the differences that are ranked
  std::vector<double> ranks;  // their average ranks of |d|
  std::vector<int> tie_sizes; // sizes of the tie groups (> 1)
};

// Ranks |d| with the rounding rule: consecutive sorted |d| within `tol` are one tie group.
Ranked RankAbs(std::vector<double> d, double tol) {
  Ranked out;
  const size_t n = d.size();
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t i, size_t j) { return std::abs(d[i]) < std::abs(d[j]); });
  out.ranks.assign(n, 0.0);
  for (size_t s = 0; s < n;) {
    size_t e = s + 1;
    while (e < n && std::abs(d[order[e]]) - std::abs(d[order[e - 1]]) <= tol) ++e;
    const double rank = 0.5 * static_cast<double>(s + 1 + e);
    for (size_t m = s; m < e; ++m) out.ranks[order[m]] = rank;
    if (e - s > 1) out.tie_sizes.push_back(static_cast<int>(e - s));
    s = e;
  }
  out.d = std::move(d);
  return out;
}

double UpperNormal(double z) {
  return boost::math::cdf(boost::math::complement(boost::math::normal_distribution<double>(), z));
}

// P(W' <= w) and P(W' >= w) for the exact null distribution of W+ with n ranks (w integer).
void ExactTails(int n, long w, double* p_le, double* p_ge) {
  const std::vector<std::uint64_t> counts = SignedRankCounts(n);
  const long max_sum = static_cast<long>(counts.size()) - 1;
  std::uint64_t le = 0, ge = 0;
  for (long i = 0; i <= max_sum; ++i) {
    if (i <= w) le += counts[i];
    if (i >= w) ge += counts[i];
  }
  const double total = std::ldexp(1.0, n);  // sums are exact integers <= 2^50: exact in a double
  *p_le = static_cast<double>(le) / total;
  *p_ge = static_cast<double>(ge) / total;
}

}  // namespace

WilcoxonResult WilcoxonSignedRank(const std::vector<double>& a, const std::vector<double>& b,
                                  const WilcoxonOptions& options) {
  if (a.size() != b.size())
    throw Error("Wilcoxon signed-rank test: samples of unequal length (" + std::to_string(a.size()) + " and " +
                std::to_string(b.size()) + ")");
  if (a.empty()) throw Error("Wilcoxon signed-rank test: no pairs");
  if (!(options.tie_rel_tol >= 0.0)) throw Error("Wilcoxon signed-rank test: tie tolerance must be >= 0");
  WilcoxonResult r;
  r.convention = options.convention;
  r.n = static_cast<int>(a.size());
  double scale = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a[i]) || !std::isfinite(b[i]))
      throw Error("Wilcoxon signed-rank test: pair " + std::to_string(i + 1) + " has a non-finite value");
    scale = std::max({scale, std::abs(a[i]), std::abs(b[i])});
  }
  const double tol = options.tie_rel_tol * scale;
  std::vector<double> nonzero;
  nonzero.reserve(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    const double d = a[i] - b[i];
    if (std::abs(d) <= tol) {
      ++r.n_zero;
    } else {
      nonzero.push_back(d);
    }
  }
  if (nonzero.empty())
    throw Error("Wilcoxon signed-rank test: all " + std::to_string(r.n) + " differences are zero");

  const bool scipy = options.convention == WilcoxonConvention::kScipy;
  // Both conventions rank the non-zero differences only (on SciPy's exact path there are no
  // zeros). SciPy chooses the exact path on the full length n; R after dropping zeros, below.
  const bool scipy_exact = scipy && r.n <= 50 && r.n_zero == 0;
  const Ranked ranked = RankAbs(nonzero, tol);
  r.n_used = static_cast<int>(nonzero.size());
  r.ties = !ranked.tie_sizes.empty();
  double w_plus = 0.0, w_minus = 0.0;
  for (size_t i = 0; i < ranked.d.size(); ++i) (ranked.d[i] > 0 ? w_plus : w_minus) += ranked.ranks[i];
  r.v = w_plus;
  r.t = std::min(w_plus, w_minus);
  const int n = r.n_used;
  const double dn = n;
  const double mean = dn * (dn + 1.0) / 4.0;
  double tie_sum = 0.0;  // sum (t^3 - t)
  for (int t : ranked.tie_sizes) tie_sum += static_cast<double>(t) * t * t - t;
  const double sigma = std::sqrt(dn * (dn + 1.0) * (2.0 * dn + 1.0) / 24.0 - tie_sum / 48.0);

  if (!scipy) {
    if (n < 50 && !r.ties && r.n_zero == 0) {
      r.method = "exact";
      const long v = std::lround(r.v);
      double p_le, p_ge;
      ExactTails(n, v, &p_le, &p_ge);
      const double p = r.v > mean ? p_ge : p_le;
      r.p = std::min(1.0, 2.0 * p);
    } else {
      r.method = "normal";
      r.correction = true;
      const double zc = r.v - mean;
      const double corr = zc > 0 ? 0.5 : (zc < 0 ? -0.5 : 0.0);
      r.z = (zc - corr) / sigma;
      r.p = std::min(1.0, 2.0 * UpperNormal(std::abs(r.z)));
    }
    return r;
  }
  if (scipy_exact) {
    r.method = "exact";
    const long rp = static_cast<long>(r.v);  // int(r_plus): truncates a half-integer statistic
    const long max_sum = static_cast<long>(n) * (n + 1) / 2;
    if (rp == max_sum / 2) {
      r.p = 1.0;
    } else {
      double p_le, p_ge;
      ExactTails(n, rp, &p_le, &p_ge);
      r.p = std::clamp(2.0 * std::min(p_le, p_ge), 0.0, 1.0);
    }
  } else {
    r.method = "normal";
    r.z = (r.t - mean) / sigma;
    r.p = 2.0 * UpperNormal(std::abs(r.z));
  }
  return r;
}

}  // namespace slb::analysis
