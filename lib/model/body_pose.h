// The body quantities the controller and the analysis derive from one motion-capture frame
// (paper II-B):
//   SUP       = mean of the left and right hip markers' horizontal projections;
//   backpack  = rigid fit (Kabsch / SVD, least squares) of the visible backpack markers to their
//               positions in the backpack frame; needs >= 3 visible, non-collinear markers;
//   trunk     = the trunk frame T, fixed to the backpack: R_T = R_B R_TB^T; its origin is the
//               midpoint of the hips (or, with a hip occluded, B's origin moved back by T->B).
// Missing markers are reported (bit i of `missing_mask` = marker i occluded or non-finite) and the
// quantities that need them are flagged invalid; nothing is silently replaced.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "model/backpack.h"
#include "model/marker_set.h"

namespace slb::model {

struct BodyPose {
  bool hips_valid{false};     // both hip markers visible
  bool trunk_valid{false};    // >= 3 backpack markers visible
  Vec3 hip_left{Vec3::Zero()}, hip_right{Vec3::Zero()};
  Vec2 sup{Vec2::Zero()};     // valid when hips_valid
  Pose backpack{Pose::Identity()};  // B in the world; valid when trunk_valid
  Pose trunk{Pose::Identity()};     // T in the world; valid when trunk_valid
  double fit_rms_m{0.0};            // RMS residual of the backpack fit
  std::uint64_t missing_mask{0};
  int backpack_visible{0};

  /// Names of the missing markers, for reports.
  std::vector<std::string> MissingNames(const MarkerSet& set) const;
};

/// Derives the body pose from a frame of `set`; `backpack_in_trunk` is BackpackModel::in_trunk
/// (without a backpack, HOnly, pass the same geometry: the marker cluster is then worn alone).
/// Allocation-free. Throws slb::Error when the frame's size does not match the set.
void EstimateBodyPose(const MarkerSet& set, const Pose& backpack_in_trunk, const MarkerFrame& frame, BodyPose* out);

}  // namespace slb::model
