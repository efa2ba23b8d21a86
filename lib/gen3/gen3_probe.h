// `slb gen3 probe`: the first thing a lab runs on a real arm, and the only one that cannot move
// it (lib/gen3/BRINGUP.md step 2). A read-only client (kortex::Access::kReadOnly: SetServoingMode
// and Refresh are refused before anything is sent) opens its sessions, asks the arm's state, its
// servoing mode, the actuator count, every actuator's control mode, the firmware bundle, and one
// BaseCyclic.RefreshFeedback (answered in any servoing mode: ros2_kortex reads it so in
// single-level servoing, kortex_driver/src/hardware_interface.cpp line 877), then closes its
// sessions. It changes nothing, so it restores nothing. Each query is asked even when another
// failed; what the arm did not answer is reported with its error (the firmware only if the arm
// reports it: its absence does not stand in the way).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "gen3/kortex/arm_client.h"
#include "model/arm_model.h"

namespace slb::gen3 {

struct Gen3ProbeJoint {
  double position_deg{0.0};  // as on the wire, [0, 360)
  double q_rad{0.0};         // the angle in (-pi, pi]
  double velocity_radps{0.0};
  double torque_nm{0.0};
  std::uint32_t fault_bank_a{0}, fault_bank_b{0};
  std::string control_mode;  // "POSITION", ..., or "" when not answered
};

struct Gen3ProbeReport {
  std::string address;
  kortex::ArmConnection connection;  // the wire settings used
  std::string error;                 // the sessions could not be opened ("" when they were)
  std::string arm_state;             // "ARMSTATE_SERVOING_READY", ... ("" when not answered)
  std::string servoing_mode;         // "SINGLE_LEVEL_SERVOING", ...
  int actuator_count{-1};
  std::string firmware_bundle;
  std::vector<std::array<std::string, 3>> firmware_components;  // name, version, device id
  std::string firmware_error;  // why Base.GetFirmwareBundleVersions was not answered ("" when it was)
  std::string feedback_state;                                   // the feedback's active_state
  int feedback_actuators{0};
  std::array<Gen3ProbeJoint, 7> joints{};
  std::uint32_t base_fault_bank_a{0}, base_fault_bank_b{0};
  std::vector<std::string> unanswered;  // "Base.GetFirmwareBundleVersions: ..." per failed query
  /// What stands in the way of low-level servoing (an arm not SERVOING_READY, an actuator not in
  /// POSITION, a fault bit, a joint outside Kinova's limits, not 7 actuators), in words.
  std::vector<std::string> findings;
  bool ready() const { return error.empty() && unanswered.empty() && findings.empty(); }
};

/// Probes the arm at `connection` (read-only); its joint limits are `model`'s.
Gen3ProbeReport RunGen3Probe(const kortex::ArmConnection& connection, const kortex::Credentials& credentials,
                             const model::ArmModel& model);

}  // namespace slb::gen3
