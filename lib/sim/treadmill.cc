#include "sim/treadmill.h"

#include <algorithm>

namespace slb::sim {

void Treadmill::Step(double dt_s) {
  const double max_dv = config_.acceleration_limit_mps2 * dt_s;
  const double dv = std::clamp(commanded_mps_ - speed_mps_, -max_dv, max_dv);
  displacement_m_ += (speed_mps_ + 0.5 * dv) * dt_s;
  speed_mps_ += dv;
  accel_mps2_ = dv / dt_s;
}

}  // namespace slb::sim
