// LiveStatus::com_sup_m, defined once for every executor: the horizontal distance from the SUP
// to the system CoM that the paper's analysis model gives on the last motion-capture frame —
// what the lab can know, so the in-process lab shows what the real one would:
//   SUP = the mean of the hip markers' horizontal projections (model/body_pose.h),
//   CoM = model::PaperModel for this participant (trunk and legs by Winter's table, head and arms
//         neglected: paper assumption ii; with the backpack in NoComp and Comp, its fixed parts and
//         its arms at their last measured joint angles), placed by the frame's hips and the trunk
//         frame of the backpack cluster (Kabsch fit),
//   com_sup_m = |CoM_xy - SUP|, m; NaN before the first frame and while the hips or the backpack
//         cluster are not seen.
// Not the controller's estimate (the Kalman filter's, published on SLB_CONTROLLER_STATUS), nor the
// simulator's true CoM (sim_trial.h SimTrialStats::mean_com_sup_true_m), and the same as the
// analysis's per-frame CoM-SUP before its low-pass filter (analysis/metrics/trial_metrics.h).
#pragma once

#include <array>
#include <optional>

#include "model/anthropometrics.h"
#include "model/backpack.h"
#include "model/body_pose.h"
#include "model/marker_set.h"
#include "model/system_model.h"
#include "model/types.h"

namespace slb::lab {

class LiveComSup {
 public:
  /// `backpack`: the backpack worn (NoComp, Comp), or nothing (HOnly); `markers` and `cluster`
  /// (BackpackModel::in_trunk: the marker cluster is worn in HOnly too) must outlive this.
  LiveComSup(const model::AnthropometricTable& table, double height_m, double mass_kg,
             const std::optional<model::BackpackModel>& backpack, const model::MarkerSet& markers,
             const model::Pose& cluster);
  /// A new motion-capture frame (of the marker set's size; copied without allocating).
  void Frame(const model::MarkerFrame& frame);
  /// The last frame was not usable (did not decode, implausible): NaN until the next one.
  void Clear() { have_frame_ = false; }
  /// Arm a's last measured joint angles.
  void Arm(int a, const model::FullJoints& q) { q_[static_cast<std::size_t>(a)] = q; }
  /// com_sup_m on the last frame and joint angles (NaN: see above). Allocation-free.
  double Value();

 private:
  model::SystemModel model_;
  const model::MarkerSet& markers_;
  const model::Pose& cluster_;
  model::MarkerFrame frame_;
  bool have_frame_{false};
  std::array<model::FullJoints, model::kMaxArms> q_;
  model::BodyPose body_;
  model::SystemData data_;
};

}  // namespace slb::lab
