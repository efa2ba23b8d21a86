#include "model/types.h"

namespace slb::model {

Mat3 RotationFromRpy(const Vec3& rpy_rad) {
  return (Eigen::AngleAxisd(rpy_rad.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy_rad.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy_rad.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

Pose MakePose(const Vec3& xyz_m, const Vec3& rpy_rad) {
  Pose p = Pose::Identity();
  p.linear() = RotationFromRpy(rpy_rad);
  p.translation() = xyz_m;
  return p;
}

}  // namespace slb::model
