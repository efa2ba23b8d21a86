// The Kortex frame header: four fixed32 words whose bit fields say what a frame is, who it belongs
// to and which function it calls (Kinova's HeaderInfo.h in ros2_kortex history, commit 470d825;
// bit fields listed from the least significant bit, as GCC and Clang allocate them):
//
//   frame_info    bits  0..11 error sub-code | 12..15 error code | 16..23 device id |
//                 bits 24..27 frame type     | 28..31 header version (1)
//   message_info  bits  0..15 message id (echoed by the response) | 16..31 session id
//   service_info  bits  0..15 function id | 16..27 service id | 28..31 service version (1);
//                 bits 0..27 together are the function uid = service id << 16 | function id
//   payload_info  bits  0..23 payload length in bytes | 24..31 reserved (0)
//
// Function uids come from the @PROXY_ID (service) and @RPC_ID (function) annotations of Kinova's
// .proto files (ros_kortex kortex_driver/protos, commit 6cd75d4: Base.proto line 25 and lines
// 301-470, BaseCyclic.proto lines 21-30, ActuatorConfig.proto lines 20-42).
//
// Device routing (Kinova's linked_md/cpp_device_routing.md): a request for a service only a sub
// device implements (ActuatorConfig) goes through the base with that device's id in the header;
// the base is device 0 and actuator Jk is device k in Kinova's examples
// (api_cpp/examples/108-Gen3_torque_control/01-torque_control_cyclic.cpp line 239, issue 54's loop
// over 1..7), not confirmed without an arm (lib/gen3/kortex/README.md).
#pragma once

#include <cstdint>
#include <string>

