// The real Gen3 behind drivers::ArmDriver, over Kinova's Kortex protocol (lib/gen3/kortex; no vendor
// binary): low-level servoing at 1 kHz, one BaseCyclic.Refresh per cycle.
//
// Lifecycle (the base class checks it and applies the CommandLimiter to every command):
//   configure   TCP connect, CreateSession on TCP and UDP (credentials from the lab's credentials
//               file), GetArmState; an arm IN_FAULT is refused (clear it in Kinova's web app).
//   activate    the way Kinova's own clients enter low-level servoing: SetServoingMode(LOW_LEVEL),
//               then GetArmState (and, while it says otherwise, RefreshFeedback's active_state,
//               which ros2_kortex streams on) every servoing_poll_ms until
//               ARMSTATE_SERVOING_LOW_LEVEL (at most servoing_wait_ms; IN_FAULT or the wait running
//               out is an error naming the states seen and the setting); then ActuatorConfig.GetControlMode of every actuator (Jk =
//               device k), refused unless POSITION, the actuator named; RefreshFeedback; every
//               actuator's command starts at its measured position; J5-J7 must be within
//               held_tolerance_deg of their held angles (ArmModel::held_rad) unless
//               hold_wrist_at_measured, which holds them where they are. Any refusal restores
//               single-level servoing.
//   read        the answer to the previous cycle's Refresh (waiting at most feedback_wait_us):
//               degrees in [0, 360) -> rad unwrapped (a joint with limits in (-pi, pi]; a
//               continuous joint followed turn by turn), deg/s -> rad/s, N m.
//   write       one Refresh: J1-J4 from the limited command, J5-J7 at their held angles; rad ->
//               degrees in [0, 360); each position kept within max_lead_deg of the last measured
//               angle (a real actuator faults on a command far from where it is); frame id +1.
//   deactivate  the base's braking stop, then SetServoingMode(SINGLE_LEVEL) and CloseSession on
//               both connections.
// Feedback as the arm gives it (Kinova's examples count a failed Refresh and carry on:
// api_cpp/examples/108-Gen3_torque_control/01-torque_control_cyclic.cpp lines 282-301,
// 200-Actuator_low_level_control/01-actuator_low_level_velocity_control.cpp lines 208-215):
//   - a gap (Reads that find no answer) is bridged: the base class repeats the last command at rest
//     (drivers/arm_driver.h) and the gap is counted (gaps, longest_gap_ms, longest_gap_cycles);
//     only a gap longer than feedback_budget_ms latches a fault;
//   - WRONG_SERVOING_MODE before the first Refresh was served is "not yet" (a base that reports
//     SERVOING_LOW_LEVEL a little before its cyclic path takes commands; counted in not_yet,
//     bridged) for at most servoing_wait_ms from the first Read; after it, the arm left low-level
//     servoing: a fault.
// Faults (latched: the base class brakes and holds; never cleared automatically, not even by the
// arm's ClearFaults, which this driver never calls):
//   - no feedback for longer than feedback_budget_ms: "Gen3 at <address>: no feedback for 104 ms
//     (...)"; feedback that comes back is read again (no jump: the hold ramp continues from where
//     it was), but the fault stays until the driver is deactivated;
//   - an actuator's fault bank != 0, the base's fault bank != 0, ArmState IN_FAULT, or, once
//     served, any state but SERVOING_LOW_LEVEL (ros2_kortex counts SERVOING_READY in low-level as a
//     fault: kortex_driver/src/hardware_interface.cpp line 793, commit 1fdbef3);
//   - an error frame in answer to Refresh, a broken socket, the TCP session refused.
// Errors of lifecycle calls (error()) name the address and the call.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "drivers/arm_driver.h"
#include "gen3/kortex/arm_client.h"
#include "gen3/kortex/arm_config.h"
#include "gen3/kortex/latency_histogram.h"

