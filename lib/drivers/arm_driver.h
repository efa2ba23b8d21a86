// The arm hardware interface, in the style of ros2_control's hardware components: a lifecycle
// (configure -> activate -> read/write at 1 kHz -> deactivate), a small status enum, non-copyable.
//
// The base class keeps the interface's promises, so no backend can forget them: the public
// methods are not virtual; they check the lifecycle and pass every command through the
// CommandLimiter (command_limiter.h) before the backend's DoWrite sees it. A backend implements
// only DoConfigure / DoActivate / DoDeactivate / DoRead / DoWrite. A backend that detects a fault
// (lost feedback, an actuator fault) calls LatchFault: from then on every Write sends the braking
// hold, whatever is asked, until the driver is deactivated and activated again (never an
// automatic clear). A backend whose feedback is missing for less than its budget calls
// BridgeGap(true) from DoRead: until it calls BridgeGap(false), every Write sends the limiter's
// bridge (the previous command repeated at rest, or the braking hold continued), so no command
// computed without the arm's feedback reaches it and the return to the controller's command is
// step-capped like any other.
//
// Each cycle: Read (the measured state the limiter uses), then Write.
// Backends: the Gen3's, in lib/gen3 (the simulated arm, sim_gen3_driver.h; the real one over
// Kortex, kortex_gen3_driver.h).
#pragma once

#include <cstdint>
#include <string>

#include "drivers/command_limiter.h"
#include "drivers/arm_types.h"
#include "model/arm_model.h"

namespace slb::drivers {

enum class ReturnType { kOk, kError };
enum class Lifecycle { kUnconfigured, kInactive, kActive };

class ArmDriver {
 public:
  ArmDriver(const model::ArmModel& model, const LimiterConfig& limits);
  ArmDriver(const ArmDriver&) = delete;
  ArmDriver& operator=(const ArmDriver&) = delete;
  virtual ~ArmDriver() = default;

  /// kUnconfigured -> kInactive.
  ReturnType Configure();
  /// kInactive -> kActive; clears a latched fault, any hold or bridge and the limiter's previous
  /// command (the first step starts from the measured position).
  ReturnType Activate();
  /// kActive -> kInactive: sends the braking hold's stop point from the last measured state first.
  ReturnType Deactivate();
  /// Latest feedback (kError when unconfigured or the link is down).
  ReturnType Read(std::int64_t now_us, ArmState* out);
  /// Sends `command` through the limiter (kError, nothing sent, when not active). After a latched
  /// fault the braking hold is sent instead.
  ReturnType Write(std::int64_t now_us, const ArmCommand& command);

  Lifecycle lifecycle() const { return lifecycle_; }
  /// The limiter's flags of the last Write (LimiterFlags; kLimiterHold during a latched fault,
  /// kLimiterBridged while bridging a gap).
  std::uint32_t last_flags() const { return last_flags_; }
  const CommandLimiter& limiter() const { return limiter_; }
  bool faulted() const { return !fault_.empty(); }
  /// Why the driver latched its fault (empty when it has not).
  const std::string& fault() const { return fault_; }

 protected:
  virtual ReturnType DoConfigure() = 0;
  virtual ReturnType DoActivate() = 0;
  virtual ReturnType DoDeactivate() = 0;
  virtual ReturnType DoRead(std::int64_t now_us, ArmState* out) = 0;
  /// `safe` has passed the limiter.
  virtual ReturnType DoWrite(std::int64_t now_us, const ArmCommand& safe) = 0;
  /// Latches a fault (the first reason is kept): the arm brakes and holds from now on.
  void LatchFault(const std::string& reason);
  /// Starts (true) or ends (false) bridging a gap in the feedback (see above).
  void BridgeGap(bool in_gap) { bridging_ = in_gap; }
  bool bridging() const { return bridging_; }
  const ArmState& measured() const { return measured_; }

 private:
  CommandLimiter limiter_;
  Lifecycle lifecycle_{Lifecycle::kUnconfigured};
  ArmState measured_{};
  std::uint32_t last_flags_{0};
  bool bridging_{false};
  std::string fault_;
};

}  // namespace slb::drivers
