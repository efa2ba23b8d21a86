// A simulated Gen3 arm at 1 kHz: a joint-space servo that tracks the commanded position, velocity
// and feed-forward acceleration with a critically damped second-order response (bandwidth
// servo_bandwidth_hz), within the joint limits: |qdd| <= acceleration limit, |qd| <= velocity
// limit, q inside the position limits minus a margin (reaching a limit stops the joint there).
// Feedback (q, qd, torque estimate) is delayed by feedback_delay_s. The torque estimate is the
// gravity torque of the moving links on each joint, tau_j = -M g z . dc/dq_j (the servo's own
// inertia torques are not modelled). The arm is a kinematic servo, not a free rigid-body dynamics.
#pragma once

#include <array>

#include "model/arm_model.h"
#include "sim/sim_config.h"

namespace slb::sim {

struct ArmJointCommand {
  model::FullJoints q{model::FullJoints::Zero()};
  model::FullJoints qd{model::FullJoints::Zero()};
  model::FullJoints qdd{model::FullJoints::Zero()};
};

struct ArmFeedback {
  model::FullJoints q{model::FullJoints::Zero()};
  model::FullJoints qd{model::FullJoints::Zero()};
  model::FullJoints tau{model::FullJoints::Zero()};
};

class Gen3Arm {
 public:
  Gen3Arm(const model::ArmModel& model, const ArmSimConfig& config, double dt_s);
  /// Places the arm at rest at q (clamped into its limits).
  void Reset(const model::FullJoints& q);
  void Command(const ArmJointCommand& c) { command_ = c; }
  /// Advances one step of dt. `backpack_world` orients gravity for the torque estimate.
  void Step(const model::Pose& backpack_world);
  const ArmFeedback& feedback() const { return delayed_[read_]; }
  const model::FullJoints& true_q() const { return q_; }
  const model::FullJoints& true_qd() const { return qd_; }
  double lower(int j) const { return lo_[j]; }
  double upper(int j) const { return hi_[j]; }

 private:
  static constexpr int kMaxDelay = 64;
  model::ArmModel model_;
  ArmSimConfig config_;
  double dt_s_;
  std::array<double, model::kArmJoints> lo_{}, hi_{};
  model::FullJoints q_{model::FullJoints::Zero()}, qd_{model::FullJoints::Zero()};
  ArmJointCommand command_;
  std::array<ArmFeedback, kMaxDelay> delayed_{};
  int delay_steps_{1}, write_{0}, read_{0};
  model::ArmData data_;
};

}  // namespace slb::sim
