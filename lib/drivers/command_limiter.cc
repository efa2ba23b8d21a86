#include "drivers/command_limiter.h"

#include <algorithm>
#include <cmath>

namespace slb::drivers {

CommandLimiter::CommandLimiter(const model::ArmModel& model, const LimiterConfig& config)
    : limits_(model.limits), config_(config) {
  for (int j = 0; j < model::kArmJoints; ++j) {
    lo_[j] = limits_[j].continuous() ? -1e9 : limits_[j].lower_rad + config.margin_rad;
    hi_[j] = limits_[j].continuous() ? 1e9 : limits_[j].upper_rad - config.margin_rad;
    max_step_[j] = limits_[j].velocity_radps * (1.0 + config.step_margin) * config.cycle_s;
  }
}

ArmCommand CommandLimiter::Hold(std::int64_t now_us, const ArmState& measured) {
  if (!holding_) {
    holding_ = true;
    hold_start_us_ = now_us;
    for (int j = 0; j < model::kArmJoints; ++j) {
      const double v = measured.qd.allFinite() ? measured.qd[j] : 0.0;
      const double q = measured.q.allFinite() ? measured.q[j] : 0.0;
      ramps_[j] = model::BrakeRamp(q, v, limits_[j].acceleration_radps2);
    }
  }
  ArmCommand c;
  c.utime_us = now_us;
  const double t = (now_us - hold_start_us_) * 1e-6;
  for (int j = 0; j < model::kArmJoints; ++j) {
    const model::JointTarget s = ramps_[j].At(t);
    c.q[j] = std::clamp(s.q, lo_[j], hi_[j]);
    c.qd[j] = s.qd;
    c.qdd[j] = s.qdd;
  }
  last_q_ = c.q;
  has_last_ = true;
  return c;
}

ArmCommand CommandLimiter::Bridge(std::int64_t now_us, const ArmState& measured) {
  if (holding_ || !has_last_) return Hold(now_us, measured);
  ArmCommand c;
  c.utime_us = now_us;
  c.q = last_q_;
  return c;
}

double CommandLimiter::hold_stop(int j) const { return std::clamp(ramps_[j].stop_rad(), lo_[j], hi_[j]); }

ArmCommand CommandLimiter::Apply(std::int64_t now_us, const ArmCommand& requested, const ArmState& measured,
                                 std::uint32_t* flags) {
  *flags = kLimiterOk;
  const bool finite = requested.q.allFinite() && requested.qd.allFinite() && requested.qdd.allFinite();
  const bool stale = now_us - requested.utime_us > static_cast<std::int64_t>(config_.stale_after_s * 1e6) ||
                     requested.utime_us > now_us + 1000;
  if (!finite || stale) {
    *flags = kLimiterHold | (finite ? 0u : static_cast<std::uint32_t>(kLimiterInvalid));
    ++holds_;
    return Hold(now_us, measured);
  }
  holding_ = false;
  if (!has_last_) last_q_ = measured.q.allFinite() ? measured.q : requested.q;
  ArmCommand c = requested;
  bool changed = false, capped = false;
  for (int j = 0; j < model::kArmJoints; ++j) {
    const model::JointLimits& l = limits_[j];
    // The step cap first, the position limits last: the limits win when the two disagree (an arm
    // measured outside its limits is brought back, never taken further out).
    double q = c.q[j];
    const double step_lo = last_q_[j] - max_step_[j], step_hi = last_q_[j] + max_step_[j];
    if (q < step_lo || q > step_hi) {
      q = std::clamp(q, step_lo, step_hi);
      capped = true;
    }
    q = std::clamp(q, lo_[j], hi_[j]);
    const double a = l.acceleration_radps2;
    const double v_hi = std::sqrt(2.0 * a * std::max(0.0, hi_[j] - measured.q[j]));
    const double v_lo = -std::sqrt(2.0 * a * std::max(0.0, measured.q[j] - lo_[j]));
    const double qd = std::clamp(std::clamp(c.qd[j], -l.velocity_radps, l.velocity_radps), v_lo, v_hi);
    const double qdd = std::clamp(c.qdd[j], -a, a);
    changed |= q != c.q[j] || qd != c.qd[j] || qdd != c.qdd[j];
    c.q[j] = q;
    c.qd[j] = qd;
    c.qdd[j] = qdd;
  }
  if (changed) {
    *flags |= kLimiterClamped;
    ++clamped_;
  }
  if (capped) {
    *flags |= kLimiterStepCapped;
    ++step_capped_;
  }
  last_q_ = c.q;
  has_last_ = true;
  return c;
}

}  // namespace slb::drivers
