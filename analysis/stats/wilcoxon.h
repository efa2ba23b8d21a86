// Wilcoxon signed-rank test for paired samples a, b (differences d = a - b), two-sided.
//
// Statistic: rank |d_i| over the non-zero differences (average ranks for ties); W+ = sum of the
// ranks of positive d (R's V), W- of the negative; T = min(W+, W-) (SciPy's statistic).
//
// Conventions (FACTS.md section 4; the result says which one was used):
//  - kR (default), R 4.2 wilcox.test(a, b, paired = TRUE): zeros dropped; exact null distribution
//    when n_used < 50 and there are no ties and no zeros, p = min(1, 2 P(V' <= V)) or
//    min(1, 2 P(V' >= V)) for V above n(n+1)/4; otherwise the normal approximation
//    z = (V - n(n+1)/4 - 0.5 sign(.)) / sigma, sigma^2 = n(n+1)(2n+1)/24 - sum(t^3 - t)/48
//    (tie and continuity correction), p = 2 P(Z > |z|).
//  - kScipy, SciPy 1.10 scipy.stats.wilcoxon(a, b) defaults (zero_method="wilcox",
//    correction=False, method="auto"): exact when n <= 50 (counting zeros) and no zero
//    differences; ties stay on the exact path with int(W+) (the half-integer statistic truncated),
//    p = 2 min(P(W' <= r), P(W' >= r)), 1 at the centre floor(n(n+1)/4), clipped to [0, 1];
//    otherwise zeros dropped, z = (T - n(n+1)/4)/sigma (tie correction, no continuity correction).
//
// Exact null distribution: the number of subsets of {1..n} with each rank sum, counted exactly by
// dynamic programming in 64-bit integers (at most 2^50), p = count / 2^n; never sampled.
//
// Rounding rule for differences (floating point can create or hide zeros and ties, e.g.
// 10.9 - 12.0 != 13.2 - 14.3): with scale = max_i max(|a_i|, |b_i|) and tol = tie_rel_tol * scale,
// a difference with |d| <= tol is a zero, and sorted |d| values whose consecutive gaps are <= tol
// form one tie group. tie_rel_tol = 1e-9 by default (far above the ~1e-15 relative error of a
// subtraction, far below the resolution of recorded data); 0 gives exact equality as R's default.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace slb::analysis {

enum class WilcoxonConvention { kR, kScipy };

/// "r" or "scipy"; throws slb::Error otherwise.
WilcoxonConvention ParseWilcoxonConvention(const std::string& word);
const char* WilcoxonConventionName(WilcoxonConvention c);

struct WilcoxonOptions {
  WilcoxonConvention convention = WilcoxonConvention::kR;
  double tie_rel_tol = 1e-9;  // relative tolerance of the rounding rule (see the file comment)
};

struct WilcoxonResult {
  int n = 0;              // pairs
  int n_used = 0;         // pairs ranked (zeros dropped where the convention drops them)
  int n_zero = 0;         // zero differences (under the rounding rule)
  bool ties = false;      // tied |d| among the ranked differences
  double v = 0.0;         // W+ (R's V)
  double t = 0.0;         // min(W+, W-) (SciPy's two-sided statistic)
  double p = 1.0;         // two-sided
  double z = 0.0;         // normal approximation only (0 for exact)
  std::string method;     // "exact" or "normal"
  std::string zero_method = "wilcox";
  bool correction = false;  // continuity correction applied
  WilcoxonConvention convention = WilcoxonConvention::kR;
};

/// Throws slb::Error for samples of unequal length, fewer than 1 pair, non-finite values, or all
/// differences zero.
WilcoxonResult WilcoxonSignedRank(const std::vector<double>& a, const std::vector<double>& b,
                                  const WilcoxonOptions& options = {});

/// counts[w] = number of subsets of {1, ..., n} whose sum is w, w = 0..n(n+1)/2 (0 <= n <= 62).
std::vector<std::uint64_t> SignedRankCounts(int n);

}  // namespace slb::analysis