namespace slb::gen3 {

/// The feedback budget when the lab config gives none: this many times the limiter's stale-command
/// timeout (LimiterConfig::stale_after_s, 20 ms: 100 ms). A command may be 20 ms old when the
/// driver applies it; the arm's answers may be missing five times as long (a burst of lost
/// datagrams, a late loop) before the trial faults, while the arm holds its last command, far
/// inside the arm's own connection_inactivity_timeout (2000 ms).
inline constexpr double kFeedbackBudgetPerStaleTimeout = 5.0;

struct KortexDriverConfig {
  /// Longest time without an answer from the arm before the fault, ms (the Read's clock); unset:
  /// kFeedbackBudgetPerStaleTimeout x the limiter's stale_after_s.
  std::optional<double> feedback_budget_ms{};
  std::int64_t feedback_wait_us{500};  // longest a Read waits for the answer to the last Refresh
  double max_lead_deg{5.0};            // |sent position - measured| never beyond this
  double held_tolerance_deg{2.0};      // J5-J7 this close to held_rad to activate
  bool hold_wrist_at_measured{false};  // J5-J7 held where activation found them (slb gen3 hold)
  bool send_velocity{true};            // the velocity field of each actuator command (deg/s), else 0
  double servoing_wait_ms{2000.0};     // SetServoingMode(LOW_LEVEL) to ARMSTATE_SERVOING_LOW_LEVEL, at most
  double servoing_poll_ms{5.0};        // GetArmState this often while waiting
};

/// What the cycle has done since activation (for `slb gen3 hold` and the lab's status).
struct KortexCycleStats {
  std::uint64_t frames_sent{0};        // Refresh commands
  std::uint64_t feedback_received{0};  // answers read (fresh or late)
  std::uint64_t lost{0};               // cycles whose Read found no answer
  std::uint64_t late{0};               // answers to an earlier Refresh than the last
  std::uint64_t gaps{0};               // runs of Reads without an answer, ended or not
  int longest_gap_cycles{0};           // the most cycles in a row without an answer
  double longest_gap_ms{0.0};          // the longest time without an answer (the Read's clock)
  std::uint64_t bridged{0};            // cycles whose command repeated the last one (a gap)
  std::uint64_t not_yet{0};            // WRONG_SERVOING_MODE answers before the first served Refresh
  double low_level_after_ms{0.0};      // SetServoingMode(LOW_LEVEL) to SERVOING_LOW_LEVEL (monotonic)
  int servoing_polls{0};               // GetArmState calls while waiting for it
  std::uint64_t lead_clamped{0};       // positions pulled back to max_lead_deg
  double max_command_step_deg{0.0};    // largest change of a sent position between two Refreshes
  kortex::LatencyHistogram rtt_us;     // send -> kernel receive of the answer, monotonic
};

class KortexGen3Driver final : public drivers::ArmDriver {
 public:
  KortexGen3Driver(const kortex::ArmConnection& connection, const kortex::Credentials& credentials,
                   const model::ArmModel& model, const drivers::LimiterConfig& limits,
                   const KortexDriverConfig& config);
  ~KortexGen3Driver() override;

  /// Why the last Configure / Activate / Deactivate failed ("" when it did not).
  const std::string& error() const { return error_; }
  /// The arm's state as configure found it.
  kortex::pb::ArmState arm_state_at_configure() const { return state_at_configure_; }
  /// True once a deactivate restored single-level servoing.
  bool servoing_restored() const { return servoing_restored_; }
  const KortexCycleStats& stats() const { return stats_; }
  /// "Gen3 at 192.168.1.10"
  std::string name() const { return "Gen3 at " + connection_.address; }
  /// The angles the driver holds J5-J7 at while active (rad).
  const std::array<double, 3>& held_rad() const { return held_rad_; }
  /// The feedback budget in force, ms (the config's, or the default tied to the stale timeout).
  double feedback_budget_ms() const { return budget_ms_; }

 protected:
  drivers::ReturnType DoConfigure() override;
  drivers::ReturnType DoActivate() override;
  drivers::ReturnType DoDeactivate() override;
  drivers::ReturnType DoRead(std::int64_t now_us, drivers::ArmState* out) override;
  drivers::ReturnType DoWrite(std::int64_t now_us, const drivers::ArmCommand& safe) override;

 private:
  /// Converts an answer into `state_` and latches the faults it reports.
  void Take(const kortex::ArmSample& s);
  void Fail(const std::string& what);
  /// Low-level servoing as the arm enters it (throws kortex::TransportError, or returns why not).
  std::string EnterLowLevel();
  /// A Read without an answer: the gap goes on (bridged), or faults past the budget.
  void Missed(std::int64_t now_us);
  /// A Read with an answer: the gap, if any, ends.
  void Answered(std::int64_t now_us);

  kortex::ArmConnection connection_;
  kortex::Credentials credentials_;
  model::ArmModel model_;
  KortexDriverConfig config_;
  std::unique_ptr<kortex::ArmClient> client_;
  std::string error_;
  kortex::pb::ArmState state_at_configure_{kortex::pb::ARMSTATE_UNSPECIFIED};
  bool servoing_restored_{false};

  drivers::ArmState state_{};                  // the latest measured state
  std::array<double, 3> held_rad_{};  // J5-J7 while active
  std::array<float, 7> sent_deg_{};   // the last positions sent
  std::array<float, 7> velocity_deg_s_{};
  double budget_ms_{0.0};
  bool outstanding_{false};        // a Refresh waits for its answer
  bool served_{false};             // a Refresh was served since activation
  int missed_{0};                  // cycles in a row without an answer
  std::int64_t stream_start_us_{0};  // the first Read after activation (the Read's clock)
  std::int64_t last_answer_us_{0};   // the last Read that found an answer
  KortexCycleStats stats_;
  kortex::ArmSample sample_{};
};

}  // namespace slb::gen3
