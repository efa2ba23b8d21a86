// Plausibility of the feedback the lab's processes act on and record (issue 9: finite but absurd
// feedback, e.g. joint positions of 1e308 rad or a belt at 1e6 m/s, was forwarded into arm commands
// and stored as study data). Each check is "within the device's stated limits + a margin": a value
// outside cannot be a measurement of the device, so the receiver holds (the controller), refuses
// the row (the recorder) and says why. The margins are wide on purpose: they catch garbage and
// spoofing, not a joint a few hundredths of a radian past its soft limit.
// The checks write `why` only on failure and never allocate otherwise (the 1 kHz loops use them).
#pragma once

#include <string>

#include "drivers/arm_types.h"
#include "model/arm_model.h"
#include "model/force_plate.h"
#include "model/marker_set.h"

namespace slb::comm {

struct PlausibleBounds {
  double joint_margin_rad{0.2};        // past a joint's position limits
  double continuous_joint_rad{100.0};  // |q| of a continuous joint (multi-turn counts, ~16 turns)
  double velocity_factor{1.5};         // |qd| <= factor x velocity limit + 0.1 rad/s
  double torque_factor{3.0};           // |tau| <= factor x effort limit + 10 N m
  double lab_half_width_m{5.0};        // markers: |x|, |y| within this of the lab origin
  double lab_height_m{3.0};            // markers: z in [-0.5, this]
  double plate_force_n{20000.0};       // |F| of one plate (300 kg x 9.81 m/s^2 x ~7 of impact)
  double plate_moment_nm{20000.0};
  double belt_mps{0.6};                // |belt speed| (the protocols' maximum, 0.5 m/s, + margin)
  double trial_s{3600.0};              // a trial's duration (the protocols' trials last seconds; an hour is no trial)
};

bool PlausibleArm(const drivers::ArmState& s, const model::ArmModel& arm, const PlausibleBounds& b, std::string* why);
bool PlausibleMarkers(const model::MarkerFrame& f, const PlausibleBounds& b, std::string* why);
bool PlausiblePlate(const model::PlateReading& r, const PlausibleBounds& b, std::string* why);
bool PlausibleBelt(double speed_mps, const PlausibleBounds& b, std::string* why);
/// A trial's duration: finite, >= 0, at most b.trial_s (a recorder's or importer's, issue 22).
bool PlausibleDuration(double seconds, const PlausibleBounds& b, std::string* why);
/// An arm command the controller may publish: finite, positions inside the joint limits (plus
/// the bounds' margin), velocities inside the plausible band.
bool PlausibleCommand(const drivers::ArmCommand& c, const model::ArmModel& arm, const PlausibleBounds& b,
                      std::string* why);

}  // namespace slb::comm
