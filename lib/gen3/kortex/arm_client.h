// One Gen3 arm over Kortex, at the wire's level (degrees, frame ids, sessions; no joint limits, no
// radians): the TCP connection for sessions and Base, the UDP connection for BaseCyclic, both
// with their own session (as Kinova's examples do).
//
//   ArmClient arm(connection, credentials);   // TCP connect, CreateSession on TCP and UDP
//   arm.GetArmState();                        // e.g. SERVOING_READY
//   arm.SetServoingMode(LOW_LEVEL_SERVOING);  // then GetArmState until SERVOING_LOW_LEVEL
//   arm.GetControlMode(k);                    // actuator Jk (device k): POSITION before streaming
//   ArmSample s = arm.RefreshFeedback();      // seed the commands from s
//   loop at 1 kHz: arm.SendRefresh(positions, velocities); ...; arm.PollFeedback(wait, &s); arm.Service();
//   arm.Close();                              // SINGLE_LEVEL, CloseSession on both connections
//
// A read-only client (Access::kReadOnly, `slb gen3 probe`) sends nothing that can move the arm or
// change its mode: SetServoingMode and SendRefresh are refused before anything is sent, and
// closing it only closes its sessions.
//
// Set-up calls block and throw (TransportError / CallError naming the address and the call; a
// failed connection or CreateSession also names the wire settings to check); the cycle's calls
// never throw, never block longer than asked and allocate nothing. Times are MonotonicUs
// (common/clock.h).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "gen3/kortex/arm_config.h"
#include "gen3/kortex/rpc_client.h"

namespace slb::kortex {

inline constexpr int kGen3Actuators = 7;

/// One actuator's feedback, as on the wire.
struct ActuatorSample {
  float position_deg{0.0f};  // [0, 360)
  float velocity_deg_s{0.0f};
  float torque_nm{0.0f};
  std::uint32_t status_flags{0};
  std::uint32_t fault_bank_a{0};
  std::uint32_t fault_bank_b{0};
};

/// One Feedback frame.
struct ArmSample {
  std::uint32_t frame_id{0};
  pb::ArmState state{pb::ARMSTATE_UNSPECIFIED};
  std::uint32_t base_fault_bank_a{0};
  std::uint32_t base_fault_bank_b{0};
  int actuators{0};  // how many the arm reported
  std::array<ActuatorSample, kGen3Actuators> actuator{};
  std::int64_t arrival_us{0};  // kernel receive time on the monotonic clock (rpc_client.h)
  std::int64_t rtt_us{-1};     // arrival - send time of its request, monotonic (-1: unknown)
  bool late{false};                  // the answer to an earlier Refresh than the last one sent
};

/// What the cycle has counted since the client was made.
struct CycleCounts {
  std::uint64_t refreshes_sent{0};
  std::uint64_t feedback_received{0};  // answers to Refresh accepted
  std::uint64_t late{0};               // accepted answers that were not to the last Refresh
  std::uint64_t stale_dropped{0};      // answers older than one already accepted
  std::uint64_t error_frames{0};       // Refresh answered with an error
  std::uint64_t not_low_level{0};      // ... of them WRONG_SERVOING_MODE / SINGLE_LEVEL_SERVOING
  std::uint64_t keepalives_sent{0};
};

/// What a client may send.
enum class Access {
  kControl,   // everything: servoing modes, the 1 kHz Refresh stream
  kReadOnly,  // queries and RefreshFeedback only (`slb gen3 probe`)
};

class ArmClient {
 public:
  /// Connects TCP, opens a session on TCP and on UDP. Throws TransportError / CallError; when the
  /// connection or a CreateSession fails, the message names the wire settings that explain it
  /// (address and ports, tcp_length_byte_order, the credentials file).
  ArmClient(const ArmConnection& connection, const Credentials& credentials, Access access = Access::kControl);
  ArmClient(const ArmClient&) = delete;
  ArmClient& operator=(const ArmClient&) = delete;
  /// Closes both sessions if Close() was not called (best effort, errors ignored).
  ~ArmClient();

  pb::ArmState GetArmState();
  pb::ServoingMode GetServoingMode();
  /// Base.GetActuatorCount.
  int GetActuatorCount();
  /// ActuatorConfig.GetControlMode of the actuator with this device id (Jk: k), routed by the base.
  pb::ControlMode GetControlMode(int device_id);
  /// Base.GetFirmwareBundleVersions.
  pb::FirmwareBundleVersions GetFirmwareBundleVersions();
  /// Throws CallError (nothing sent) on a read-only client.
  void SetServoingMode(pb::ServoingMode mode);
  /// BaseCyclic.RefreshFeedback over UDP (blocking). Throws CallError when the arm reports fewer
  /// than 7 actuators.
  ArmSample RefreshFeedback();

  /// Sends one Refresh: frame id + 1 (65535 wraps to 0), every actuator's command_id = frame id.
  /// False with *error (naming the address) when the socket refused, or on a read-only client.
  bool SendRefresh(const std::array<float, kGen3Actuators>& position_deg,
                   const std::array<float, kGen3Actuators>& velocity_deg_s, std::string* error);
  enum class Poll { kFresh, kLate, kNone, kNotLowLevel, kError, kBroken };
  /// The answer to the last Refresh, waiting at most wait_us for it; answers to earlier ones that
  /// arrive meanwhile are kept only if nothing newer comes (kLate). kNotLowLevel: the arm answered
  /// WRONG_SERVOING_MODE (or SINGLE_LEVEL_SERVOING): it is not, or not yet, in low-level servoing;
  /// kError: another error frame (*error says which, for both); kBroken: the UDP socket failed.
  Poll PollFeedback(std::int64_t wait_us, ArmSample* out, std::string* error);
  /// Keeps the TCP session alive (a KeepAlive every keepalive_period_us on the steady clock, sent
  /// without waiting) and reads its answers. False with *error when the TCP connection broke or
  /// the arm refused the session. Call once per cycle.
  bool Service(std::string* error);

  /// SINGLE_LEVEL servoing (when `restore_single_level` and the client may control the arm) and
  /// CloseSession on both connections. Throws CallError for the first call that failed, after
  /// trying all of them.
  void Close(bool restore_single_level);

  std::uint32_t frame_id() const { return frame_id_; }
  /// The next Refresh carries frame_id + 1 (to continue a numbering; tests of the wrap).
  void set_frame_id(std::uint32_t frame_id) { frame_id_ = frame_id & 0xFFFF; }
  const CycleCounts& counts() const { return counts_; }
  const ArmConnection& connection() const { return connection_; }
  /// "Gen3 at 192.168.1.10"
  const std::string& name() const { return name_; }
  std::int64_t keepalive_period_us() const { return keepalive_period_us_; }

 private:
  void Fill(ArmSample* out) const;  // from feedback_ and base_

  ArmConnection connection_;
  Access access_;
  std::string name_;
  std::unique_ptr<RpcClient> tcp_, udp_;
  bool closed_{false};

  pb::Command command_;
  pb::FeedbackView feedback_;  // parsing views: no allocation once warm (kortex_wire.proto)
  pb::BaseFeedback base_;
  std::uint32_t frame_id_{0};
  int last_sent_id_{-1};                           // message id of the last Refresh
  int last_accepted_id_{-1};                       // message id of the newest answer accepted
  std::array<std::int64_t, 256> send_us_{};  // MonotonicUs by message id & 255
  std::int64_t keepalive_period_us_{500'000};
  std::int64_t next_keepalive_us_{0};
  bool keepalive_outstanding_{false};
  pb::Empty empty_;
  CycleCounts counts_;
};

}  // namespace slb::kortex
