// Holm (1979) step-down adjustment of m p-values, as R's p.adjust(p, "holm"):
// sort ascending p_(1) <= ... <= p_(m); adjusted p_(i) = min(1, max_{j <= i} (m - j + 1) p_(j));
// returned in the input order. Reject H_(i) at family-wise level alpha iff adjusted p_(i) <= alpha.
#pragma once

#include <vector>

namespace slb::analysis {

/// Throws slb::Error for an empty list or a value outside [0, 1] (or NaN), naming its position.
std::vector<double> HolmAdjust(const std::vector<double>& p);

}  // namespace slb::analysis
