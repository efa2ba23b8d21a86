#include "model/body_pose.h"

#include <Eigen/SVD>

#include "common/error.h"

namespace slb::model {

std::vector<std::string> BodyPose::MissingNames(const MarkerSet& set) const {
  std::vector<std::string> out;
  for (int i = 0; i < set.size(); ++i) {
    if (missing_mask & (std::uint64_t{1} << i)) out.push_back(set.markers[i].name);
  }
  return out;
}

void EstimateBodyPose(const MarkerSet& set, const Pose& backpack_in_trunk, const MarkerFrame& frame, BodyPose* out) {
  if (frame.size() != set.size() || frame.position.cols() != set.size()) {
    throw Error("motion-capture frame has " + std::to_string(frame.size()) + " markers, marker set '" + set.name +
                "' has " + std::to_string(set.size()));
  }
  BodyPose& b = *out;
  b.missing_mask = 0;
  for (int i = 0; i < set.size(); ++i) {
    if (!frame.Visible(i)) b.missing_mask |= std::uint64_t{1} << i;
  }
  b.hips_valid = frame.Visible(set.hip_left) && frame.Visible(set.hip_right);
  if (b.hips_valid) {
    b.hip_left = frame.position.col(set.hip_left);
    b.hip_right = frame.position.col(set.hip_right);
    b.sup = 0.5 * (Horizontal(b.hip_left) + Horizontal(b.hip_right));
  }

  // Kabsch: minimise sum |R m_i + t - x_i|^2 over visible backpack markers.
  Vec3 mean_m = Vec3::Zero(), mean_x = Vec3::Zero();
  int n = 0;
  for (int i : set.backpack) {
    if (!frame.Visible(i)) continue;
    mean_m += set.markers[i].in_backpack;
    mean_x += frame.position.col(i);
    ++n;
  }
  b.backpack_visible = n;
  b.trunk_valid = false;
  if (n >= 3) {
    mean_m /= n;
    mean_x /= n;
    Mat3 h = Mat3::Zero();
    for (int i : set.backpack) {
      if (!frame.Visible(i)) continue;
      h += (set.markers[i].in_backpack - mean_m) * (frame.position.col(i) - mean_x).transpose();
    }
    Eigen::JacobiSVD<Mat3> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
    // Rank check: the visible markers must not be collinear.
    if (svd.singularValues()(1) > 1e-10 * std::max(1.0, svd.singularValues()(0))) {
      Mat3 d = Mat3::Identity();
      d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
      const Mat3 r = svd.matrixV() * d * svd.matrixU().transpose();
      b.backpack.linear() = r;
      b.backpack.translation() = mean_x - r * mean_m;
      double sq = 0.0;
      for (int i : set.backpack) {
        if (!frame.Visible(i)) continue;
        sq += (b.backpack * set.markers[i].in_backpack - frame.position.col(i)).squaredNorm();
      }
      b.fit_rms_m = std::sqrt(sq / n);
      b.trunk = b.backpack * backpack_in_trunk.inverse();
      if (b.hips_valid) b.trunk.translation() = 0.5 * (b.hip_left + b.hip_right);
      b.trunk_valid = true;
    }
  }
}

}  // namespace slb::model
