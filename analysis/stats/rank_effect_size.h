// Effect sizes of the rank tests the report gives, each with its 95 % confidence interval:
//  - Wilcoxon signed-rank (paired): the matched-pairs rank-biserial correlation (Kerby 2014's
//    simple difference), r = (W+ - W-) / (W+ + W-) over the n non-zero differences
//    (W+ + W- = n (n + 1) / 2), in [-1, 1], positive when a > b. CI: Fisher z,
//    tanh(atanh(r) +- z_{(1+level)/2} SE), SE = sqrt((2n^3 + 3n^2 + n) / 6) / (n (n + 1) / 2),
//    as R effectsize::rank_biserial(paired = TRUE) ("normal" CI). At |r| = 1 (every difference of
//    one sign) atanh is infinite and the interval is the point [r, r]: `degenerate` says so.
//  - Friedman: Kendall's W = chi2 / (n (k - 1)) (friedman.h). CI: bootstrap percentile over the
//    rows (participants) as rcompanion::kendallW and effectsize::kendalls_w: B resamples of n rows
//    drawn with replacement (std::mt19937_64 seeded with `seed`, row = draw mod n), W of each
//    (resamples whose every row is tied have no W and are counted, not used), the (1 - level)/2
//    and (1 + level)/2 type-7 quantiles (lib/common/percentile.h) of the resampled W.
// Dimensionless.
#pragma once

#include <cstdint>
#include <vector>

#include "analysis/stats/wilcoxon.h"

namespace slb::analysis {

struct ConfidenceInterval {
  double level = 0.95;
  double low = 0.0;
  double high = 0.0;
};

struct RankBiserialResult {
  int n = 0;       // non-zero differences
  double r = 0.0;  // matched-pairs rank-biserial correlation
  ConfidenceInterval ci;
  bool degenerate = false;  // |r| = 1: the Fisher-z interval collapses to the point
};

/// From a signed-rank test's V = W+ and its zeros (WilcoxonResult::v, n, n_zero). Throws
/// slb::Error for no non-zero difference or a level outside (0, 1).
RankBiserialResult MatchedPairsRankBiserial(const WilcoxonResult& w, double level = 0.95);
/// The same from W+ and the number of non-zero differences.
RankBiserialResult MatchedPairsRankBiserial(double w_plus, int n_nonzero, double level = 0.95);

struct BootstrapOptions {
  int resamples = 2000;            // B
  std::uint64_t seed = 20251224;   // fixed: the same data give the same interval
  double level = 0.95;
};

struct BootstrapInterval {
  ConfidenceInterval ci;
  int resamples = 0;  // B drawn
  int undefined = 0;  // of which without a statistic (every row tied)
  std::uint64_t seed = 0;
};

/// Percentile bootstrap CI of Kendall's W of `columns` (friedman.h layout, rows resampled).
/// Throws slb::Error when Friedman(columns) does, for B < 100, a level outside (0, 1), or when
/// fewer than half the resamples have a W.
BootstrapInterval KendallWBootstrapCi(const std::vector<std::vector<double>>& columns,
                                      const BootstrapOptions& options = {});

}  // namespace slb::analysis
