// `slb gen3 hold`: the first command that moves nothing but enters low-level servoing on a real
// arm (lib/gen3/BRINGUP.md, after the read-only `slb gen3 probe`). Session, low-level servoing
// entered as the arm enters it, hold the measured position for a number of seconds at 1 kHz
// through the whole driver (limiter included), restore single-level servoing, close the sessions.
// A quiet arm does not end it: gaps shorter than the driver's feedback budget are bridged and
// counted, a longer one latches the driver's fault (the arm holds, the hold goes on, exit 1).
// Stops early when `stop()` returns true.
#pragma once

#include <functional>
#include <string>

#include "gen3/gen3_bringup.h"

namespace slb::gen3 {

struct Gen3HoldOptions {
  BringupArm arm;  // its driver's hold_wrist_at_measured is forced on
  double seconds{5.0};
};

struct Gen3HoldReport : ServoingRun {};

/// Runs the hold on the Gen3 described by `options`, whose joint limits are `model`'s.
Gen3HoldReport RunGen3Hold(const Gen3HoldOptions& options, const model::ArmModel& model,
                           const std::function<bool()>& stop = {});

}  // namespace slb::gen3
