#include "lab/live_com_sup.h"

#include <limits>

namespace slb::lab {

LiveComSup::LiveComSup(const model::AnthropometricTable& table, double height_m, double mass_kg,
                       const std::optional<model::BackpackModel>& backpack, const model::MarkerSet& markers,
                       const model::Pose& cluster)
    : model_(model::PaperModel(table, height_m, mass_kg, backpack)),
      markers_(markers),
      cluster_(cluster),
      frame_(markers.size()) {
  for (auto& q : q_) q.setZero();
}

void LiveComSup::Frame(const model::MarkerFrame& frame) {
  frame_.utime_us = frame.utime_us;
  frame_.position = frame.position;
  frame_.occluded = frame.occluded;
  have_frame_ = true;
}

double LiveComSup::Value() {
  if (!have_frame_) return std::numeric_limits<double>::quiet_NaN();
  model::EstimateBodyPose(markers_, cluster_, frame_, &body_);
  if (!body_.hips_valid || !body_.trunk_valid) return std::numeric_limits<double>::quiet_NaN();
  model::ComputeSystem(model_, body_, q_, &data_);
  return (model::Horizontal(data_.com) - body_.sup).norm();
}

}  // namespace slb::lab
