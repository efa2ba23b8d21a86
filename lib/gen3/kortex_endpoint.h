// A simulated Gen3 arm served over Kinova's Kortex protocol (lib/gen3/kortex), so the driver that runs a
// real arm runs the virtual lab's arm over real sockets. The endpoint enforces what a real arm
// enforces, as far as Kinova's public documents and examples tell:
//   - every request but CreateSession needs an open session on its connection (else an error
//     frame INVALID_SESSION); wrong credentials are USER_NOT_FOUND / INVALID_PASSWORD; a session
//     with no traffic for its session_inactivity_timeout closes;
//   - entering low-level servoing takes time: after SetServoingMode(LOW_LEVEL_SERVOING) the arm
//     reports its previous state (GetArmState, the feedback's active_state) for
//     servoing_transition_ms, then ARMSTATE_SERVOING_LOW_LEVEL (ros2_kortex streams only once the
//     feedback says so: kortex_driver/src/hardware_interface.cpp lines 879-881, commit 1fdbef3;
//     ros2_kortex also sleeps 500 ms after it at start-up, line 238); leaving it is immediate;
//   - BaseCyclic.Refresh only in low-level servoing: before, and during the transition (plus
//     refresh_lag_ms), it is answered ERROR_DEVICE / WRONG_SERVOING_MODE (sub-code 75), the answer
//     users report from real arms (Kinova-kortex2_Gen3_G3L issues 54 and 106, ros2_kortex PR 34);
//     BaseCyclic.RefreshFeedback is answered in any mode; the command needs one actuator per
//     joint; positions are degrees in [0, 360), each taken at the turn nearest the measured angle;
//   - each actuator has a control mode (ActuatorConfig.Get/SetControlMode, routed by device id:
//     actuator Jk is device k, the base device 0 has no ActuatorConfig), POSITION at start-up; an
//     actuator in another mode does not follow the position stream (it holds: the virtual arm has
//     no torque, velocity or current servo), which is why the driver refuses to stream to it;
//   - Base.GetActuatorCount answers 7, Base.GetFirmwareBundleVersions the endpoint's own version;
//   - a commanded position further than max_following_error_deg from the measured one faults that
//     actuator (FOLLOWING_ERROR), one outside the joint's position limits faults it
//     (JOINT_LIMIT_HIGH / LOW); in low-level servoing, no Refresh within the sending session's
//     connection_inactivity_timeout, or no frame at all within that timeout from the session that
//     set low-level servoing (closing it counts), faults every actuator (WATCHDOG_TRIGGERED).
//     Kinova documents connection_inactivity_timeout as "before the robot stops any movements
//     initiated from this session"; a fault is how this arm stops. A fault puts the arm IN_FAULT:
//     it brakes to rest, ignores commands and refuses low-level servoing until Base.ClearFaults.
// The error-frame layout and the exact fault thresholds of a real arm are not published; the
// thresholds here are ours (BRINGUP.md lists what to check on the arm).
//
// The endpoint borrows the lab's Gen3Arm: the lab steps the arm; the endpoint commands it and
// reads its feedback. Pump() serves whatever is pending on the sockets without blocking, so it can
// run from the lab's 1 kHz loop (WaitAndPump between ticks for prompt answers) or from its own
// thread (KortexArmServer below).
#pragma once

#include <poll.h>

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "gen3/kortex/arm_config.h"
#include "gen3/kortex/frame_codec.h"
#include "gen3/kortex/socket.h"
#include "gen3/kortex/tcp_framing.h"
#include "model/arm_model.h"
#include "model/backpack.h"
#include "sim/gen3_arm.h"

