// The virtual arm's Kortex endpoint enforces what a real arm enforces: sessions, credentials,
// low-level servoing only after SetServoingMode, a following-error fault, the joint limits, the
// watchdog, and faults that stay until ClearFaults. Talked to with the bare RPC client over
// loopback (no driver in between).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "gen3/kortex/angles.h"
#include "gen3/kortex/header.h"
#include "gen3/kortex/rpc_client.h"
#include "gen3/kortex_endpoint.h"

namespace slb::gen3 {
namespace {

namespace pb = kortex::pb;
using kortex::CallError;
using kortex::RpcClient;
using kortex::Transport;

model::ArmModel Gen3() {
  return model::LoadArmModel(std::filesystem::path(SLB_TEST_DATA_DIR) / "robots/gen3.toml");
}

KortexEndpointConfig Config(const std::string& address) {
  KortexEndpointConfig c;
  c.address = address;
  c.tcp_port = 0;
  c.udp_port = 0;
  c.username = "admin";
  c.password = "secret";
  return c;
}

pb::CreateSessionInfo Login(std::uint32_t connection_timeout_ms = 2000,
                            const std::string& password = "secret") {
  pb::CreateSessionInfo info;
  info.set_username("admin");
  info.set_password(password);
  info.set_session_inactivity_timeout(60000);
  info.set_connection_inactivity_timeout(connection_timeout_ms);
  return info;
}

std::uint32_t SubCodeOf(const std::function<void()>& call) {
  try {
    call();
  } catch (const CallError& e) {
    return e.sub_code();
  }
  return 0;
}

void SetMode(RpcClient* tcp, pb::ServoingMode mode) {
  pb::ServoingModeInformation m;
  m.set_servoing_mode(mode);
  tcp->Call(kortex::uid::kSetServoingMode, m, nullptr);
}

pb::ArmState State(RpcClient* tcp) {
  pb::Empty empty;
  pb::ArmStateInformation state;
  tcp->Call(kortex::uid::kGetArmState, empty, &state);
  return state.active_state();
}

// SetServoingMode(LOW_LEVEL), then GetArmState until the arm reports it, as the driver does.
void EnterLowLevel(RpcClient* tcp) {
  SetMode(tcp, pb::LOW_LEVEL_SERVOING);
  while (State(tcp) != pb::ARMSTATE_SERVOING_LOW_LEVEL) std::this_thread::sleep_for(std::chrono::milliseconds(2));
}

// Refresh with the positions of `fb` plus `offset_deg[j]`.
pb::Feedback Refresh(RpcClient* udp, const pb::Feedback& fb, const std::array<double, 7>& offset_deg,
                     std::uint32_t frame_id) {
  pb::Command c;
  c.set_frame_id(frame_id);
  for (int j = 0; j < 7; ++j) {
    pb::ActuatorCommand* a = c.add_actuators();
    a->set_command_id(frame_id);
    a->set_position(static_cast<float>(std::fmod(fb.actuators(j).position() + offset_deg[j] + 360.0, 360.0)));
  }
  pb::Feedback out;
  udp->Call(kortex::uid::kRefresh, c, &out);
  return out;
}

TEST(KortexEndpoint, SessionsAndCredentials) {
  KortexArmServer arm(Gen3(), sim::ArmSimConfig{}, model::FullJoints::Zero(), Config("127.0.0.21"));
  RpcClient tcp(Transport::kTcp, "127.0.0.21", arm.tcp_port(), {});
  pb::Empty empty;
  pb::ArmStateInformation state;
  EXPECT_EQ(SubCodeOf([&] { tcp.Call(kortex::uid::kGetArmState, empty, &state); }),
            kortex::sub_error::kInvalidSession)
      << "no session: an error frame";
  pb::CreateSessionInfo bad_user = Login();
  bad_user.set_username("root");
  EXPECT_EQ(SubCodeOf([&] { tcp.CreateSession(bad_user); }), kortex::sub_error::kUserNotFound);
  EXPECT_EQ(SubCodeOf([&] { tcp.CreateSession(Login(2000, "admin")); }), kortex::sub_error::kInvalidPassword);
  tcp.CreateSession(Login());
  EXPECT_NE(tcp.session_id(), 0u) << "the arm assigns the session id";
  tcp.Call(kortex::uid::kGetArmState, empty, &state);
  EXPECT_EQ(state.active_state(), pb::ARMSTATE_SERVOING_READY);

  // A session belongs to its connection: the same id on UDP is refused.
  RpcClient udp(Transport::kUdp, "127.0.0.21", arm.udp_port(), {});
  pb::Feedback fb;
  EXPECT_EQ(SubCodeOf([&] { udp.Call(kortex::uid::kRefreshFeedback, empty, &fb); }),
            kortex::sub_error::kInvalidSession);
  udp.CreateSession(Login());
  udp.Call(kortex::uid::kRefreshFeedback, empty, &fb);
  ASSERT_EQ(fb.actuators_size(), 7);

  // Refresh before low-level servoing is refused as a real arm refuses it (issues 54, 106).
  EXPECT_EQ(SubCodeOf([&] { Refresh(&udp, fb, {}, 1); }), kortex::sub_error::kWrongServoingMode);
  // An unknown function of a known service.
  EXPECT_EQ(SubCodeOf([&] { tcp.Call(0x20001, empty, nullptr); }), kortex::sub_error::kUnsupportedMethod);

  tcp.CloseSession();
  EXPECT_EQ(SubCodeOf([&] { tcp.Call(kortex::uid::kGetArmState, empty, &state); }),
            kortex::sub_error::kInvalidSession)
      << "closed";
}

TEST(KortexEndpoint, LowLevelServoingMovesTheArmAcrossTheWrap) {
  model::FullJoints q0 = model::FullJoints::Zero();
  q0[0] = -0.05;  // J1 reads 357.1 deg
  KortexArmServer arm(Gen3(), sim::ArmSimConfig{}, q0, Config("127.0.0.22"));
  RpcClient tcp(Transport::kTcp, "127.0.0.22", arm.tcp_port(), {});
  RpcClient udp(Transport::kUdp, "127.0.0.22", arm.udp_port(), {});
  tcp.CreateSession(Login());
  udp.CreateSession(Login());
  EnterLowLevel(&tcp);
  pb::Empty empty;
  pb::Feedback fb;
  udp.Call(kortex::uid::kRefreshFeedback, empty, &fb);
  EXPECT_NEAR(fb.actuators(0).position(), 360.0 - 0.05 * kortex::kRadToDeg, 1e-3);
  EXPECT_EQ(fb.base().active_state(), pb::ARMSTATE_SERVOING_LOW_LEVEL);
  // J1 from -0.05 rad across 0 at 0.02 deg per ms, the position carried over the wrap.
  pb::Command c;
  double target_deg = fb.actuators(0).position();
  for (int k = 0; k < 350; ++k) {
    target_deg = std::fmod(target_deg + 0.02 + 360.0, 360.0);
    pb::Feedback want = fb;
    want.mutable_actuators(0)->set_position(static_cast<float>(target_deg));
    const pb::Feedback now = Refresh(&udp, want, {}, static_cast<std::uint32_t>(k + 1));
    EXPECT_EQ(now.frame_id(), static_cast<std::uint32_t>(k + 1));
    EXPECT_EQ(now.actuators(3).command_id(), static_cast<std::uint32_t>(k + 1));
    std::this_thread::sleep_for(std::chrono::microseconds(1000));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_NEAR(arm.snapshot().q[0], -0.05 + 7.0 * kortex::kDegToRad, 2e-3);
  EXPECT_EQ(arm.snapshot().state, pb::ARMSTATE_SERVOING_LOW_LEVEL);
  EXPECT_GE(arm.snapshot().counts.refreshes, 350u);
  SetMode(&tcp, pb::SINGLE_LEVEL_SERVOING);
}

TEST(KortexEndpoint, FollowingErrorAndLimitsFaultUntilCleared) {
  model::FullJoints q0 = model::FullJoints::Zero();
  q0[1] = 2.24 - 0.04;  // J2 near its upper limit (2.24 rad)
  KortexArmServer arm(Gen3(), sim::ArmSimConfig{}, q0, Config("127.0.0.23"));
  RpcClient tcp(Transport::kTcp, "127.0.0.23", arm.tcp_port(), {});
  RpcClient udp(Transport::kUdp, "127.0.0.23", arm.udp_port(), {});
  tcp.CreateSession(Login());
  udp.CreateSession(Login());
  EnterLowLevel(&tcp);
  pb::Empty empty;
  pb::Feedback fb;
  udp.Call(kortex::uid::kRefreshFeedback, empty, &fb);

  // 20 deg away from the measured J4: FOLLOWING_ERROR on actuator 4 only, the arm IN_FAULT.
  pb::Feedback after = Refresh(&udp, fb, {0, 0, 0, 20.0, 0, 0, 0}, 1);
  EXPECT_EQ(after.base().active_state(), pb::ARMSTATE_IN_FAULT);
  EXPECT_EQ(after.actuators(3).fault_bank_a(), kortex::fault_a::kFollowingError);
  EXPECT_EQ(after.actuators(2).fault_bank_a(), 0u);
  EXPECT_TRUE(after.actuators(3).status_flags() & kortex::status_flag::kMajorFault);
  // The fault stays: further commands are ignored, low-level servoing refused until ClearFaults.
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  after = Refresh(&udp, fb, {}, 2);
  EXPECT_EQ(after.base().active_state(), pb::ARMSTATE_IN_FAULT);
  EXPECT_EQ(SubCodeOf([&] { SetMode(&tcp, pb::LOW_LEVEL_SERVOING); }), kortex::sub_error::kRobotInFault);
  tcp.Call(kortex::uid::kClearFaults, empty, nullptr);
  pb::ArmStateInformation state;
  tcp.Call(kortex::uid::kGetArmState, empty, &state);
  EXPECT_EQ(state.active_state(), pb::ARMSTATE_SERVOING_READY);

  // A command 1.2 deg beyond J2's limit (near enough not to be a following error).
  EnterLowLevel(&tcp);
  udp.Call(kortex::uid::kRefreshFeedback, empty, &fb);
  after = Refresh(&udp, fb, {0, (2.24 - q0[1]) * kortex::kRadToDeg + 1.2, 0, 0, 0, 0, 0}, 3);
  EXPECT_EQ(after.actuators(1).fault_bank_a(), kortex::fault_a::kJointLimitHigh);
  EXPECT_EQ(after.base().active_state(), pb::ARMSTATE_IN_FAULT);
  EXPECT_LT(arm.snapshot().q[1], 2.24) << "the arm never went past its limit";
}

TEST(KortexEndpoint, WatchdogFaultsASilentLowLevelClient) {
  KortexArmServer arm(Gen3(), sim::ArmSimConfig{}, model::FullJoints::Zero(), Config("127.0.0.24"));
  RpcClient tcp(Transport::kTcp, "127.0.0.24", arm.tcp_port(), {});
  RpcClient udp(Transport::kUdp, "127.0.0.24", arm.udp_port(), {});
  tcp.CreateSession(Login(/*connection_timeout_ms=*/500));
  udp.CreateSession(Login(/*connection_timeout_ms=*/100));
  EnterLowLevel(&tcp);
  pb::Empty empty;
  pb::Feedback fb;
  udp.Call(kortex::uid::kRefreshFeedback, empty, &fb);
  for (int k = 0; k < 20; ++k) {
    Refresh(&udp, fb, {}, static_cast<std::uint32_t>(k + 1));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(arm.snapshot().state, pb::ARMSTATE_SERVOING_LOW_LEVEL);
  std::this_thread::sleep_for(std::chrono::milliseconds(250));  // no Refresh for 250 ms > 100 ms
  EXPECT_EQ(arm.snapshot().state, pb::ARMSTATE_IN_FAULT);
  udp.Call(kortex::uid::kRefreshFeedback, empty, &fb);
  for (int j = 0; j < 7; ++j) EXPECT_EQ(fb.actuators(j).fault_bank_a(), kortex::fault_a::kWatchdogTriggered);
}

// Entering low-level servoing takes the arm's time: GetArmState keeps the old state and Refresh is
// answered ERROR_DEVICE / WRONG_SERVOING_MODE for servoing_transition_ms; RefreshFeedback is
// answered throughout.
TEST(KortexEndpoint, EnteringLowLevelServoingTakesTheTransitionTime) {
  KortexEndpointConfig config = Config("127.0.0.26");
  config.servoing_transition_ms = 150.0;
  KortexArmServer arm(Gen3(), sim::ArmSimConfig{}, model::FullJoints::Zero(), config);
  RpcClient tcp(Transport::kTcp, "127.0.0.26", arm.tcp_port(), {});
  RpcClient udp(Transport::kUdp, "127.0.0.26", arm.udp_port(), {});
  tcp.CreateSession(Login());
  udp.CreateSession(Login());
  pb::Empty empty;
  pb::Feedback fb;
  udp.Call(kortex::uid::kRefreshFeedback, empty, &fb);
  const auto t0 = std::chrono::steady_clock::now();
  SetMode(&tcp, pb::LOW_LEVEL_SERVOING);
  EXPECT_EQ(State(&tcp), pb::ARMSTATE_SERVOING_READY) << "not yet";
  try {
    Refresh(&udp, fb, {}, 1);
    FAIL() << "a Refresh during the transition was served";
  } catch (const CallError& e) {
    EXPECT_EQ(e.error_code(), 3u) << "ERROR_DEVICE, as Kinova's arm reports it";
    EXPECT_EQ(e.sub_code(), kortex::sub_error::kWrongServoingMode);
    EXPECT_NE(std::string(e.what()).find("WRONG_SERVOING_MODE (Wrong servoing mode, must be low level servoing mode)"),
              std::string::npos)
        << e.what();
  }
  udp.Call(kortex::uid::kRefreshFeedback, empty, &fb);
  pb::ArmState s = pb::ARMSTATE_SERVOING_READY;
  while ((s = State(&tcp)) == pb::ARMSTATE_SERVOING_READY) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_EQ(s, pb::ARMSTATE_SERVOING_LOW_LEVEL);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(149));
  EXPECT_NO_THROW(Refresh(&udp, fb, {}, 2));
  SetMode(&tcp, pb::SINGLE_LEVEL_SERVOING);
  EXPECT_EQ(State(&tcp), pb::ARMSTATE_SERVOING_READY) << "leaving is immediate";
}

// ActuatorConfig by device id (Jk = device k), the actuator count and the firmware bundle.
TEST(KortexEndpoint, ControlModesActuatorCountAndFirmware) {
  KortexArmServer arm(Gen3(), sim::ArmSimConfig{}, model::FullJoints::Zero(), Config("127.0.0.27"));
  RpcClient tcp(Transport::kTcp, "127.0.0.27", arm.tcp_port(), {});
  tcp.CreateSession(Login());
  pb::Empty empty;
  pb::ControlModeInformation mode;
  for (std::uint32_t d = 1; d <= 7; ++d) {
    tcp.Call(kortex::uid::kGetControlMode, empty, &mode, d);
    EXPECT_EQ(mode.control_mode(), pb::POSITION) << "device " << d;
  }
  EXPECT_EQ(SubCodeOf([&] { tcp.Call(kortex::uid::kGetControlMode, empty, &mode, 0); }),
            kortex::sub_error::kUnsupportedService)
      << "the base (device 0) has no ActuatorConfig";
  EXPECT_EQ(SubCodeOf([&] { tcp.Call(kortex::uid::kGetControlMode, empty, &mode, 8); }),
            kortex::sub_error::kUnsupportedService);
  pb::ControlModeInformation velocity;
  velocity.set_control_mode(pb::VELOCITY);
  tcp.Call(kortex::uid::kSetControlMode, velocity, nullptr, 5);
  tcp.Call(kortex::uid::kGetControlMode, empty, &mode, 5);
  EXPECT_EQ(mode.control_mode(), pb::VELOCITY);
  tcp.Call(kortex::uid::kGetControlMode, empty, &mode, 4);
  EXPECT_EQ(mode.control_mode(), pb::POSITION) << "one actuator's mode only";
  pb::ActuatorInformation count;
  tcp.Call(kortex::uid::kGetActuatorCount, empty, &count);
  EXPECT_EQ(count.count(), 7u);
  pb::FirmwareBundleVersions v;
  tcp.Call(kortex::uid::kGetFirmwareBundleVersions, empty, &v);
  EXPECT_EQ(v.main_bundle_version(), "slbalance virtual Gen3");
  EXPECT_EQ(arm.snapshot().counts.Calls(kortex::uid::kGetControlMode), 11u);  // 7 + 0, 8 + 5, 4
}

TEST(KortexEndpoint, SilenceDropsEverything) {
  KortexArmServer arm(Gen3(), sim::ArmSimConfig{}, model::FullJoints::Zero(), Config("127.0.0.25"));
  kortex::ClientSettings s;
  s.call_timeout_ms = 30;
  RpcClient udp(Transport::kUdp, "127.0.0.25", arm.udp_port(), s);
  udp.CreateSession(Login());
  arm.Silence(100'000);
  pb::Empty empty;
  pb::Feedback fb;
  EXPECT_THROW(udp.Call(kortex::uid::kRefreshFeedback, empty, &fb), CallError);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  udp.Call(kortex::uid::kRefreshFeedback, empty, &fb);  // answers again
  EXPECT_GE(arm.snapshot().counts.dropped, 1u);
}

}  // namespace
}  // namespace slb::gen3
