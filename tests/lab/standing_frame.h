// A motion-capture frame of a participant whose trunk pitches rigidly about the hips, and the
// CoM-SUP distance of the paper's model for it in closed form (FACTS.md section 2, Winter): with the
// legs straight below the hips, only the trunk's CoM moves off the SUP, by its distance from the
// hips times sin(tilt), weighted by its share of the mass the model counts (trunk and legs; head
// and arms neglected, paper assumption ii).
#pragma once

#include <cmath>

#include "model/backpack.h"
#include "model/marker_set.h"
#include "model/types.h"

namespace slb::lab::testing {

/// The trunk's frame: at the hips' midpoint `hips` (m, world), pitched by `tilt_rad` about world y.
inline model::Pose TrunkPose(const model::Vec3& hips, double tilt_rad) {
  model::Pose trunk = model::Pose::Identity();
  trunk.linear() = Eigen::AngleAxisd(tilt_rad, model::Vec3::UnitY()).toRotationMatrix();
  trunk.translation() = hips;
  return trunk;
}

/// The frame of `set`: hips 0.2 m apart about `hips`, the backpack cluster worn on the trunk where
/// BackpackModel::in_trunk and the marker set put it, the other markers (feet, finger) at fixed places.
inline model::MarkerFrame StandingFrame(const model::MarkerSet& set, const model::BackpackModel& backpack,
                                        const model::Vec3& hips, double tilt_rad) {
  const model::Pose cluster = TrunkPose(hips, tilt_rad) * backpack.in_trunk;
  model::MarkerFrame f(set.size());
  for (int i = 0; i < set.size(); ++i) {
    model::Vec3 p(0.1 * i, 0.0, 0.05);
    if (i == set.hip_left) p = hips + model::Vec3(0.0, 0.1, 0.0);
    if (i == set.hip_right) p = hips - model::Vec3(0.0, 0.1, 0.0);
    if (set.markers[static_cast<std::size_t>(i)].role == model::MarkerRole::kBackpack) {
      p = cluster * set.markers[static_cast<std::size_t>(i)].in_backpack;
    }
    f.position.col(i) = p;
  }
  return f;
}

/// FACTS.md section 2: trunk 0.497 of the mass with its CoM at 0.50 of its length from the hips,
/// length (0.818 - 0.530) of the height; each leg 0.161 of the mass. The body mass cancels.
inline double ClosedFormComSup(double height_m, double tilt_rad) {
  const double trunk_length_m = (0.818 - 0.530) * height_m;
  return 0.497 * 0.50 * trunk_length_m * std::abs(std::sin(tilt_rad)) / (0.497 + 2.0 * 0.161);
}

}  // namespace slb::lab::testing
