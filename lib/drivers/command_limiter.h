// The arm's last line of safety, applied by every driver to every command:
//   - a command that is older than `stale_after_s`, or holds a non-finite number, is replaced by a
//     hold: brake to rest at the acceleration limit from the measured state (flag kHold);
//   - position targets are clamped into the joint limits minus `margin_rad`; velocity targets to the
//     velocity limit and, towards a position limit, to the braking curve v^2 <= 2 a d;
//     feed-forward accelerations to the acceleration limit (flag kClamped when anything changed).
#pragma once

#include <array>
#include <cstdint>

#include "drivers/arm_driver.h"

namespace slb::drivers {

struct LimiterConfig {
  double margin_rad{0.035};     // kept inside every position limit
  double stale_after_s{0.02};   // a command older than this is not applied
};

enum LimiterFlags : std::uint32_t { kLimiterOk = 0, kLimiterClamped = 1, kLimiterHold = 2, kLimiterInvalid = 4 };

class CommandLimiter {
 public:
  CommandLimiter(const model::ArmModel& model, const LimiterConfig& config);
  /// The command to send, given the measured state. Allocation-free.
  ArmCommand Apply(std::int64_t now_us, const ArmCommand& requested, const ArmState& measured, std::uint32_t* flags);
  /// Braking hold from the measured state.
  ArmCommand Hold(std::int64_t now_us, const ArmState& measured) const;
  std::uint64_t clamped_count() const { return clamped_; }
  std::uint64_t hold_count() const { return holds_; }
  double lower(int j) const { return lo_[j]; }
  double upper(int j) const { return hi_[j]; }

 private:
  std::array<model::JointLimits, model::kArmJoints> limits_;
  std::array<double, model::kArmJoints> lo_{}, hi_{};
  LimiterConfig config_;
  std::uint64_t clamped_{0}, holds_{0};
};

}  // namespace slb::drivers
