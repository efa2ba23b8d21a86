// A Gen3 arm with its brakes off and zero commanded torque: the rigid-body dynamics of
// arm_dynamics.h integrated by classical fourth-order Runge-Kutta at the sim step.
//
// Joints can be locked (brakes on: qd = qdd = 0, the brake carries whatever torque it takes) or
// free. Free joints feel only gravity, the inertial coupling, an optional viscous damping
// tau_j = -b_j qd_j and, if enabled, their position limits: a step in which a joint crosses a limit
// is cut at the crossing (found by regula falsi), the joint is put on its limit and stopped by a perfectly inelastic joint-space impulse (qd += lambda M^-1 e_j,
// lambda chosen so qd_j = 0; the other free joints keep the momentum the impulse leaves them).
// A joint resting on its limit is held there (like a locked joint) for every step in which the
// limit's reaction torque pushes away from the limit, and released as soon as it would have to pull.
// The mount is fixed to the backpack, whose pose orients gravity; the backpack's own acceleration
// is not fed in (a fixed or slowly moving base). This is a separate model from Gen3Arm (the servo
// the controller drives), which it does not change.
//
// Step allocates nothing.
#pragma once

#include "sim/arm_dynamics.h"
#include "sim/gen3_arm.h"

namespace slb::sim {

struct FreeSwingConfig {
  JointMask free{kAllJointsFree};
  std::array<double, model::kArmJoints> damping_nms{};  // viscous, N m s / rad; 0 = none
  bool joint_limits{true};  // stop at the robot file's position limits
};

class FreeSwingArm {
 public:
  FreeSwingArm(const model::ArmModel& model, const ArmInertias& inertias, const FreeSwingConfig& config,
               double dt_s);

  /// Places the arm at q (clamped into the limits if they are on) with velocity qd (locked joints
  /// get qd = 0); clears the counters.
  void Reset(const model::FullJoints& q, const model::FullJoints& qd = model::FullJoints::Zero());
  /// Advances one step of dt; `backpack_world` orients gravity.
  void Step(const model::Pose& backpack_world);

  const model::FullJoints& q() const { return q_; }
  const model::FullJoints& qd() const { return qd_; }
  /// Joint torques after the last step: 0 (or the damping torque) on free joints, the brake torque
  /// (inverse dynamics) on locked ones. Positions, velocities and torques, undelayed.
  const ArmFeedback& feedback() const { return feedback_; }
  double time_s() const { return time_s_; }
  /// Energy dissipated by the damping since Reset (integrated with the state), J.
  double damping_loss_j() const { return damping_loss_j_; }
  /// Energy removed by limit impulses since Reset, J; and how many there were.
  double impact_loss_j() const { return impact_loss_j_; }
  int limit_hits() const { return limit_hits_; }
  /// T + V for gravity oriented by `backpack_world`.
  double Energy(const model::Pose& backpack_world) const;
  /// Gravity in the arm base frame for a backpack pose.
  model::Vec3 Gravity(const model::Pose& backpack_world) const;
  const ArmDynamics& dynamics() const { return dynamics_; }

 private:
  model::FullJoints Acceleration(const model::FullJoints& q, const model::FullJoints& qd,
                                 const model::Vec3& gravity, const JointMask& free) const;
  // The free joints that move this step: config_.free minus those resting on a limit.
  JointMask MovingJoints(const model::Vec3& gravity) const;
  double DampingPower(const model::FullJoints& qd) const;
  void Rk4(double h, const JointMask& moving, const model::Vec3& gravity);
  void Stop(int joint, const JointMask& moving);

  ArmDynamics dynamics_;
  FreeSwingConfig config_;
  double dt_s_;
  model::FullJoints q_{model::FullJoints::Zero()}, qd_{model::FullJoints::Zero()};
  ArmFeedback feedback_;
  double time_s_{0.0}, damping_loss_j_{0.0}, impact_loss_j_{0.0};
  int limit_hits_{0};
};

}  // namespace slb::sim
