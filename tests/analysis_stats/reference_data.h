// FACTS.md section 4 reference data set: 10 participants x 3 conditions (columns c1, c2, c3).
#pragma once

#include <vector>

namespace slb::analysis::testing {

inline const std::vector<double> kC1 = {12.1, 10.4, 11.8, 9.7, 13.2, 10.9, 12.6, 11.1, 10.2, 12.9};
inline const std::vector<double> kC2 = {14.3, 11.9, 11.2, 12.5, 14.8, 12.0, 13.1, 10.8, 12.9, 13.7};
inline const std::vector<double> kC3 = {15.2, 13.8, 14.1, 12.9, 13.9, 14.6, 15.8, 12.2, 13.5, 16.1};

}  // namespace slb::analysis::testing
