// Metrics of one trial from its raw streams (paper sections II-B and III), on the motion-capture
// clock (the mocap frame times, ~100 Hz). Order of operations:
//  1. markers: every coordinate of every marker is low-pass filtered (zero-phase Butterworth,
//     MetricsParams) over each run of frames in which that marker is seen (runs.h); frames where
//     it is occluded stay occluded, short runs become occluded;
//  2. plates: F and M of each plate are filtered the same way over runs of finite samples, then
//     linearly interpolated onto the mocap times (bracketing samples at most 1.5 periods apart);
//  3. arm joints (arm_status, 1 kHz) are linearly interpolated onto the mocap times (not filtered;
//     bracketing samples at most max_arm_gap_s apart); joints are assumed unwrapped;
//  4. per mocap frame, from the filtered markers: SUP = mean of the hips' horizontal projections;
//     trunk = backpack cluster fit (model::EstimateBodyPose with the backpack's in_trunk);
//     system CoM = model::ComputeSystem (kTrunkAndLegs; with the backpack and arms when the
//     condition wears them, model::WearsBackpack: NoComp and Comp); CoM-SUP = |CoM_xy - SUP|;
//     CoP = model::CombinedCop of the filtered plates; CoP-SUP = |CoP - SUP|;
//     horizontal GRF on the body = -(sum of the plates' Fx, Fy) (plates store the force ON them).
// A frame is valid for CoM-SUP when both hips, >= 3 backpack markers and (with a backpack) every
// arm's joints are available; for CoP-SUP when both hips are seen and some plate is loaded.
// Invalid frames are dropped from the means (NaN in the series), never filled in. A metric whose
// valid frames are fewer than min_valid_fraction of the frames the trial should have (its duration
// x the mocap rate, or the frames present when more) is excluded (its mean is NaN and the reason
// says why, with the frames missing). Units: m, N, s.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "analysis/metrics/params.h"
#include "model/anthropometrics.h"
#include "model/backpack.h"
#include "model/marker_set.h"
#include "model/system_model.h"
#include "store/samples.h"

namespace slb::analysis {

/// The data files an analysis needs, loaded once (paths from MetricsParams, under slb::DataDir()).
struct StudyModels {
  model::MarkerSet marker_set;
  model::BackpackModel backpack;
  model::AnthropometricTable anthropometrics;
};
StudyModels LoadStudyModels(const MetricsParams& params);

/// One arm_status row as the metrics use it (joint positions only; 1 kHz, the largest stream).
using ArmJointSample = store::ArmJointSample;

/// The raw streams of one trial, as read from the store.
struct TrialInputs {
  std::vector<store::MocapFrame> mocap;
  std::vector<store::ForcePlateSample> plates;
  std::vector<ArmJointSample> arms;
  std::int64_t start_utime{0};  // t = 0 of the series (trial start, or the first frame)
  /// The trial's stored duration: the frames it should have are duration x the mocap rate, and the
  /// valid fractions count against those, not only the frames present (issue 22 finding 4).
  std::optional<double> duration_s;
};

struct TrialSeries {
  std::vector<double> t_s;        // mocap frame time from the trial start, s
  std::vector<double> sup_x, sup_y, com_x, com_y, cop_x, cop_y;  // world, m; NaN when invalid
  std::vector<double> com_sup_m;  // |CoM_xy - SUP|, NaN when invalid
  std::vector<double> cop_sup_m;  // |CoP - SUP|, NaN when invalid
  std::vector<double> grf_x_n, grf_y_n;  // horizontal GRF on the body, N; NaN when invalid
  int frames{0};
  int frames_expected{0};         // max(frames, round(duration_s x fs_hz)): the valid fractions' denominator
  int com_valid{0}, cop_valid{0}, grf_valid{0};
  double fs_hz{0.0};              // mocap rate estimated from the median frame step
  double com_sup_mean_m{0.0};     // NaN when excluded
  double cop_sup_mean_m{0.0};
  double com_sup_max_m{0.0};
  double cop_sup_max_m{0.0};
  bool com_excluded{false}, cop_excluded{false};
  std::string com_reason, cop_reason;  // why a metric was excluded (empty otherwise)
};

/// Computes the series and means of one trial (see the file comment). `participant` gives the
/// anthropometrics, `with_backpack` whether the backpack and arms are worn.
TrialSeries ComputeTrialMetrics(const StudyModels& models, const MetricsParams& params, double height_m,
                                double mass_kg, bool with_backpack, const TrialInputs& inputs);

}  // namespace slb::analysis
