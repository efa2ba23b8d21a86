// The occlusion rule of the analysis, in one place (README.md "Occlusions"):
//  - a run is a maximal stretch of consecutive samples that are all valid (marker seen, force
//    finite) with no time gap between neighbours larger than max_gap_us;
//  - each run is filtered on its own (zero-phase, FiltFilt); nothing is interpolated across a gap;
//  - a run too short for the filter's padding (<= pad samples) is declared invalid, not kept raw.
// Linear resampling (arm joints, 1 kHz -> mocap times) uses the two samples that bracket the
// target time and only when they are at most max_gap_us apart; otherwise the target is invalid.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "analysis/filter/butterworth.h"

namespace slb::analysis {

/// Runs [begin, end) of valid samples (see the file comment). `utime` is ascending, µs.
std::vector<std::pair<int, int>> ValidRuns(const std::vector<std::uint8_t>& valid,
                                           const std::vector<std::int64_t>& utime, std::int64_t max_gap_us);

/// Zero-phase filters `x` in place over each run; samples of runs no longer than the pad length
/// are set invalid in `valid` (and left as they were in x). Invalid samples are not touched.
void FilterRuns(const TransferFunction& tf, PadConvention pad, const std::vector<std::pair<int, int>>& runs,
                std::vector<double>* x, std::vector<std::uint8_t>* valid);

/// Linear interpolation weights for target time t in the ascending `times`: on success sets
/// i0 (and i0 + 1, unless t equals times[i0]) and the weight w of sample i0 + 1. `cursor` is a
/// search hint for ascending targets (start it at 0). False when t is outside the samples or its
/// bracketing samples are more than max_gap_us apart.
bool Bracket(const std::vector<std::int64_t>& times, std::int64_t t, std::int64_t max_gap_us, std::size_t* cursor,
             std::size_t* i0, double* w);

}  // namespace slb::analysis
