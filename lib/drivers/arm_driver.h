// The arm hardware interface, in the style of ros2_control's hardware components: a lifecycle
// (configure -> activate -> read/write at 1 kHz -> deactivate), a small status enum, non-copyable.
// Backends: the simulated Gen3 (sim_gen3_driver.h); a Kortex backend is one more subclass that
// speaks BaseCyclic over UDP (FACTS §1) and needs no change elsewhere.
//
// Every backend passes each command through a CommandLimiter (command_limiter.h) before it reaches
// the arm: the arm stays inside its limits whatever the controller sends, and a stale or invalid
// command makes it brake to a hold.
#pragma once

#include <cstdint>

#include "model/arm_model.h"

namespace slb::drivers {

enum class ReturnType { kOk, kError };
enum class Lifecycle { kUnconfigured, kInactive, kActive };

/// Feedback of one arm (all 7 joints): rad, rad/s, N m.
struct ArmState {
  std::int64_t utime_us{0};
  model::FullJoints q{model::FullJoints::Zero()};
  model::FullJoints qd{model::FullJoints::Zero()};
  model::FullJoints tau{model::FullJoints::Zero()};
};

/// A joint command: position and velocity targets with a feed-forward acceleration.
struct ArmCommand {
  std::int64_t utime_us{0};  // when the controller issued it
  model::FullJoints q{model::FullJoints::Zero()};
  model::FullJoints qd{model::FullJoints::Zero()};
  model::FullJoints qdd{model::FullJoints::Zero()};
};

class ArmDriver {
 public:
  ArmDriver() = default;
  ArmDriver(const ArmDriver&) = delete;
  ArmDriver& operator=(const ArmDriver&) = delete;
  virtual ~ArmDriver() = default;

  virtual ReturnType Configure() = 0;
  virtual ReturnType Activate() = 0;
  virtual ReturnType Deactivate() = 0;
  /// Latest feedback (kError when unconfigured or the link is down).
  virtual ReturnType Read(std::int64_t now_us, ArmState* out) = 0;
  /// Sends a command through the limiter (kError, and the arm holds, when not active).
  virtual ReturnType Write(std::int64_t now_us, const ArmCommand& command) = 0;
  Lifecycle lifecycle() const { return lifecycle_; }

 protected:
  Lifecycle lifecycle_{Lifecycle::kUnconfigured};
};

}  // namespace slb::drivers
