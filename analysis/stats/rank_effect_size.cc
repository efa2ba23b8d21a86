#include "analysis/stats/rank_effect_size.h"

#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <random>
#include <string>

#include "analysis/stats/friedman.h"
#include "common/error.h"
#include "common/percentile.h"

namespace slb::analysis {
namespace {

void CheckLevel(double level) {
  if (!(level > 0.0 && level < 1.0)) throw Error("confidence level must be in (0, 1), got " + std::to_string(level));
}

}  // namespace

RankBiserialResult MatchedPairsRankBiserial(double w_plus, int n_nonzero, double level) {
  CheckLevel(level);
  if (n_nonzero < 1) throw Error("rank-biserial correlation: no non-zero difference");
  RankBiserialResult out;
  out.n = n_nonzero;
  const double n = n_nonzero;
  const double total = n * (n + 1.0) / 2.0;  // W+ + W-
  out.r = (w_plus - (total - w_plus)) / total;
  out.ci.level = level;
  if (std::abs(out.r) >= 1.0) {
    out.r = std::copysign(1.0, out.r);
    out.ci.low = out.ci.high = out.r;
    out.degenerate = true;
    return out;
  }
  const double se = std::sqrt((2.0 * n * n * n + 3.0 * n * n + n) / 6.0) / total;
  const double z = boost::math::quantile(boost::math::normal_distribution<double>(), 0.5 + level / 2.0);
  out.ci.low = std::tanh(std::atanh(out.r) - z * se);
  out.ci.high = std::tanh(std::atanh(out.r) + z * se);
  return out;
}

RankBiserialResult MatchedPairsRankBiserial(const WilcoxonResult& w, double level) {
  return MatchedPairsRankBiserial(w.v, w.n - w.n_zero, level);
}

BootstrapInterval KendallWBootstrapCi(const std::vector<std::vector<double>>& columns,
                                      const BootstrapOptions& options) {
  CheckLevel(options.level);
  if (options.resamples < 100) throw Error("bootstrap: at least 100 resamples, got " + std::to_string(options.resamples));
  Friedman(columns);  // the data's own errors first
  const std::size_t k = columns.size(), n = columns.front().size();
  std::mt19937_64 rng(options.seed);
  std::vector<std::vector<double>> resample(k, std::vector<double>(n));
  std::vector<double> w;
  w.reserve(static_cast<std::size_t>(options.resamples));
  BootstrapInterval out;
  out.seed = options.seed;
  out.resamples = options.resamples;
  for (int b = 0; b < options.resamples; ++b) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t row = static_cast<std::size_t>(rng() % n);
      for (std::size_t j = 0; j < k; ++j) resample[j][i] = columns[j][row];
    }
    try {
      w.push_back(Friedman(resample).kendall_w);
    } catch (const Error&) {
      ++out.undefined;  // every drawn row tied: no W
    }
  }
  if (2 * out.undefined > options.resamples) {
    throw Error("bootstrap of Kendall's W: " + std::to_string(out.undefined) + " of " +
                std::to_string(options.resamples) + " resamples have every row tied");
  }
  out.ci.level = options.level;
  out.ci.low = Percentile(w, (1.0 - options.level) / 2.0);
  out.ci.high = Percentile(w, (1.0 + options.level) / 2.0);
  return out;
}

}  // namespace slb::analysis
