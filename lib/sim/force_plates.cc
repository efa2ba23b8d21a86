#include "sim/force_plates.h"

#include <algorithm>

namespace slb::sim {

using model::Vec2;
using model::Vec3;

ForcePlates::ForcePlates(const ForcePlateConfig& config, Rng* rng) : config_(config), rng_(rng) {
  const double half_gap = 0.5 * config.belt_gap_m;
  origin_[0] = Vec3(0.0, half_gap + 0.25, 0.0);
  origin_[1] = Vec3(0.0, -half_gap - 0.25, 0.0);
}

std::array<model::PlateReading, kNumPlates> ForcePlates::Measure(const BodyState& body, bool noise) {
  // Lever rule along y between the feet (both stances have the left/front foot at larger y).
  const double y_l = body.ankle_left.y(), y_r = body.ankle_right.y();
  const double w_left = std::clamp((body.cop_m.y() - y_r) / (y_l - y_r), 0.0, 1.0);
  // Each foot's CoP: on its own line when both carry load, the whole CoP when one carries all.
  Vec2 cop_l(body.cop_m.x(), y_l), cop_r(body.cop_m.x(), y_r);
  if (w_left >= 1.0) cop_l = body.cop_m;
  if (w_left <= 0.0) cop_r = body.cop_m;
  // Free moment about z at the CoP: what is left of M_z after the force's moment about the origin.
  const Vec3 cop3(body.cop_m.x(), body.cop_m.y(), 0.0);
  const double tau_z = body.moment_nm.z() - cop3.cross(body.force_n).z();

  std::array<model::PlateReading, kNumPlates> out;
  const double share[kNumPlates] = {w_left, 1.0 - w_left};
  const Vec2 cop[kNumPlates] = {cop_l, cop_r};
  for (int i = 0; i < kNumPlates; ++i) {
    model::PlateReading& r = out[i];
    // Which plate a foot stands on follows from its y; the lever rule assigned the left foot to
    // plate 0 (y > 0). A foot across the gap would need splitting by its contact area: not modelled.
    r.origin_m = origin_[i];
    r.force_n = share[i] * body.force_n;
    const Vec3 arm(cop[i].x() - origin_[i].x(), cop[i].y() - origin_[i].y(), 0.0);
    r.moment_nm = arm.cross(r.force_n) + Vec3(0.0, 0.0, share[i] * tau_z);
    if (noise) {
      for (int k = 0; k < 3; ++k) {
        r.force_n[k] += config_.force_noise_sd_n * rng_->Normal();
        r.moment_nm[k] += config_.moment_noise_sd_nm * rng_->Normal();
      }
    }
  }
  return out;
}

}  // namespace slb::sim
