// `slb gen3 jog`: the first motion of a real arm (lib/gen3/BRINGUP.md, the speed ladder). One of
// J1-J4 (J5-J7 are held by the driver) moves by a small angle on a smooth profile and holds:
//
//   x(t) = x0 + D (1 - cos(pi t / T)) / 2,   0 <= t <= T
//   v(t) = D pi / (2 T) sin(pi t / T),        a(t) = D pi^2 / (2 T^2) cos(pi t / T)
//   T = max(pi |D| / (2 V), pi sqrt(|D| / (2 A)))
//
// so the peak speed |D| pi / (2T) is at most the requested V and the peak acceleration
// |D| pi^2 / (2 T^2) at most A = kJogAccelerationFraction x the joint's acceleration limit (the
// limiter never has to clip it); a move too short to reach V peaks at sqrt(A |D| / 2) instead
// (|D| >= 2 V^2 / A reaches V: 20.4 deg for 0.5 rad/s on J1-J4, A = 0.9 x 1.56 rad/s^2). The target must lie
// inside the joint's limits minus the limiter's margin, checked before anything moves. Every command goes
// through the whole driver (limiter, step cap, lead limit). `stop()` (a key press, a signal) or a fault ends
// the move: the limiter's braking ramp brings the joint to rest (a fault: the driver's own hold),
// and the arm is held for hold_s in low-level servoing before single-level servoing is restored.
#pragma once

#include <functional>
#include <string>

#include "gen3/gen3_bringup.h"
#include "model/braking.h"

namespace slb::gen3 {

inline constexpr double kJogMaxDegrees = 30.0;    // the largest |D| a jog takes
inline constexpr double kJogMaxSpeedRadps = 0.5;  // the study's arm speed: the ladder's top
inline constexpr double kJogAccelerationFraction = 0.9;

/// The profile of one jog, or why there is none.
struct JogPlan {
  int joint{1};  // 1..4
  double from_rad{0}, to_rad{0};
  double duration_s{0};                     // T
  double peak_speed_radps{0};               // |D| pi / (2T)
  double peak_accel_radps2{0};              // |D| pi^2 / (2 T^2)
  std::string error;                        // "" when the jog may run
  model::JointTarget At(double t_s) const;  // clamped to [0, T]
};

/// The jog of `joint` (1-based) from `from_rad` by `degrees` at up to `speed_radps`, inside
/// `model`'s limits minus `limits.margin_rad`.
JogPlan PlanJog(const model::ArmModel& model, const drivers::LimiterConfig& limits, int joint,
                double from_rad, double degrees, double speed_radps);

struct Gen3JogOptions {
  BringupArm arm;  // its driver's hold_wrist_at_measured is forced on
  int joint{4};
  double degrees{5.0};
  double speed_radps{0.1};
  double hold_s{2.0};  // after the move (or the stop), still in low-level servoing
};

struct Gen3JogReport : ServoingRun {
  JogPlan plan;
  bool completed{false};  // the move ran to its end
  bool stopped{false};    // stop() ended it
  double reached_rad{0};  // the joint's last measured angle
  double peak_measured_speed_radps{0};
  double max_tracking_error_rad{0};  // |measured - commanded| of the joint during the move
};

/// Runs the jog on the Gen3 described by `options`, whose joint limits are `model`'s.
Gen3JogReport RunGen3Jog(const Gen3JogOptions& options, const model::ArmModel& model,
                         const std::function<bool()>& stop = {});

}  // namespace slb::gen3
