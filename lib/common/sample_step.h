// The sampling step of a recorded time series, one rule for every reader of stamps (the analysis's
// filter rate, the C3D and Motion-BIDS exports' rates, the sway's gap check).
//
// A real recording repeats stamps (two force plates share an instant, a packet arrives twice) and
// may deliver one late (out of order). The rule: take the stamps in time order without repeats,
// the steps between neighbours, and their median (for an even count of steps, the upper of the two
// middle ones: element floor(n/2) of the sorted steps). So 0, 10, 10, 30, 20, 40 has the steps
// 10, 10, 10, 10 and the median step 10, and a late stamp never makes a negative or doubled step.
#pragma once

#include <cstdint>
#include <span>

namespace slb {

/// The median step [µs] of the stamps `utime` [µs] by the rule above; 0 when fewer than two of
/// them are distinct.
std::int64_t MedianStepUs(std::span<const std::int64_t> utime);

}  // namespace slb
