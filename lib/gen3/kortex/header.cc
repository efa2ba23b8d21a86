#include "gen3/kortex/header.h"

#include <cstdio>

#include "common/error.h"

namespace slb::kortex {
namespace {

std::string Hex(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%X", v);
  return buf;
}

}  // namespace

std::string FunctionName(std::uint32_t function_uid) {
  switch (function_uid) {
    case uid::kCreateSession:
      return "Session.CreateSession";
    case uid::kCloseSession:
      return "Session.CloseSession";
    case uid::kKeepAlive:
      return "Session.KeepAlive";
    case uid::kClearFaults:
      return "Base.ClearFaults";
    case uid::kSetServoingMode:
      return "Base.SetServoingMode";
    case uid::kGetServoingMode:
      return "Base.GetServoingMode";
    case uid::kGetArmState:
      return "Base.GetArmState";
    case uid::kGetActuatorCount:
      return "Base.GetActuatorCount";
    case uid::kGetFirmwareBundleVersions:
      return "Base.GetFirmwareBundleVersions";
    case uid::kRefresh:
      return "BaseCyclic.Refresh";
    case uid::kRefreshFeedback:
      return "BaseCyclic.RefreshFeedback";
    case uid::kGetControlMode:
      return "ActuatorConfig.GetControlMode";
    case uid::kSetControlMode:
      return "ActuatorConfig.SetControlMode";
    default:
      return "function " + Hex(function_uid);
  }
}

std::string SubErrorName(std::uint32_t code) {
  switch (code) {
    case sub_error::kNone:
      return "SUB_ERROR_NONE";
    case sub_error::kMethodFailed:
      return "METHOD_FAILED";
    case sub_error::kInvalidParam:
      return "INVALID_PARAM";
    case sub_error::kUnsupportedService:
      return "UNSUPPORTED_SERVICE";
    case sub_error::kUnsupportedMethod:
      return "UNSUPPORTED_METHOD";
    case sub_error::kFrameDecodingError:
      return "FRAME_DECODING_ERR";
    case sub_error::kIncompatibleHeaderVersion:
      return "INCOMPATIBLE_HEADER_VERSION";
    case sub_error::kUnsupportedFrameType:
      return "UNSUPPORTED_FRAME_TYPE";
    case sub_error::kInvalidSession:
      return "INVALID_SESSION";
    case sub_error::kPayloadDecodingError:
      return "PAYLOAD_DECODING_ERR";
    case sub_error::kInvalidPassword:
      return "INVALID_PASSWORD";
    case sub_error::kUserNotFound:
      return "USER_NOT_FOUND";
    case sub_error::kRobotInFault:
      return "ROBOT_IN_FAULT";
    case sub_error::kSingleLevelServoing:
      return "SINGLE_LEVEL_SERVOING";
    case sub_error::kLowLevelServoing:
      return "LOW_LEVEL_SERVOING";
    case sub_error::kJointPositionLimit:
      return "CONTROL_JOINT_POSITION_LIMIT";
    case sub_error::kWrongServoingMode:
      return "WRONG_SERVOING_MODE";
    default:
      return "sub-error " + std::to_string(code);
  }
}

std::string FaultBankAName(std::uint32_t bits) {
  static constexpr struct {
    std::uint32_t bit;
    const char* name;
  } kNames[] = {{fault_a::kFollowingError, "FOLLOWING_ERROR"},
                {fault_a::kMaximumVelocity, "MAXIMUM_VELOCITY"},
                {fault_a::kJointLimitHigh, "JOINT_LIMIT_HIGH"},
                {fault_a::kJointLimitLow, "JOINT_LIMIT_LOW"},
                {fault_a::kCommunicationTickLost, "COMMUNICATION_TICK_LOST"},
                {fault_a::kWatchdogTriggered, "WATCHDOG_TRIGGERED"}};
  std::string out;
  std::uint32_t rest = bits;
  for (const auto& n : kNames) {
    if (bits & n.bit) {
      out += (out.empty() ? "" : "|") + std::string(n.name);
      rest &= ~n.bit;
    }
  }
  if (rest != 0) out += (out.empty() ? "" : "|") + Hex(rest);
  return out.empty() ? "0" : out;
}

HeaderWords PackHeader(const HeaderFields& f) {
  SLB_DEMAND(f.header_version <= 0xF && static_cast<std::uint32_t>(f.frame_type) <= 0xF &&
                 f.device_id <= 0xFF && f.error_code <= 0xF && f.error_sub_code <= 0xFFF,
             "Kortex frame_info field out of range");
  SLB_DEMAND(f.session_id <= 0xFFFF && f.message_id <= 0xFFFF, "Kortex message_info field out of range");
  SLB_DEMAND(f.service_version <= 0xF && f.function_uid <= 0xFFFFFFF,
             "Kortex service_info field out of range");
  SLB_DEMAND(f.payload_length <= kMaxPayloadBytes, "Kortex payload longer than 24 bits");
  HeaderWords w;
  w.frame_info = f.header_version << 28 | static_cast<std::uint32_t>(f.frame_type) << 24 | f.device_id << 16 |
                 f.error_code << 12 | f.error_sub_code;
  w.message_info = f.session_id << 16 | f.message_id;
  w.service_info = f.service_version << 28 | f.function_uid;
  w.payload_info = f.payload_length;
  return w;
}

HeaderFields UnpackHeader(const HeaderWords& w) {
  HeaderFields f;
  f.header_version = w.frame_info >> 28;
  f.frame_type = static_cast<FrameType>((w.frame_info >> 24) & 0xF);
  f.device_id = (w.frame_info >> 16) & 0xFF;
  f.error_code = (w.frame_info >> 12) & 0xF;
  f.error_sub_code = w.frame_info & 0xFFF;
  f.session_id = w.message_info >> 16;
  f.message_id = w.message_info & 0xFFFF;
  f.service_version = w.service_info >> 28;
  f.function_uid = w.service_info & 0xFFFFFFF;
  f.payload_length = w.payload_info & 0xFFFFFF;
  return f;
}

}  // namespace slb::kortex
