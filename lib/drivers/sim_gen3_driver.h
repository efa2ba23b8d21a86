// The simulated Gen3 backend of ArmDriver: reads the virtual lab's arm, writes to it through the
// CommandLimiter. The arm belongs to the lab; the driver only borrows it.
#pragma once

#include "drivers/arm_driver.h"
#include "drivers/command_limiter.h"
#include "sim/gen3_arm.h"

namespace slb::drivers {

class SimGen3Driver final : public ArmDriver {
 public:
  SimGen3Driver(sim::Gen3Arm* arm, const model::ArmModel& model, const LimiterConfig& limits);
  ReturnType Configure() override;
  ReturnType Activate() override;
  ReturnType Deactivate() override;
  ReturnType Read(std::int64_t now_us, ArmState* out) override;
  ReturnType Write(std::int64_t now_us, const ArmCommand& command) override;
  std::uint32_t last_flags() const { return last_flags_; }
  const CommandLimiter& limiter() const { return limiter_; }

 private:
  sim::Gen3Arm* arm_;
  CommandLimiter limiter_;
  ArmState last_{};
  std::uint32_t last_flags_{0};
};

}  // namespace slb::drivers
