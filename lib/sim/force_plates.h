// Force plates, one per belt of the split treadmill (left belt y > 0, right belt y < 0), each with
// its origin on the surface at the belt's centre line. The body's ground reaction (F, M about the
// world origin, CoP) is shared between the feet by the lever rule along the line joining them;
// each plate then reports its share of F and the moment about its own origin,
//   M_i = (CoP_i - O_i) x F_i + tau_z,i z,
// plus measurement noise. A lab recovers the CoP from these readings (model/force_plate.h).
#pragma once

#include <array>

#include "model/force_plate.h"
#include "sim/body.h"

namespace slb::sim {

inline constexpr int kNumPlates = 2;  // 0 = left belt, 1 = right belt

class ForcePlates {
 public:
  ForcePlates(const ForcePlateConfig& config, Rng* rng);
  /// Readings for the body's current state; noise-free when `noise` is false.
  std::array<model::PlateReading, kNumPlates> Measure(const BodyState& body, bool noise = true);
  const model::Vec3& origin(int i) const { return origin_[i]; }

 private:
  ForcePlateConfig config_;
  Rng* rng_;
  std::array<model::Vec3, kNumPlates> origin_;
};

}  // namespace slb::sim