namespace slb::gen3 {

struct KortexEndpointConfig {
  std::string address{"127.0.0.2"};
  std::uint16_t tcp_port{10000};  // 0: any free port (tests), see KortexEndpoint::tcp_port()
  std::uint16_t udp_port{10001};
  kortex::ByteOrder tcp_length_order{kortex::kKinovaTcpLengthOrder};
  std::string username;  // the credentials a client must present (the lab's credentials file)
  std::string password;
  double max_following_error_deg{10.0};  // |command - measured| beyond this faults the actuator
  /// SetServoingMode(LOW_LEVEL) until the arm is in low-level servoing, ms (a real arm's time is not
  /// published; ros2_kortex leaves 500 ms after it at start-up).
  double servoing_transition_ms{50.0};
  /// After the arm reports SERVOING_LOW_LEVEL, Refresh is still answered WRONG_SERVOING_MODE for
  /// this long, ms (0: no lag; for drills of a base whose state and cyclic path disagree, as around
  /// the mode switches of ros2_kortex PR 34).
  double refresh_lag_ms{0.0};
  /// GetFirmwareBundleVersions' main bundle ("": the call is answered UNSUPPORTED_METHOD).
  std::string firmware_bundle{"slbalance virtual Gen3"};
};

/// What the endpoint has seen and done (for tests and the lab's status).
struct KortexEndpointCounts {
  std::uint64_t refreshes{0};     // Refresh commands applied
  std::uint64_t feedbacks{0};     // Refresh / RefreshFeedback answers sent
  std::uint64_t error_frames{0};  // error responses sent
  std::uint64_t dropped{0};       // datagrams or bytes that were not frames, or arrived while silent
  std::uint64_t faults{0};        // times the arm went IN_FAULT
  std::uint64_t sessions_opened{0};
  std::map<std::uint32_t, std::uint64_t> calls;  // requests received, by function uid
  /// Requests received for `function_uid`.
  std::uint64_t Calls(std::uint32_t function_uid) const {
    const auto it = calls.find(function_uid);
    return it == calls.end() ? 0 : it->second;
  }
};

class KortexEndpoint {
 public:
  /// Binds the TCP and UDP ports of `config.address`; throws kortex::TransportError.
  KortexEndpoint(sim::Gen3Arm* arm, const model::ArmModel& model, const KortexEndpointConfig& config);
  KortexEndpoint(const KortexEndpoint&) = delete;
  KortexEndpoint& operator=(const KortexEndpoint&) = delete;
  ~KortexEndpoint();

  /// Serves every pending request and runs the watchdog and session timeouts. `now_us`: any
  /// monotonic microsecond clock (the lab's), the same for every call.
  void Pump(std::int64_t now_us);
  /// The sockets to poll for traffic (listener, connections, UDP).
  void AppendPollFds(std::vector<pollfd>* fds) const;

  // The virtual arm's misbehaviour, for tests and fault drills.
  /// Neither receives nor answers anything until now_us >= until_us (a quiet arm or network);
  /// what arrives meanwhile is lost. The arm keeps holding its last command.
  void Silence(std::int64_t until_us) { silent_until_us_ = until_us; }
  /// Raises fault bits on one actuator (0..6): the arm goes IN_FAULT.
  void InjectActuatorFault(int actuator, std::uint32_t fault_bank_a, std::int64_t now_us);

  /// Serves `arm` from now on: the lab hands a trial's arm to the endpoint and back
  /// (lab::KortexArmRack, lib/lab/kortex_rack.h). The new arm must stand where the old one stood;
  /// the endpoint's own state (sessions, servoing mode, faults, watchdog) carries on, as a real
  /// arm's does.
  void Serve(sim::Gen3Arm* arm) { arm_ = arm; }
  const sim::Gen3Arm& arm() const { return *arm_; }

  kortex::pb::ArmState arm_state() const { return state_; }
  kortex::pb::ServoingMode servoing_mode() const { return mode_; }
  kortex::pb::ControlMode control_mode(int actuator) const {
    return control_mode_[static_cast<std::size_t>(actuator)];
  }
  std::uint32_t fault_bank_a(int actuator) const { return fault_a_[static_cast<std::size_t>(actuator)]; }
  const KortexEndpointCounts& counts() const { return counts_; }
  const std::string& address() const { return config_.address; }
  std::uint16_t tcp_port() const { return tcp_port_; }
  std::uint16_t udp_port() const { return udp_port_; }
  std::size_t open_sessions() const { return sessions_.size(); }

 private:
  struct Session {
    bool udp{false};
    int connection{-1};        // TCP connection index
    std::uint32_t peer_ip{0};  // UDP peer (network order)
    std::uint16_t peer_port{0};
    std::uint32_t session_timeout_ms{0};
    std::uint32_t connection_timeout_ms{0};
    std::int64_t last_us{0};
  };
  struct Connection {
    kortex::Fd fd;
    kortex::TcpFrameReader reader;
    int id{0};
  };
  struct Reply;  // where an answer goes

  void ServeTcp(std::int64_t now_us);
  void ServeUdp(std::int64_t now_us);
  void Handle(const kortex::DecodedFrame& frame, const Reply& to, std::int64_t now_us);
  void SendFrame(std::string_view bytes, const Reply& to);
  void SendResponse(const kortex::HeaderFields& request, const google::protobuf::MessageLite& payload,
                    const Reply& to, std::uint32_t session_id);
  void SendError(const kortex::HeaderFields& request, std::uint32_t sub_code, const std::string& text,
                 const Reply& to);
  void AnswerRefresh(const kortex::HeaderFields& request, const std::string_view payload, const Reply& to,
                     std::int64_t now_us);
  void FillFeedback(std::uint32_t frame_id);
  void Fault(int actuator, std::uint32_t bits);
  void HoldHere();
  void Expire(std::int64_t now_us);
  void Transition(std::int64_t now_us);  // completes the entry into low-level servoing when due
  void HandleActuatorConfig(const kortex::DecodedFrame& frame, const Reply& to);

