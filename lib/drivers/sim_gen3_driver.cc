#include "drivers/sim_gen3_driver.h"

namespace slb::drivers {

SimGen3Driver::SimGen3Driver(sim::Gen3Arm* arm, const model::ArmModel& model, const LimiterConfig& limits)
    : arm_(arm), limiter_(model, limits) {}

ReturnType SimGen3Driver::Configure() {
  if (arm_ == nullptr) return ReturnType::kError;
  lifecycle_ = Lifecycle::kInactive;
  return ReturnType::kOk;
}

ReturnType SimGen3Driver::Activate() {
  if (lifecycle_ == Lifecycle::kUnconfigured) return ReturnType::kError;
  lifecycle_ = Lifecycle::kActive;
  return ReturnType::kOk;
}

ReturnType SimGen3Driver::Deactivate() {
  if (lifecycle_ == Lifecycle::kUnconfigured) return ReturnType::kError;
  // Leaving active: brake to a hold from the last feedback.
  const sim::ArmFeedback& f = arm_->feedback();
  ArmState s;
  s.q = f.q;
  s.qd = f.qd;
  const ArmCommand hold = limiter_.Hold(0, s);
  arm_->Command(sim::ArmJointCommand{hold.q, hold.qd, hold.qdd});
  lifecycle_ = Lifecycle::kInactive;
  return ReturnType::kOk;
}

ReturnType SimGen3Driver::Read(std::int64_t now_us, ArmState* out) {
  if (lifecycle_ == Lifecycle::kUnconfigured) return ReturnType::kError;
  const sim::ArmFeedback& f = arm_->feedback();
  last_.utime_us = now_us;
  last_.q = f.q;
  last_.qd = f.qd;
  last_.tau = f.tau;
  *out = last_;
  return ReturnType::kOk;
}

ReturnType SimGen3Driver::Write(std::int64_t now_us, const ArmCommand& command) {
  if (lifecycle_ != Lifecycle::kActive) return ReturnType::kError;
  const sim::ArmFeedback& f = arm_->feedback();
  ArmState measured;
  measured.q = f.q;
  measured.qd = f.qd;
  const ArmCommand safe = limiter_.Apply(now_us, command, measured, &last_flags_);
  arm_->Command(sim::ArmJointCommand{safe.q, safe.qd, safe.qdd});
  return ReturnType::kOk;
}

}  // namespace slb::drivers
