// What the experimenter is told when a trial over LCM faults: what happened, when, the belt's
// and the arms' state as their own status last said, and the next step (issue 25 item 2):
//
//   "slb-controller stopped publishing its status (nothing for 0.5 s on udpm://...), 3.2 s into
//    the trial. Belt: stopped, confirmed by its status. Arms: no commands from slb-controller,
//    so their drivers brake and hold; last arm status: active, active (0.4 s before the end).
//    Next: start or restart `slb-controller --session`, then Enter to retry (n = leave it for
//    later, q = quit)."
//
// Durations are printed as people write them (FormatDuration: "0.5 s", "3.2 s", "120 ms").
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "model/study.h"
#include "model/types.h"

namespace slb::lab {

/// Which part of the lab a fault is about: it decides the next step.
enum class FaultSource {
  kLab,         // slb-lab (no answer, silence, refused the trial, its own fault event)
  kController,  // slb-controller (not active, silence, its own fault event)
  kOther,       // the runner's own side (an exception, a malformed exchange)
};

/// The state at the end of a faulted trial, from the trial's own messages.
struct FaultState {
  std::string what;  // what happened, e.g. "slb-controller stopped publishing its status"
  FaultSource source{FaultSource::kOther};
  double at_s{-1};    // seconds into the trial (after the belt command); < 0: before the belt started
  std::string where;  // " (nothing for 0.5 s on URL)" and the like; may be empty
  bool belt_started{false};
  bool belt_stop_confirmed{false};  // the treadmill's status said |v| < 5 mm/s after the stop
  model::Condition condition{model::Condition::kHOnly};
  bool controller_heard{false};   // the controller's status was heard in this trial
  bool controller_silent{false};  // ... and then stopped (or the fault is the controller's)
  int num_arms{0};
  std::array<int, model::kMaxArms> arm_state{};  // per arm: the last arm_status_t.state (-1: none heard)
  double arm_status_age_s{-1};                   // since the last arm status at the end (< 0: none heard)
};

/// "0.5 s", "3.2 s", "12 s", "120 ms": one or two significant digits as a person writes them.
std::string FormatDuration(double seconds);

/// The arm status word of arm_status_t.state: "unconfigured", "inactive", "active", "fault".
std::string ArmStateWord(int state);

/// The sentences for the operator (see the file comment).
std::string DescribeFault(const FaultState& s);

}  // namespace slb::lab
