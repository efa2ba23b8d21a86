// Time normalisation of trials of different durations (Fig. 3A-C): each trial's series is
// resampled at u = 0, 1/(points - 1), ..., 1 of its own duration, t(u) = t_first + u (t_last -
// t_first), by linear interpolation between the bracketing frames (NaN when either is NaN: a gap is
// never bridged). Every trial then covers 0..100 %, so a mean over trials has no step where a
// shorter trial ends (it would in absolute time). Pointwise means are over the curves that have a
// value at that point (MeanOfAvailable), so a population mean is a continuous line wherever any
// participant has data (a gap in one curve, an occlusion, does not cut it), with the SD and the
// count beside it for a band.
#pragma once

#include <vector>

namespace slb::analysis {

inline constexpr int kNormalisedPoints = 201;  // 0, 0.5, ..., 100 % of the trial

/// `value` (same length as `t_s`, s increasing) at `points` equally spaced fractions of the trial.
/// All NaN for fewer than 2 frames or a zero duration.
std::vector<double> NormaliseTime(const std::vector<double>& t_s, const std::vector<double>& value,
                                  int points = kNormalisedPoints);

/// Pointwise statistics of equally long curves over the finite values at each point.
struct PointwiseStats {
  std::vector<double> mean;  // NaN where no curve has a value
  std::vector<double> sd;    // sample SD (divisor n - 1); NaN where fewer than 2 values
  std::vector<int> n;        // curves with a value
};
PointwiseStats MeanOfAvailable(const std::vector<std::vector<double>>& curves);

}  // namespace slb::analysis
