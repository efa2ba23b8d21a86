// The treadmill belt: follows the commanded speed within an acceleration limit. Speeds are
// positive backward (the belt carries the feet towards -x), as the protocol states them.
#pragma once

#include "sim/population.h"
#include "sim/sim_config.h"

namespace slb::sim {

class Treadmill {
 public:
  Treadmill(const TreadmillConfig& config, Rng* rng) : config_(config), rng_(rng) {}
  void Command(double backward_speed_mps) { commanded_mps_ = backward_speed_mps; }
  /// Advances by dt: |dv/dt| <= acceleration_limit; displacement integrates the speed exactly.
  void Step(double dt_s);
  double commanded_mps() const { return commanded_mps_; }
  double speed_mps() const { return speed_mps_; }
  double acceleration_mps2() const { return accel_mps2_; }
  double displacement_m() const { return displacement_m_; }
  /// What the treadmill's encoder reports: speed plus measurement noise.
  double MeasuredSpeed() { return speed_mps_ + config_.speed_noise_sd_mps * rng_->Normal(); }

 private:
  TreadmillConfig config_;
  Rng* rng_;
  double commanded_mps_{0}, speed_mps_{0}, accel_mps2_{0}, displacement_m_{0};
};

}  // namespace slb::sim
