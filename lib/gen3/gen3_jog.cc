#include "gen3/gen3_jog.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gen3/kortex/angles.h"

namespace slb::gen3 {
namespace {

std::string Num(double v, const char* unit) {
  char b[48];
  std::snprintf(b, sizeof b, "%.3f %s", v, unit);
  return b;
}

}  // namespace

model::JointTarget JogPlan::At(double t_s) const {
  const double D = to_rad - from_rad, T = duration_s;
  model::JointTarget x;
  if (T <= 0.0 || t_s >= T) {
    x.q = to_rad;
    return x;
  }
  const double t = std::max(0.0, t_s), w = M_PI / T;
  x.q = from_rad + D * 0.5 * (1.0 - std::cos(w * t));
  x.qd = D * 0.5 * w * std::sin(w * t);
  x.qdd = D * 0.5 * w * w * std::cos(w * t);
  return x;
}

JogPlan PlanJog(const model::ArmModel& model, const drivers::LimiterConfig& limits, int joint,
                double from_rad, double degrees, double speed_radps) {
  JogPlan p;
  p.joint = joint;
  p.from_rad = from_rad;
  if (joint < 1 || joint > model::kActiveJoints) {
    p.error = "--joint " + std::to_string(joint) + ": only J1-J4 move (the driver holds J5-J7)";
    return p;
  }
  if (!(std::abs(degrees) > 0.0 && std::abs(degrees) <= kJogMaxDegrees)) {
    p.error = "--degrees: expected a non-zero angle of at most " + Num(kJogMaxDegrees, "deg");
    return p;
  }
  if (!(speed_radps > 0.0 && speed_radps <= kJogMaxSpeedRadps)) {
    p.error = "--speed: expected (0, " + Num(kJogMaxSpeedRadps, "rad/s") + "]";
    return p;
  }
  const model::JointLimits& l = model.limits[static_cast<std::size_t>(joint - 1)];
  const double D = degrees * kortex::kDegToRad;
  p.to_rad = from_rad + D;
  if (!l.continuous()) {
    const double lo = l.lower_rad + limits.margin_rad, hi = l.upper_rad - limits.margin_rad;
    if (p.to_rad < lo || p.to_rad > hi) {
      p.error = "J" + std::to_string(joint) + " would go from " + Num(from_rad, "rad") + " to " +
                Num(p.to_rad, "rad") + ", outside its limits " + Num(l.lower_rad, "rad") + " .. " +
                Num(l.upper_rad, "rad") + " less the limiter's margin " + Num(limits.margin_rad, "rad") +
                " (data/robots/gen3.toml): a smaller --degrees, or the other direction";
      return p;
    }
  }
  const double A = kJogAccelerationFraction * l.acceleration_radps2;
  p.duration_s =
      std::max(M_PI * std::abs(D) / (2.0 * speed_radps), M_PI * std::sqrt(std::abs(D) / (2.0 * A)));
  p.peak_speed_radps = std::abs(D) * M_PI / (2.0 * p.duration_s);
  p.peak_accel_radps2 = std::abs(D) * M_PI * M_PI / (2.0 * p.duration_s * p.duration_s);
  return p;
}

Gen3JogReport RunGen3Jog(const Gen3JogOptions& options, const model::ArmModel& model,
                         const std::function<bool()>& stop) {
  Gen3JogReport report;
  const int j = options.joint - 1;
  drivers::ArmState measured;
  drivers::ArmCommand start;
  std::int64_t t0_us = 0, end_us = 0;  // the move's start; when the hold after it ends
  bool braking = false;
  const std::int64_t hold_us = static_cast<std::int64_t>(options.hold_s * 1e6);
  // Plan against the limits before anything moves; the start angle comes from the arm's first read.
  const auto cycle = [&](KortexGen3Driver& driver, std::int64_t k, std::int64_t now_us) {
    const bool fresh = driver.Read(now_us, &measured) == drivers::ReturnType::kOk;
    if (k == 0) {
      start.q = measured.q;
      report.plan = PlanJog(model, options.arm.limits, options.joint, measured.q[j], options.degrees,
                            options.speed_radps);
      if (!report.plan.error.empty()) return false;
      t0_us = now_us;
      end_us = now_us + static_cast<std::int64_t>(report.plan.duration_s * 1e6) + hold_us;
    }
    const double t = (now_us - t0_us) * 1e-6;
    const bool moving = !braking && !driver.faulted() && t < report.plan.duration_s;
    if (!braking && !driver.faulted() && t >= report.plan.duration_s) report.completed = true;
    if (!braking && (driver.faulted() || (stop && stop()))) {
      braking = true;  // from now on the limiter's braking ramp, then the hold
      report.stopped = !driver.faulted();
      end_us = std::min(end_us, now_us + hold_us);
    }
    drivers::ArmCommand c = start;
    const model::JointTarget x = report.plan.At(t);
    c.q[j] = x.q;
    c.qd[j] = x.qd;
    c.qdd[j] = x.qdd;
    c.utime_us = braking ? 0 : now_us;  // a command from time 0 is stale: the limiter brakes and holds
    if (fresh) {
      report.peak_measured_speed_radps = std::max(report.peak_measured_speed_radps, std::abs(measured.qd[j]));
      if (moving) {
        report.max_tracking_error_rad =
            std::max(report.max_tracking_error_rad, std::abs(measured.q[j] - x.q));
      }
    }
    driver.Write(now_us, c);
    return now_us < end_us;
  };
  RunServoing(options.arm, model, cycle, &report);
  report.reached_rad = measured.q[j];
  if (!report.plan.error.empty()) report.error = report.plan.error;
  return report;
}

}  // namespace slb::gen3
