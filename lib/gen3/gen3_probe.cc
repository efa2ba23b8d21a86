#include "gen3/gen3_probe.h"

#include <cmath>
#include <cstdio>
#include <memory>

#include "gen3/kortex/angles.h"

namespace slb::gen3 {

namespace pb = kortex::pb;

namespace {

std::string Rad(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}

}  // namespace

Gen3ProbeReport RunGen3Probe(const kortex::ArmConnection& connection, const kortex::Credentials& credentials,
                             const model::ArmModel& model) {
  Gen3ProbeReport r;
  r.address = connection.address;
  r.connection = connection;
  std::unique_ptr<kortex::ArmClient> arm;
  try {
    arm = std::make_unique<kortex::ArmClient>(connection, credentials, kortex::Access::kReadOnly);
  } catch (const kortex::TransportError& e) {
    r.error = e.what();
    return r;
  }
  auto ask = [&r](auto&& query) {
    try {
      query();
    } catch (const kortex::TransportError& e) {
      r.unanswered.push_back(e.what());
    }
  };
  ask([&] { r.arm_state = pb::ArmState_Name(arm->GetArmState()); });
  ask([&] { r.servoing_mode = pb::ServoingMode_Name(arm->GetServoingMode()); });
  ask([&] { r.actuator_count = arm->GetActuatorCount(); });
  for (int j = 0; j < kortex::kGen3Actuators; ++j) {
    ask([&] {
      const pb::ControlMode m = arm->GetControlMode(j + 1);
      r.joints[static_cast<std::size_t>(j)].control_mode =
          pb::ControlMode_IsValid(m) ? pb::ControlMode_Name(m) : std::to_string(m);
    });
  }
  try {
    const pb::FirmwareBundleVersions v = arm->GetFirmwareBundleVersions();
    r.firmware_bundle = v.main_bundle_version();
    for (const pb::FirmwareComponentVersion& c : v.components_versions()) {
      r.firmware_components.push_back({c.name(), c.version(), std::to_string(c.device_id())});
    }
  } catch (const kortex::TransportError& e) {
    r.firmware_error = e.what();
  }
  ask([&] {
    const kortex::ArmSample s = arm->RefreshFeedback();
    r.feedback_state = pb::ArmState_Name(s.state);
    r.feedback_actuators = s.actuators;
    r.base_fault_bank_a = s.base_fault_bank_a;
    r.base_fault_bank_b = s.base_fault_bank_b;
    for (int j = 0; j < s.actuators && j < 7; ++j) {
      const kortex::ActuatorSample& a = s.actuator[static_cast<std::size_t>(j)];
      Gen3ProbeJoint& p = r.joints[static_cast<std::size_t>(j)];
      p.position_deg = a.position_deg;
      p.q_rad = kortex::UnwrapNear(a.position_deg, 0.0);
      p.velocity_radps = a.velocity_deg_s * kortex::kDegToRad;
      p.torque_nm = a.torque_nm;
      p.fault_bank_a = a.fault_bank_a;
      p.fault_bank_b = a.fault_bank_b;
    }
  });
  try {
    arm->Close(/*restore_single_level=*/false);  // a read-only client restores nothing anyway
  } catch (const kortex::TransportError& e) {
    r.unanswered.push_back(e.what());
  }

  if (!r.arm_state.empty() && r.arm_state != "ARMSTATE_SERVOING_READY") {
    r.findings.push_back("the arm is " + r.arm_state +
                         ", not ARMSTATE_SERVOING_READY (Kinova's web app shows why)");
  }
  if (r.actuator_count >= 0 && r.actuator_count != 7) {
    r.findings.push_back("the arm reports " + std::to_string(r.actuator_count) +
                         " actuators, a Gen3 7-DoF has 7");
  }
  for (int j = 0; j < 7; ++j) {
    const Gen3ProbeJoint& p = r.joints[static_cast<std::size_t>(j)];
    const std::string name = "J" + std::to_string(j + 1);
    if (!p.control_mode.empty() && p.control_mode != "POSITION") {
      r.findings.push_back(name + " is in " + p.control_mode +
                           " control mode: the driver refuses to stream to it");
    }
    if (p.fault_bank_a != 0 || p.fault_bank_b != 0) {
      r.findings.push_back(name + " reports faults " + kortex::FaultBankAName(p.fault_bank_a));
    }
    const model::JointLimits& l = model.limits[static_cast<std::size_t>(j)];
    if (j < r.feedback_actuators && !l.continuous() && (p.q_rad < l.lower_rad || p.q_rad > l.upper_rad)) {
      r.findings.push_back(name + " is at " + Rad(p.q_rad) + " rad, outside Kinova's limits [" +
                           Rad(l.lower_rad) + ", " + Rad(l.upper_rad) + "] (data/robots/gen3.toml)");
    }
  }
  if (r.base_fault_bank_a != 0 || r.base_fault_bank_b != 0) r.findings.push_back("the base reports faults");
  return r;
}

}  // namespace slb::gen3