  sim::Gen3Arm* arm_;
  model::ArmModel model_;
  KortexEndpointConfig config_;
  kortex::Fd listener_, udp_;
  std::uint16_t tcp_port_{0}, udp_port_{0};
  std::vector<Connection> connections_;
  int next_connection_id_{1};
  std::map<std::uint32_t, Session> sessions_;
  std::uint32_t next_session_id_{1};
  std::uint32_t low_level_session_{0};  // the session that set low-level servoing
  std::uint32_t cyclic_timeout_ms_{0};  // connection timeout of the session sending Refreshes
  std::int64_t last_refresh_us_{0};
  kortex::pb::ArmState state_{kortex::pb::ARMSTATE_SERVOING_READY};
  kortex::pb::ServoingMode mode_{kortex::pb::SINGLE_LEVEL_SERVOING};
  std::int64_t low_level_at_us_{0};      // when the entry into low-level servoing completes
  std::int64_t refresh_from_us_{0};      // Refresh is served from then on
  std::array<std::uint32_t, model::kArmJoints> fault_a_{};
  std::array<kortex::pb::ControlMode, model::kArmJoints> control_mode_;
  model::FullJoints last_qd_{model::FullJoints::Zero()};  // the velocity of the command the arm tracks
  std::atomic<std::int64_t> silent_until_us_{0};
  KortexEndpointCounts counts_;

  kortex::FrameCodec codec_;
  kortex::pb::Command command_;
  kortex::pb::Feedback feedback_;
  std::string rx_;
};

/// One endpoint per arm of `backpack`, in its order, serving `arms[i]` at the address of the lab
/// arm with the same mount (the virtual lab's config, data/lab/gen3_arms_virtual.toml) with the
/// lab's credentials. slb::Error naming the lab file when a mount has no [[arm]];
/// kortex::TransportError when an address cannot be bound.
std::vector<std::unique_ptr<KortexEndpoint>> MakeKortexEndpoints(const kortex::LabArms& lab,
                                                                 const kortex::Credentials& credentials,
                                                                 const model::BackpackModel& backpack,
                                                                 std::span<sim::Gen3Arm* const> arms);

/// Waits for traffic on any of `endpoints` until `deadline_us` (MonotonicUs, common/clock.h), pumping each
/// as it becomes readable (and once at least, even past the deadline); returns at the deadline.
/// For the lab's loop between two ticks. `fds`: scratch space, reused (no allocation once warm).
void WaitAndPump(std::span<KortexEndpoint* const> endpoints, std::int64_t deadline_us, std::vector<pollfd>* fds);
inline void WaitAndPump(std::span<KortexEndpoint* const> endpoints, std::int64_t deadline_us) {
  std::vector<pollfd> fds;
  WaitAndPump(endpoints, deadline_us, &fds);
}

/// A simulated arm with its endpoint on its own thread: the arm steps at 1 kHz on the steady clock
/// and requests are answered as they arrive. For tests, benchmarks and bring-up drills without
/// the whole virtual lab.
class KortexArmServer {
 public:
  KortexArmServer(const model::ArmModel& model, const sim::ArmSimConfig& arm_config, const model::FullJoints& q0,
                  const KortexEndpointConfig& config);
  ~KortexArmServer();  // stops the thread

  void Silence(std::int64_t duration_us);
  void InjectActuatorFault(int actuator, std::uint32_t fault_bank_a);
  struct Snapshot {
    model::FullJoints q{model::FullJoints::Zero()};  // the arm's true joint angles
    kortex::pb::ArmState state{};
    kortex::pb::ServoingMode mode{};
    KortexEndpointCounts counts;
    std::size_t open_sessions{0};
  };
  Snapshot snapshot() const;
  std::uint16_t tcp_port() const { return endpoint_->tcp_port(); }
  std::uint16_t udp_port() const { return endpoint_->udp_port(); }

 private:
  void Run();

  sim::Gen3Arm arm_;
  std::unique_ptr<KortexEndpoint> endpoint_;
  mutable std::mutex mutex_;  // arm and endpoint
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace slb::gen3
