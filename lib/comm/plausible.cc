#include "comm/plausible.h"

#include <cmath>
#include <cstdio>

namespace slb::comm {
namespace {

bool Fail(std::string* why, const char* what, int index, double value) {
  if (why != nullptr) {
    char buf[160];
    if (index >= 0) {
      std::snprintf(buf, sizeof(buf), "implausible %s %d: %.6g", what, index, value);
    } else {
      std::snprintf(buf, sizeof(buf), "implausible %s: %.6g", what, value);
    }
    *why = buf;
  }
  return false;
}

bool JointPosition(double q, const model::JointLimits& l, const PlausibleBounds& b) {
  if (!std::isfinite(q)) return false;
  if (l.continuous()) return std::abs(q) <= b.continuous_joint_rad;
  return q >= l.lower_rad - b.joint_margin_rad && q <= l.upper_rad + b.joint_margin_rad;
}

bool JointVelocity(double qd, const model::JointLimits& l, const PlausibleBounds& b) {
  return std::isfinite(qd) && std::abs(qd) <= b.velocity_factor * l.velocity_radps + 0.1;
}

}  // namespace

bool PlausibleArm(const drivers::ArmState& s, const model::ArmModel& arm, const PlausibleBounds& b, std::string* why) {
  for (int j = 0; j < model::kArmJoints; ++j) {
    const model::JointLimits& l = arm.limits[static_cast<std::size_t>(j)];
    if (!JointPosition(s.q[j], l, b)) return Fail(why, "position (rad) of joint", j + 1, s.q[j]);
    if (!JointVelocity(s.qd[j], l, b)) return Fail(why, "velocity (rad/s) of joint", j + 1, s.qd[j]);
    if (!std::isfinite(s.tau[j]) || std::abs(s.tau[j]) > b.torque_factor * l.effort_nm + 10.0) {
      return Fail(why, "torque (N m) of joint", j + 1, s.tau[j]);
    }
  }
  return true;
}

bool PlausibleCommand(const drivers::ArmCommand& c, const model::ArmModel& arm, const PlausibleBounds& b,
                      std::string* why) {
  for (int j = 0; j < model::kArmJoints; ++j) {
    const model::JointLimits& l = arm.limits[static_cast<std::size_t>(j)];
    if (!JointPosition(c.q[j], l, b)) return Fail(why, "commanded position (rad) of joint", j + 1, c.q[j]);
    if (!JointVelocity(c.qd[j], l, b)) return Fail(why, "commanded velocity (rad/s) of joint", j + 1, c.qd[j]);
    if (!std::isfinite(c.qdd[j])) return Fail(why, "commanded acceleration (rad/s^2) of joint", j + 1, c.qdd[j]);
  }
  return true;
}

bool PlausibleMarkers(const model::MarkerFrame& f, const PlausibleBounds& b, std::string* why) {
  for (int i = 0; i < f.size(); ++i) {
    if (!f.Visible(i)) continue;
    const double x = f.position(0, i), y = f.position(1, i), z = f.position(2, i);
    if (std::abs(x) > b.lab_half_width_m) return Fail(why, "x (m) of marker", i, x);
    if (std::abs(y) > b.lab_half_width_m) return Fail(why, "y (m) of marker", i, y);
    if (z < -0.5 || z > b.lab_height_m) return Fail(why, "z (m) of marker", i, z);
  }
  return true;
}

bool PlausiblePlate(const model::PlateReading& r, const PlausibleBounds& b, std::string* why) {
  if (!r.force_n.allFinite() || r.force_n.norm() > b.plate_force_n) return Fail(why, "plate force |F| (N)", -1, r.force_n.norm());
  if (!r.moment_nm.allFinite() || r.moment_nm.norm() > b.plate_moment_nm) {
    return Fail(why, "plate moment |M| (N m)", -1, r.moment_nm.norm());
  }
  if (!r.origin_m.allFinite() || r.origin_m.norm() > b.lab_half_width_m) return Fail(why, "plate origin |o| (m)", -1, r.origin_m.norm());
  return true;
}

bool PlausibleBelt(double speed_mps, const PlausibleBounds& b, std::string* why) {
  if (!std::isfinite(speed_mps) || std::abs(speed_mps) > b.belt_mps) return Fail(why, "belt speed (m/s)", -1, speed_mps);
  return true;
}

bool PlausibleDuration(double seconds, const PlausibleBounds& b, std::string* why) {
  if (!std::isfinite(seconds) || seconds < 0 || seconds > b.trial_s) return Fail(why, "trial duration (s)", -1, seconds);
  return true;
}

}  // namespace slb::comm
