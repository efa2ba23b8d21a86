// The arm's last line of safety, applied by the ArmDriver base class to every command:
//   - a command that is older than `stale_after_s` (or dated in the future), or holds a
//     non-finite number, is replaced by a braking hold (flag kHold): on the first held tick each
//     joint's braking ramp is fixed from the measured state (model/braking.h: constant
//     deceleration at the joint's acceleration limit), and every held tick after that samples the
//     same ramp, so the joint stops within v^2 / (2 a) of where braking began; a fresh valid
//     command ends the hold;
//   - position targets are clamped into the joint limits minus `margin_rad`; velocity targets to the
//     velocity limit and, towards a position limit, to the braking curve v^2 <= 2 a d;
//     feed-forward accelerations to the acceleration limit (flag kClamped when anything changed);
//   - the step cap: no position target moves further than
//         |q_k - q_{k-1}| <= v_max (1 + step_margin) cycle_s
//     from the limiter's previous output q_{k-1} (flag kStepCapped), whatever the controller sends: a
//     stream of positions one cycle apart is never faster than the joint's velocity limit plus the
//     margin, so no jump (a controller bug, a command after a hold, a skipped command) reaches the
//     arm in one cycle. The first command after Reset steps from the measured position. A braking
//     hold starts at the measured state by design (where the arm is, not where it was told to be);
//     the return from a hold to the controller's command is capped like any other step;
//   - Bridge (a backend that lost its feedback for less than its budget): the previous output
//     repeated at rest (qd = qdd = 0), or the braking hold continued when one is under way.
#pragma once

#include <array>
#include <cstdint>

#include "drivers/arm_types.h"
#include "model/braking.h"
#include "model/types.h"

namespace slb::drivers {

struct LimiterConfig {
  double margin_rad{0.035};     // kept inside every position limit
  double stale_after_s{0.02};   // a command older than this is not applied
  double cycle_s{model::kControlPeriodS};  // the command period the step cap assumes, s
  double step_margin{0.1};      // the step cap's allowance above v_max * cycle_s (a fraction)
};

enum LimiterFlags : std::uint32_t {
  kLimiterOk = 0,
  kLimiterClamped = 1,
  kLimiterHold = 2,
  kLimiterInvalid = 4,
  kLimiterStepCapped = 8,
  kLimiterBridged = 16,
};

class CommandLimiter {
 public:
  CommandLimiter(const model::ArmModel& model, const LimiterConfig& config);
  /// The command to send, given the measured state. Allocation-free.
  ArmCommand Apply(std::int64_t now_us, const ArmCommand& requested, const ArmState& measured, std::uint32_t* flags);
  /// The braking hold at `now_us`: starts the ramps from `measured` when not already holding,
  /// else samples the ramps fixed when the hold began.
  ArmCommand Hold(std::int64_t now_us, const ArmState& measured);
  /// The previous output again at rest, or the hold's ramp when holding (see above).
  ArmCommand Bridge(std::int64_t now_us, const ArmState& measured);
  /// Ends a hold (the next Hold starts new ramps).
  void Release() { holding_ = false; }
  /// Ends a hold and forgets the previous output (activation: the next step starts from the
  /// measured position).
  void Reset() {
    holding_ = false;
    has_last_ = false;
  }
  bool holding() const { return holding_; }
  /// The largest position step the cap lets joint j take in one cycle, rad.
  double max_step(int j) const { return max_step_[j]; }
  /// Where joint j comes to rest in the current hold.
  double hold_stop(int j) const;
  std::uint64_t clamped_count() const { return clamped_; }
  std::uint64_t hold_count() const { return holds_; }
  std::uint64_t step_capped_count() const { return step_capped_; }
  double lower(int j) const { return lo_[j]; }
  double upper(int j) const { return hi_[j]; }

 private:
  std::array<model::JointLimits, model::kArmJoints> limits_;
  std::array<double, model::kArmJoints> lo_{}, hi_{}, max_step_{};
  LimiterConfig config_;
  std::uint64_t clamped_{0}, holds_{0}, step_capped_{0};
  bool has_last_{false};
  model::FullJoints last_q_{model::FullJoints::Zero()};  // the previous output's positions
  bool holding_{false};
  std::int64_t hold_start_us_{0};
  std::array<model::BrakeRamp, model::kArmJoints> ramps_{};
};

}  // namespace slb::drivers
