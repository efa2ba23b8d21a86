#include "sim/mocap.h"

#include <cmath>
#include <limits>

#include "common/error.h"

namespace slb::sim {

Mocap::Mocap(const model::MarkerSet& set, const model::Pose& backpack_in_trunk, const MocapConfig& config, Rng* rng)
    : set_(set), backpack_in_trunk_(backpack_in_trunk), config_(config), rng_(rng) {
  SLB_DEMAND(set.size() <= model::kMaxMarkers, "marker set too large");
  period_us_ = static_cast<std::int64_t>(std::llround(1e6 / config.rate_hz));
  latency_us_ = static_cast<std::int64_t>(std::llround(1e6 * config.latency_s));
  for (auto& f : queue_) f = model::MarkerFrame(set.size());
}

void Mocap::TruePositions(const BodyState& body, model::MarkerFrame* out) const {
  const model::Pose backpack = body.trunk * backpack_in_trunk_;
  for (int i = 0; i < set_.size(); ++i) {
    const model::MarkerSpec& m = set_.markers[i];
    model::Vec3 p = model::Vec3::Zero();
    switch (m.role) {
      case model::MarkerRole::kHipLeft: p = body.hip_left; break;
      case model::MarkerRole::kHipRight: p = body.hip_right; break;
      case model::MarkerRole::kBackpack: p = backpack * m.in_backpack; break;
      case model::MarkerRole::kHeelLeft: p = body.heel_left; break;
      case model::MarkerRole::kToeLeft: p = body.toe_left; break;
      case model::MarkerRole::kHeelRight: p = body.heel_right; break;
      case model::MarkerRole::kToeRight: p = body.toe_right; break;
      case model::MarkerRole::kFinger: p = body.finger; break;
      case model::MarkerRole::kOther: p = body.trunk.translation(); break;
    }
    out->position.col(i) = p;
    out->occluded[i] = 0;
  }
}

void Mocap::Capture(std::int64_t utime_us, const BodyState& body) {
  if (utime_us < next_capture_us_) return;
  next_capture_us_ = (next_capture_us_ == 0 ? utime_us : next_capture_us_) + period_us_;
  if (count_ == kQueue) {  // the consumer fell behind: drop the oldest frame
    head_ = (head_ + 1) % kQueue;
    --count_;
  }
  model::MarkerFrame& f = queue_[(head_ + count_) % kQueue];
  ++count_;
  TruePositions(body, &f);
  f.utime_us = utime_us;
  const double dt = 1.0 / config_.rate_hz;
  const double p_onset = 1.0 - std::exp(-config_.occlusion_rate_hz * dt);
  const double p_end = 1.0 - std::exp(-dt / config_.occlusion_mean_duration_s);
  for (int i = 0; i < set_.size(); ++i) {
    if (occluded_[i]) {
      if (rng_->Uniform() < p_end) occluded_[i] = 0;
    } else if (rng_->Uniform() < p_onset) {
      occluded_[i] = 1;
    }
    f.occluded[i] = occluded_[i];
    if (occluded_[i]) {
      f.position.col(i).setConstant(std::numeric_limits<double>::quiet_NaN());
    } else {
      for (int k = 0; k < 3; ++k) f.position(k, i) += config_.noise_sd_m * rng_->Normal();
    }
  }
}

bool Mocap::Poll(std::int64_t now_us, model::MarkerFrame* out) {
  if (count_ == 0 || queue_[head_].utime_us + latency_us_ > now_us) return false;
  const model::MarkerFrame& f = queue_[head_];
  out->utime_us = f.utime_us;
  out->position = f.position;  // same size: no allocation
  out->occluded = f.occluded;
  head_ = (head_ + 1) % kQueue;
  --count_;
  return true;
}

}  // namespace slb::sim
