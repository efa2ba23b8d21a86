// Motion capture at `rate_hz`: the marker set's markers placed on the body model (hips, backpack
// cluster, feet, finger), with Gaussian noise per coordinate, occlusions and latency. Occlusions
// are a two-state Markov process per marker (onset rate occlusion_rate_hz, mean duration
// occlusion_mean_duration_s); an occluded marker is flagged and its position set to NaN, never a
// repeated value. A frame captured at t is delivered at t + latency_s.
#pragma once

#include <array>
#include <cstdint>

#include "model/backpack.h"
#include "model/marker_set.h"
#include "sim/body.h"

namespace slb::sim {

class Mocap {
 public:
  /// `backpack_in_trunk`: where the marker cluster sits on the trunk (the backpack's frame, also
  /// worn without the backpack in HOnly).
  Mocap(const model::MarkerSet& set, const model::Pose& backpack_in_trunk, const MocapConfig& config, Rng* rng);

  /// Captures a frame of the body at time `utime_us` when one is due at the capture rate.
  void Capture(std::int64_t utime_us, const BodyState& body);
  /// The oldest captured frame whose delivery time (capture + latency) is <= now, if any.
  bool Poll(std::int64_t now_us, model::MarkerFrame* out);
  /// Positions of every marker on the body, noise-free and unoccluded (tests, ground truth).
  void TruePositions(const BodyState& body, model::MarkerFrame* out) const;
  std::int64_t period_us() const { return period_us_; }

 private:
  static constexpr int kQueue = 8;
  const model::MarkerSet& set_;
  model::Pose backpack_in_trunk_;
  MocapConfig config_;
  Rng* rng_;
  std::int64_t period_us_, latency_us_;
  std::int64_t next_capture_us_{0};
  std::array<model::MarkerFrame, kQueue> queue_;
  int head_{0}, count_{0};
  std::array<std::uint8_t, model::kMaxMarkers> occluded_{};
};

}  // namespace slb::sim