namespace slb::kortex {

enum class FrameType : std::uint8_t {
  kReserved = 0,
  kRequest = 1,
  kRaw = 2,
  kResponse = 3,
  kNotification = 5,
  kPing = 7,
  kPong = 8,
};

inline constexpr std::uint32_t kHeaderVersion = 1;
inline constexpr std::uint32_t kServiceVersion = 1;
/// The payload length field is 24 bits wide.
inline constexpr std::uint32_t kMaxPayloadBytes = (1u << 24) - 1;

/// Function uids: service id << 16 | rpc id.
namespace uid {
inline constexpr std::uint32_t kCreateSession = 0x10001;    // Session (1), rpc 1
inline constexpr std::uint32_t kCloseSession = 0x10002;     // Session, rpc 2
inline constexpr std::uint32_t kKeepAlive = 0x10003;        // Session, rpc 3
inline constexpr std::uint32_t kClearFaults = 0x20092;      // Base (2), rpc 146
inline constexpr std::uint32_t kSetServoingMode = 0x20098;  // Base, rpc 152
inline constexpr std::uint32_t kGetServoingMode = 0x20099;  // Base, rpc 153
inline constexpr std::uint32_t kGetActuatorCount = 0x200AB;  // Base, rpc 171
inline constexpr std::uint32_t kGetArmState = 0x200AF;      // Base, rpc 175
inline constexpr std::uint32_t kGetFirmwareBundleVersions = 0x200E0;  // Base, rpc 224
inline constexpr std::uint32_t kRefresh = 0x30001;          // BaseCyclic (3), rpc 1
inline constexpr std::uint32_t kRefreshFeedback = 0x30003;  // BaseCyclic, rpc 3
inline constexpr std::uint32_t kGetControlMode = 0xA0006;  // ActuatorConfig (10), rpc 6; device id = actuator
inline constexpr std::uint32_t kSetControlMode = 0xA0007;  // ActuatorConfig, rpc 7; device id = actuator
}  // namespace uid

/// "Session.CreateSession", "BaseCyclic.Refresh", ... or "function 0x%X" for others (messages).
std::string FunctionName(std::uint32_t function_uid);

/// Kinova.Api.SubErrorCodes (Errors.proto) that this toolkit produces or names.
namespace sub_error {
inline constexpr std::uint32_t kNone = 0;
inline constexpr std::uint32_t kMethodFailed = 1;
inline constexpr std::uint32_t kInvalidParam = 3;
inline constexpr std::uint32_t kUnsupportedService = 4;
inline constexpr std::uint32_t kUnsupportedMethod = 5;
inline constexpr std::uint32_t kFrameDecodingError = 8;
inline constexpr std::uint32_t kIncompatibleHeaderVersion = 9;
inline constexpr std::uint32_t kUnsupportedFrameType = 10;
inline constexpr std::uint32_t kInvalidSession = 12;
inline constexpr std::uint32_t kPayloadDecodingError = 13;
inline constexpr std::uint32_t kInvalidPassword = 15;
inline constexpr std::uint32_t kUserNotFound = 16;
inline constexpr std::uint32_t kRobotInFault = 22;
inline constexpr std::uint32_t kSingleLevelServoing = 26;
inline constexpr std::uint32_t kLowLevelServoing = 27;
inline constexpr std::uint32_t kJointPositionLimit = 65;  // CONTROL_JOINT_POSITION_LIMIT
/// "Robot is in not in the right servoing mode" (Errors.proto); a real arm answers a Refresh
/// outside low-level servoing with it, as ERROR_DEVICE (Kinova-kortex2_Gen3_G3L issues 54, 106).
inline constexpr std::uint32_t kWrongServoingMode = 75;
}  // namespace sub_error

/// "INVALID_SESSION", ... or "sub-error N".
std::string SubErrorName(std::uint32_t sub_error_code);

/// ActuatorConfig.SafetyIdentifierBankA bits (ActuatorConfig.proto) the virtual arm raises.
namespace fault_a {
inline constexpr std::uint32_t kFollowingError = 0x1;
inline constexpr std::uint32_t kMaximumVelocity = 0x2;
inline constexpr std::uint32_t kJointLimitHigh = 0x4;
inline constexpr std::uint32_t kJointLimitLow = 0x8;
inline constexpr std::uint32_t kCommunicationTickLost = 0x400000;
inline constexpr std::uint32_t kWatchdogTriggered = 0x800000;
}  // namespace fault_a

/// "FOLLOWING_ERROR|JOINT_LIMIT_HIGH", or hex for unnamed bits.
std::string FaultBankAName(std::uint32_t bits);

/// ActuatorCyclic.StatusFlags bits the virtual arm reports.
namespace status_flag {
inline constexpr std::uint32_t kServoing = 0x800;
inline constexpr std::uint32_t kMajorFault = 0x1000;
}  // namespace status_flag

/// The header's fields, unpacked.
struct HeaderFields {
  std::uint32_t header_version{kHeaderVersion};
  FrameType frame_type{FrameType::kRequest};
  std::uint32_t device_id{0};       // 8 bits; an actuator 1..7 for ActuatorConfig, else 0
  std::uint32_t error_code{0};      // 4 bits
  std::uint32_t error_sub_code{0};  // 12 bits
  std::uint32_t session_id{0};      // 16 bits
  std::uint32_t message_id{0};      // 16 bits
  std::uint32_t service_version{kServiceVersion};
  std::uint32_t function_uid{0};    // 28 bits: service id << 16 | function id
  std::uint32_t payload_length{0};  // 24 bits

  std::uint32_t service_id() const { return (function_uid >> 16) & 0xFFFu; }
  std::uint32_t function_id() const { return function_uid & 0xFFFFu; }
};

/// The four header words. Fields wider than their bits are a programming error (SLB_DEMAND).
struct HeaderWords {
  std::uint32_t frame_info{0};
  std::uint32_t message_info{0};
  std::uint32_t service_info{0};
  std::uint32_t payload_info{0};
};

HeaderWords PackHeader(const HeaderFields& fields);
/// Unpacks any four words (an unknown frame type is kept as its number).
HeaderFields UnpackHeader(const HeaderWords& words);

}  // namespace slb::kortex
