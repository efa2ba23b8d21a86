#include "drivers/arm_driver.h"

namespace slb::drivers {

ArmDriver::ArmDriver(const model::ArmModel& model, const LimiterConfig& limits) : limiter_(model, limits) {}

ReturnType ArmDriver::Configure() {
  if (lifecycle_ != Lifecycle::kUnconfigured) return ReturnType::kError;
  if (DoConfigure() != ReturnType::kOk) return ReturnType::kError;
  lifecycle_ = Lifecycle::kInactive;
  return ReturnType::kOk;
}

ReturnType ArmDriver::Activate() {
  if (lifecycle_ != Lifecycle::kInactive) return ReturnType::kError;
  if (DoActivate() != ReturnType::kOk) return ReturnType::kError;
  fault_.clear();
  bridging_ = false;
  limiter_.Reset();
  lifecycle_ = Lifecycle::kActive;
  return ReturnType::kOk;
}

ReturnType ArmDriver::Deactivate() {
  if (lifecycle_ != Lifecycle::kActive) return lifecycle_ == Lifecycle::kInactive ? ReturnType::kOk : ReturnType::kError;
  ArmCommand stop = limiter_.Hold(measured_.utime_us, measured_);
  for (int j = 0; j < model::kArmJoints; ++j) {  // the ramp's end: where the joint comes to rest
    stop.q[j] = limiter_.hold_stop(j);
    stop.qd[j] = 0.0;
    stop.qdd[j] = 0.0;
  }
  DoWrite(measured_.utime_us, stop);
  limiter_.Reset();
  bridging_ = false;
  lifecycle_ = Lifecycle::kInactive;
  return DoDeactivate();
}

ReturnType ArmDriver::Read(std::int64_t now_us, ArmState* out) {
  if (lifecycle_ == Lifecycle::kUnconfigured) return ReturnType::kError;
  const ReturnType r = DoRead(now_us, out);
  if (r == ReturnType::kOk) measured_ = *out;
  return r;
}

ReturnType ArmDriver::Write(std::int64_t now_us, const ArmCommand& command) {
  if (lifecycle_ != Lifecycle::kActive) return ReturnType::kError;
  if (faulted()) {
    last_flags_ = kLimiterHold;
    return DoWrite(now_us, limiter_.Hold(now_us, measured_));
  }
  if (bridging_) {
    last_flags_ = kLimiterBridged;
    return DoWrite(now_us, limiter_.Bridge(now_us, measured_));
  }
  return DoWrite(now_us, limiter_.Apply(now_us, command, measured_, &last_flags_));
}

void ArmDriver::LatchFault(const std::string& reason) {
  if (fault_.empty()) fault_ = reason.empty() ? "fault" : reason;
}

}  // namespace slb::drivers
