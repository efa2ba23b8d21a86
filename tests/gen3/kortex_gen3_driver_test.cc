// The Kortex Gen3 driver against the virtual lab's endpoint on loopback (127.0.0.x), the way the
// controller drives it: Read, then Write, every cycle. The timing of the real 1 kHz loop is
// measured by the long rate test and the benchmark; here the arm is pumped by the test's thread so
// the results do not depend on how a loaded machine schedules threads.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <future>

#include "common/clock.h"
#include "common/error.h"
#include "gen3/kortex/angles.h"
#include "gen3/kortex/header.h"
#include "gen3/kortex/rpc_client.h"
#include "gen3/kortex_gen3_driver.h"
#include "gen3/kortex_lab.h"
#include "tests/gen3/pumped_arm.h"
#include "tests/support/alloc_counter.h"

namespace slb::gen3 {
namespace {

namespace pb = kortex::pb;
namespace fs = std::filesystem;

// A virtual arm pumped by this thread (tests/gen3/pumped_arm.h) and the driver that drives it,
// cycle by cycle on a simulated 1 ms clock: Read, command, Write, the arm serves and steps.
struct Rig {
  Rig(const std::string& address, const model::FullJoints& q0, KortexDriverConfig config = {},
      drivers::LimiterConfig limits = {})
      : Rig(testing::PumpedArm::Config(address), q0, config, limits) {}
  Rig(const KortexEndpointConfig& endpoint, const model::FullJoints& q0, KortexDriverConfig config = {},
      drivers::LimiterConfig limits = {})
      : arm(q0, endpoint), model(arm.model()) {
    const std::string& address = endpoint.address;
    connection.address = address;
    connection.tcp_port = arm.endpoint().tcp_port();
    connection.udp_port = arm.endpoint().udp_port();
    // The simulated clock runs faster than the driver's keep-alive clock (the steady clock): a
    // long inactivity timeout keeps the arm's watchdog out of these tests (the keep-alive has its
    // own test in tests/gen3, in real time).
    connection.connection_inactivity_timeout_ms = 600'000;
    credentials = {"admin", "pw", {}};
    driver = std::make_unique<KortexGen3Driver>(connection, credentials, model, limits, config);
  }
  ~Rig() {  // the driver's last calls (closing the sessions) need the endpoint served
    arm.WhilePumping([&] {
      driver.reset();
      return 0;
    });
  }
  drivers::ReturnType Configure() {
    return arm.WhilePumping([&] { return driver->Configure(); });
  }
  drivers::ReturnType Activate() {
    return arm.WhilePumping([&] { return driver->Activate(); });
  }
  drivers::ReturnType Deactivate() {
    return arm.WhilePumping([&] { return driver->Deactivate(); });
  }
  void Start() {
    ASSERT_EQ(Configure(), drivers::ReturnType::kOk) << driver->error();
    ASSERT_EQ(Activate(), drivers::ReturnType::kOk) << driver->error();
  }
  template <typename F>
  drivers::ReturnType Cycle(F make, drivers::ArmState* state) {
    const std::int64_t now = arm.now_us();
    const drivers::ReturnType r = driver->Read(now, state);
    drivers::ArmCommand c = make(*state);
    c.utime_us = now;
    driver->Write(now, c);
    arm.Tick();
    return r;
  }
  /// Another client of the same arm (a second program, the web app), its blocking calls served.
  template <typename F>
  auto Other(F call) {
    return arm.WhilePumping([&] {
      kortex::RpcClient tcp(kortex::Transport::kTcp, connection.address, connection.tcp_port, {});
      pb::CreateSessionInfo login;
      login.set_username("admin");
      login.set_password("pw");
      login.set_session_inactivity_timeout(60000);
      login.set_connection_inactivity_timeout(600'000);
      tcp.CreateSession(login);
      call(&tcp);
      tcp.CloseSession();
      return 0;
    });
  }
  testing::PumpedArm arm;
  model::ArmModel model;
  kortex::ArmConnection connection;
  kortex::Credentials credentials;
  std::unique_ptr<KortexGen3Driver> driver;
};

drivers::ArmCommand HoldAt(const model::FullJoints& q) {
  drivers::ArmCommand c;
  c.q = q;
  return c;
}

TEST(KortexGen3Driver, LifecycleHoldAndRoundTrips) {
  model::FullJoints q0 = model::FullJoints::Zero();
  q0 << -1.2, 0.7, 1.1, 1.4, 0.0, 0.0, 0.0;
  Rig rig("127.0.0.41", q0);
  rig.Start();
  // Low-level servoing entered as the arm enters it: GetArmState polled through the endpoint's
  // transition (50 ms on its clock, which follows the steady clock during set-up), every
  // actuator's control mode asked, and only then the stream.
  EXPECT_GE(rig.driver->stats().servoing_polls, 2);
  EXPECT_GE(rig.driver->stats().low_level_after_ms, 40.0);
  EXPECT_EQ(rig.arm.endpoint().counts().Calls(kortex::uid::kGetControlMode), 7u);
  EXPECT_EQ(rig.arm.endpoint().counts().Calls(kortex::uid::kRefresh), 0u);
  EXPECT_EQ(rig.arm.endpoint().arm_state(), pb::ARMSTATE_SERVOING_LOW_LEVEL);
  EXPECT_EQ(rig.driver->arm_state_at_configure(), pb::ARMSTATE_SERVOING_READY);
  EXPECT_EQ(rig.arm.endpoint().servoing_mode(), pb::LOW_LEVEL_SERVOING);
  drivers::ArmState s;
  for (int k = 0; k < 300; ++k) rig.Cycle([&](const drivers::ArmState&) { return HoldAt(q0); }, &s);
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(s.q[j], q0[j], 1e-5) << "J" << j + 1 << " read back in rad";
  EXPECT_FALSE(rig.driver->faulted()) << rig.driver->fault();
  const KortexCycleStats& st = rig.driver->stats();
  EXPECT_EQ(st.frames_sent, 300u);
  EXPECT_GE(st.feedback_received, 295u);
  EXPECT_EQ(st.rtt_us.count(), st.feedback_received);
  EXPECT_GT(st.rtt_us.Percentile(0.5), 0);
  EXPECT_LT(st.rtt_us.Percentile(0.5), 1000) << "loopback round trip, us";
  EXPECT_LT(st.max_command_step_deg, 1e-3) << "a hold sends the same position";
  ASSERT_EQ(rig.Deactivate(), drivers::ReturnType::kOk) << rig.driver->error();
  EXPECT_TRUE(rig.driver->servoing_restored());
  EXPECT_EQ(rig.arm.endpoint().servoing_mode(), pb::SINGLE_LEVEL_SERVOING);
  EXPECT_EQ(rig.arm.endpoint().arm_state(), pb::ARMSTATE_SERVOING_READY);
  EXPECT_EQ(rig.arm.endpoint().open_sessions(), 0u);
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(rig.arm.arm().true_q()[j], q0[j], 1e-4) << "the arm did not move";
  // Activate again after a deactivate: new sessions.
  ASSERT_EQ(rig.Activate(), drivers::ReturnType::kOk) << rig.driver->error();
  EXPECT_EQ(rig.arm.endpoint().servoing_mode(), pb::LOW_LEVEL_SERVOING);
  EXPECT_EQ(rig.Deactivate(), drivers::ReturnType::kOk);
}

TEST(KortexGen3Driver, PositionsAcrossTheWrapInBothDirections) {
  model::FullJoints q0 = model::FullJoints::Zero();
  q0[0] = -0.05;  // J1 (continuous) reads 357.1 deg
  q0[1] = -0.03;  // J2 (limited) reads 358.3 deg
  Rig rig("127.0.0.42", q0);
  rig.Start();
  drivers::ArmState s;
  rig.driver->Read(rig.arm.now_us(), &s);
  EXPECT_NEAR(s.q[0], -0.05, 1e-5);
  EXPECT_NEAR(s.q[1], -0.03, 1e-5);
  // Smooth moves x(t) = a + (b - a)(1 - cos(pi t / T)) / 2 of J1 and J2 together (J2 0.02 rad
  // above J1), then back: peak speed |b - a| pi / (2T), peak acceleration |b - a| pi^2 / (2 T^2),
  // inside the limits.
  double max_jump = 0.0;
  auto move = [&](double from, double to, int ms) {
    const double T = ms * 1e-3;
    for (int k = 1; k <= ms + 300; ++k) {  // the move, then 300 ms at rest
      const double t = std::min(k * 1e-3, T);
      const double x = from + (to - from) * 0.5 * (1.0 - std::cos(M_PI * t / T));
      const double v = k * 1e-3 < T ? (to - from) * 0.5 * M_PI / T * std::sin(M_PI * t / T) : 0.0;
      const double before = s.q[0];
      rig.Cycle(
          [&](const drivers::ArmState&) {
            drivers::ArmCommand c = HoldAt(q0);
            c.q[0] = x;
            c.qd[0] = v;
            c.q[1] = x + 0.02;
            c.qd[1] = v;
            return c;
          },
          &s);
      max_jump = std::max(max_jump, std::abs(s.q[0] - before));
    }
  };
  move(-0.05, 0.05, 800);
  EXPECT_NEAR(s.q[0], 0.05, 1e-4);
  EXPECT_NEAR(s.q[1], 0.07, 1e-4);
  EXPECT_NEAR(rig.arm.arm().true_q()[0], 0.05, 1e-4) << "the arm went through 0, not round the other way";
  move(0.05, -0.10, 1000);
  EXPECT_NEAR(s.q[0], -0.10, 1e-4);
  EXPECT_NEAR(s.q[1], -0.08, 1e-4);
  EXPECT_NEAR(rig.arm.arm().true_q()[0], -0.10, 1e-4);
  EXPECT_LT(max_jump, 1e-3) << "the angle read never jumps by a turn";
  // Peak speed 0.15 pi / 2 = 0.24 rad/s: 0.0135 deg per ms.
  EXPECT_LT(rig.driver->stats().max_command_step_deg, 0.02);
  EXPECT_GT(rig.driver->stats().max_command_step_deg, 0.005);
  EXPECT_FALSE(rig.driver->faulted()) << rig.driver->fault();
  EXPECT_EQ(rig.arm.endpoint().arm_state(), pb::ARMSTATE_SERVOING_LOW_LEVEL);
}

TEST(KortexGen3Driver, LimitedJointsReadInsideTheirLimitsWhateverTheHomePosture) {
  // The left arm's home has J2 = J4 = pi/2; a J2 at -2.0 rad (reads 245.4 deg) must read -2.0,
  // not 4.28 (the turn nearest the home posture), and a continuous J1 at 3.0 stays at 3.0.
  model::FullJoints q0 = model::FullJoints::Zero();
  q0 << 3.0, -2.0, 0.0, -2.5, 0.0, 1.0, 0.0;
  Rig rig("127.0.0.49", q0);
  rig.model.home_rad = {1.5708, 1.5708, 1.5708, 1.5708, 0.0, 0.0, 0.0};
  rig.driver = std::make_unique<KortexGen3Driver>(rig.connection, rig.credentials, rig.model, drivers::LimiterConfig{},
                                                  KortexDriverConfig{.hold_wrist_at_measured = true});
  rig.Start();
  drivers::ArmState s;
  rig.driver->Read(rig.arm.now_us(), &s);  // the activation's feedback
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(s.q[j], q0[j], 1e-5) << "J" << j + 1 << " at activation";
  for (int k = 0; k < 20; ++k) rig.Cycle([&](const drivers::ArmState&) { return HoldAt(q0); }, &s);
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(s.q[j], q0[j], 1e-5) << "J" << j + 1;
  EXPECT_LT(rig.driver->stats().max_command_step_deg, 1e-3);
  EXPECT_FALSE(rig.driver->faulted()) << rig.driver->fault();
}

// A 60 ms gap in the feedback (nothing in, nothing out) while the controller's command moves on:
// the driver bridges it (the last command repeated at rest, the controller's moving command not
// sent without feedback), counts it, and after it brings the stream back to the controller's
// command no faster than the step cap. No fault: the budget is 100 ms (5 x the 20 ms stale timeout).
TEST(KortexGen3Driver, SixtyMillisecondGapIsBridgedAndReported) {
  model::FullJoints q0 = model::FullJoints::Zero();
  q0 << 0.3, 0.5, -0.4, 1.2, 0.0, 0.0, 0.0;
  Rig rig("127.0.0.43", q0);
  EXPECT_DOUBLE_EQ(rig.driver->feedback_budget_ms(), 100.0);
  rig.Start();
  drivers::ArmState s;
  int k = 0;
  // J1 commanded along a 0.3 rad/s ramp the whole time.
  auto ramp = [&](const drivers::ArmState&) {
    drivers::ArmCommand c = HoldAt(q0);
    const double t = std::max(0, k - 100) * 1e-3;
    c.q[0] = q0[0] + 0.3 * t;
    c.qd[0] = k > 100 ? 0.3 : 0.0;
    return c;
  };
  for (; k < 300; ++k) rig.Cycle(ramp, &s);
  ASSERT_FALSE(rig.driver->faulted()) << rig.driver->fault();
  const double before_deg = rig.driver->stats().max_command_step_deg;
  rig.arm.endpoint().Silence(rig.arm.now_us() + 60'000);  // 60 ms: nothing in, nothing out
  int bridged_cycles = 0;
  for (int i = 0; i < 200; ++i, ++k) {
    rig.Cycle(ramp, &s);
    if (rig.driver->last_flags() == drivers::kLimiterBridged) ++bridged_cycles;
  }
  const KortexCycleStats& st = rig.driver->stats();
  EXPECT_FALSE(rig.driver->faulted()) << rig.driver->fault();
  EXPECT_EQ(st.gaps, 1u);
  // The read that follows the silence's start takes the answer served just before it; the next 60
  // find nothing; the gap is the time between the answers on either side.
  EXPECT_GE(st.longest_gap_cycles, 59);
  EXPECT_LE(st.longest_gap_cycles, 61);
  EXPECT_GE(st.longest_gap_ms, 59.0);
  EXPECT_LE(st.longest_gap_ms, 62.0);
  EXPECT_EQ(static_cast<int>(st.bridged), st.longest_gap_cycles);
  EXPECT_EQ(bridged_cycles, st.longest_gap_cycles) << "every cycle of the gap repeated the last command";
  // 0.3 rad/s is 0.0172 deg per cycle; the return after the gap is at most the cap, 1.536e-3 rad.
  EXPECT_LT(before_deg, 0.018);
  EXPECT_LE(st.max_command_step_deg, rig.driver->limiter().max_step(0) * kortex::kRadToDeg + 1e-4);
  EXPECT_GT(rig.driver->limiter().step_capped_count(), 0u) << "the stream caught up at the cap";
  EXPECT_NEAR(s.q[0], q0[0] + 0.3 * (k - 101) * 1e-3, 0.02) << "back on the controller's ramp";
  EXPECT_EQ(rig.arm.endpoint().arm_state(), pb::ARMSTATE_SERVOING_LOW_LEVEL) << "the arm never faulted";
  EXPECT_EQ(rig.Deactivate(), drivers::ReturnType::kOk);
  EXPECT_TRUE(rig.driver->servoing_restored());
}

// A gap longer than the budget faults (and the fault stays when the answers come back).
TEST(KortexGen3Driver, GapPastTheBudgetFaults) {
  model::FullJoints q0 = model::FullJoints::Zero();
  q0 << 0.3, 0.5, -0.4, 1.2, 0.0, 0.0, 0.0;
  KortexDriverConfig config;
  config.feedback_budget_ms = 40.0;
  Rig rig("127.0.0.50", q0, config);
  rig.Start();
  drivers::ArmState s;
  for (int k = 0; k < 100; ++k) rig.Cycle([&](const drivers::ArmState&) { return HoldAt(q0); }, &s);
  rig.arm.endpoint().Silence(rig.arm.now_us() + 150'000);
  int cycles_to_fault = -1;
  for (int k = 0; k < 300; ++k) {
    rig.Cycle([&](const drivers::ArmState&) { return HoldAt(q0); }, &s);
    if (cycles_to_fault < 0 && rig.driver->faulted()) cycles_to_fault = k + 1;
  }
  // One read takes the answer served before the silence; then 41 ms without one pass the budget.
  EXPECT_EQ(cycles_to_fault, 42);
  EXPECT_NE(rig.driver->fault().find("Gen3 at 127.0.0.50: no feedback for 41 ms"), std::string::npos)
      << rig.driver->fault();
  EXPECT_NE(rig.driver->fault().find("feedback_budget_ms"), std::string::npos) << rig.driver->fault();
  EXPECT_EQ(rig.driver->last_flags(), drivers::kLimiterHold) << "the base class holds";
  EXPECT_GT(rig.driver->stats().feedback_received, 200u) << "feedback flows again";
  EXPECT_TRUE(rig.driver->faulted()) << "no automatic clear";
  EXPECT_LT(rig.driver->stats().max_command_step_deg, 1e-3) << "no jump: the hold continues where it was";
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(rig.arm.arm().true_q()[j], q0[j], 1e-4);
}

// Kinova-kortex2_Gen3_G3L issues 54 and 106: a real arm answers a Refresh it cannot take yet with
// ERROR_DEVICE / WRONG_SERVOING_MODE. Here the endpoint's base reports SERVOING_LOW_LEVEL 200 ms
// before its cyclic path takes commands: those early answers are "not yet" (bridged, counted),
// then the stream is served, and nothing faults or moves.
TEST(KortexGen3Driver, EarlyRefreshAnsweredWrongServoingModeThenServed) {
  model::FullJoints q0 = model::FullJoints::Zero();
  q0 << 0.3, 0.5, -0.4, 1.2, 0.0, 0.0, 0.0;
  KortexEndpointConfig endpoint = testing::PumpedArm::Config("127.0.0.51");
  endpoint.refresh_lag_ms = 200.0;
  Rig rig(endpoint, q0);
  rig.Start();
  drivers::ArmState s;
  for (int k = 0; k < 400; ++k) rig.Cycle([&](const drivers::ArmState&) { return HoldAt(q0); }, &s);
  const KortexCycleStats& st = rig.driver->stats();
  EXPECT_FALSE(rig.driver->faulted()) << rig.driver->fault();
  // The lag runs on the endpoint's clock from the end of the transition; the set-up calls after it
  // (control modes, RefreshFeedback) used part of it, so at most 200 early answers remain.
  EXPECT_GE(st.not_yet, 100u);
  EXPECT_LE(st.not_yet, 201u);
  EXPECT_EQ(rig.arm.endpoint().counts().error_frames, st.not_yet);
  EXPECT_EQ(st.feedback_received + st.not_yet, 399u) << "every cycle after the first had an answer";
  EXPECT_EQ(st.lost, 0u);
  EXPECT_EQ(st.gaps, 0u) << "an answer, even WRONG_SERVOING_MODE, is no gap";
  EXPECT_GE(rig.arm.endpoint().counts().refreshes, 198u) << "then served";
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(rig.arm.arm().true_q()[j], q0[j], 1e-4);
  // Once served, the same answer means the arm left low-level servoing: a fault.
  rig.Other([](kortex::RpcClient* tcp) {
    pb::ServoingModeInformation m;
    m.set_servoing_mode(pb::SINGLE_LEVEL_SERVOING);
    tcp->Call(kortex::uid::kSetServoingMode, m, nullptr);
  });
  for (int k = 0; k < 5; ++k) rig.Cycle([&](const drivers::ArmState&) { return HoldAt(q0); }, &s);
  ASSERT_TRUE(rig.driver->faulted());
  EXPECT_NE(rig.driver->fault().find("the arm left low-level servoing"), std::string::npos) << rig.driver->fault();
  EXPECT_NE(rig.driver->fault().find("WRONG_SERVOING_MODE"), std::string::npos) << rig.driver->fault();
}

// An arm that never gets to low-level servoing within servoing_wait_ms: refused, the setting and
// the state named, single-level servoing restored, nothing streamed.
TEST(KortexGen3Driver, NoLowLevelWithinTheWaitIsRefused) {
  KortexEndpointConfig endpoint = testing::PumpedArm::Config("127.0.0.52");
  endpoint.servoing_transition_ms = 1e6;
  KortexDriverConfig config;
  config.servoing_wait_ms = 80.0;
  Rig rig(endpoint, model::FullJoints::Zero(), config);
  ASSERT_EQ(rig.Configure(), drivers::ReturnType::kOk) << rig.driver->error();
  EXPECT_EQ(rig.Activate(), drivers::ReturnType::kError);
  const std::string e = rig.driver->error();
  EXPECT_NE(e.find("Gen3 at 127.0.0.52: activate: the arm did not enter low-level servoing within 80 ms"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("ARMSTATE_SERVOING_READY"), std::string::npos) << e;
  EXPECT_NE(e.find("servoing_wait_ms"), std::string::npos) << e;
  EXPECT_EQ(rig.arm.endpoint().servoing_mode(), pb::SINGLE_LEVEL_SERVOING);
  EXPECT_EQ(rig.arm.endpoint().counts().Calls(kortex::uid::kRefresh), 0u);
}

// An actuator left in torque control by another program: the driver asks every actuator's control
// mode before streaming and refuses, naming it; the arm is back in single-level servoing and no
// Refresh was ever sent.
TEST(KortexGen3Driver, ActuatorNotInPositionModeIsRefused) {
  Rig rig("127.0.0.53", model::FullJoints::Zero());
  rig.Other([](kortex::RpcClient* tcp) {
    pb::ControlModeInformation m;
    m.set_control_mode(pb::TORQUE);
    tcp->Call(kortex::uid::kSetControlMode, m, nullptr, /*device_id=*/3);
  });
  ASSERT_EQ(rig.arm.endpoint().control_mode(2), pb::TORQUE);
  ASSERT_EQ(rig.Configure(), drivers::ReturnType::kOk) << rig.driver->error();
  EXPECT_EQ(rig.Activate(), drivers::ReturnType::kError);
  const std::string e = rig.driver->error();
  EXPECT_NE(e.find("actuator J3 (device 3) is in TORQUE control mode, not POSITION"), std::string::npos) << e;
  EXPECT_EQ(rig.arm.endpoint().servoing_mode(), pb::SINGLE_LEVEL_SERVOING);
  EXPECT_EQ(rig.arm.endpoint().counts().Calls(kortex::uid::kRefresh), 0u);
  // Set back to POSITION, the same driver activates.
  rig.Other([](kortex::RpcClient* tcp) {
    pb::ControlModeInformation m;
    m.set_control_mode(pb::POSITION);
    tcp->Call(kortex::uid::kSetControlMode, m, nullptr, /*device_id=*/3);
  });
  EXPECT_EQ(rig.Activate(), drivers::ReturnType::kOk) << rig.driver->error();
}

// The controller asks for a 10 deg step of J1: no Refresh moves a joint further than its velocity
// limit x 1 ms x 1.1 from the last one sent (the limiter's step cap), and the arm gets there at
// the cap's pace.
TEST(KortexGen3Driver, CommandStepAboveTheCapIsClipped) {
  model::FullJoints q0 = model::FullJoints::Zero();
  q0 << 0.3, 0.5, -0.4, 1.2, 0.0, 0.0, 0.0;
  Rig rig("127.0.0.54", q0);
  rig.Start();
  drivers::ArmState s;
  for (int k = 0; k < 20; ++k) rig.Cycle([&](const drivers::ArmState&) { return HoldAt(q0); }, &s);
  const double cap_rad = 1.3963 * 1.1 * 1e-3;  // data/robots/gen3.toml J1 velocity_limit, step_margin 0.1
  EXPECT_DOUBLE_EQ(rig.driver->limiter().max_step(0), cap_rad);
  const double step = 10.0 * kortex::kDegToRad;
  int cycles = 0;
  for (; cycles < 1500; ++cycles) {
    rig.Cycle(
        [&](const drivers::ArmState&) {
          drivers::ArmCommand c = HoldAt(q0);
          c.q[0] = q0[0] + step;
          return c;
        },
        &s);
    if (cycles == 0) {
      EXPECT_EQ(rig.driver->last_flags() & drivers::kLimiterStepCapped, drivers::kLimiterStepCapped);
    }
  }
  EXPECT_LE(rig.driver->stats().max_command_step_deg, cap_rad * kortex::kRadToDeg + 1e-4);
  EXPECT_GE(rig.driver->stats().max_command_step_deg, cap_rad * kortex::kRadToDeg - 1e-3);
  // 0.17453 rad at 1.5359e-3 rad per cycle: 113 capped cycles (113.6 caps' worth).
  EXPECT_EQ(rig.driver->limiter().step_capped_count(), 113u);
  EXPECT_NEAR(rig.arm.arm().true_q()[0], q0[0] + step, 2e-3) << "the arm got there (at its acceleration limit)";
  EXPECT_FALSE(rig.driver->faulted()) << rig.driver->fault();
}

TEST(KortexGen3Driver, ActuatorFaultLatchesAndIsNeverCleared) {
  model::FullJoints q0 = model::FullJoints::Zero();
  q0 << 0.3, 0.5, -0.4, 1.2, 0.0, 0.0, 0.0;
  Rig rig("127.0.0.44", q0);
  rig.Start();
  drivers::ArmState s;
  for (int k = 0; k < 50; ++k) rig.Cycle([&](const drivers::ArmState&) { return HoldAt(q0); }, &s);
  rig.arm.endpoint().InjectActuatorFault(3, kortex::fault_a::kFollowingError, rig.arm.now_us());
  int k = 0;
  for (; k < 20 && !rig.driver->faulted(); ++k) rig.Cycle([&](const drivers::ArmState&) { return HoldAt(q0); }, &s);
  ASSERT_TRUE(rig.driver->faulted());
  EXPECT_LE(k, 2);
  const std::string fault = rig.driver->fault();
  EXPECT_NE(fault.find("Gen3 at 127.0.0.44"), std::string::npos) << fault;
  EXPECT_NE(fault.find("J4"), std::string::npos) << fault;
  EXPECT_NE(fault.find("FOLLOWING_ERROR"), std::string::npos) << fault;
  for (int i = 0; i < 100; ++i) rig.Cycle([&](const drivers::ArmState&) { return HoldAt(q0); }, &s);
  EXPECT_TRUE(rig.driver->faulted());
  EXPECT_EQ(rig.driver->fault(), fault) << "the first reason is kept";
  EXPECT_EQ(rig.arm.endpoint().arm_state(), pb::ARMSTATE_IN_FAULT)
      << "the driver never clears the arm's fault";
  // Deactivate still restores what it can and closes the sessions; a new activation is refused
  // while the arm is in fault.
  rig.Deactivate();
  EXPECT_EQ(rig.arm.endpoint().open_sessions(), 0u);
  EXPECT_EQ(rig.Activate(), drivers::ReturnType::kError);
  EXPECT_NE(rig.driver->error().find("ROBOT_IN_FAULT"), std::string::npos) << rig.driver->error();
}

TEST(KortexGen3Driver, CommandsStayNearTheArmAndTheWristIsHeld) {
  model::FullJoints q0 = model::FullJoints::Zero();
  q0 << 0.3, 0.5, -0.4, 1.2, 0.0, 0.0, 0.0;
  // The step cap out of the way (a margin of 1e6): the lead limit is the guard tested here.
  drivers::LimiterConfig no_cap;
  no_cap.step_margin = 1e6;
  Rig rig("127.0.0.45", q0, {}, no_cap);
  rig.Start();
  drivers::ArmState s;
  // A command 1 rad away on J1 and a wrist command: the limiter lets J1 through (inside its
  // limits), the driver sends at most 5 deg ahead of the arm; J5-J7 stay at their held angles.
  for (int k = 0; k < 600; ++k) {
    rig.Cycle(
        [&](const drivers::ArmState&) {
          drivers::ArmCommand c = HoldAt(q0);
          c.q[0] = q0[0] + 1.0;
          c.q[5] = 1.0;
          return c;
        },
        &s);
  }
  EXPECT_GT(rig.driver->stats().lead_clamped, 300u);
  EXPECT_EQ(rig.arm.endpoint().arm_state(), pb::ARMSTATE_SERVOING_LOW_LEVEL) << "no following-error fault";
  EXPECT_GT(rig.arm.arm().true_q()[0], q0[0] + 0.2) << "J1 moves towards the target";
  EXPECT_NEAR(rig.arm.arm().true_q()[5], 0.0, 1e-4) << "J6 held";
  EXPECT_FALSE(rig.driver->faulted()) << rig.driver->fault();
}

TEST(KortexGen3Driver, ErrorsNameTheAddressAndTheCall) {
  model::FullJoints q0 = model::FullJoints::Zero();
  q0[5] = 0.3;  // J6 at 17 deg, held at 0
  Rig rig("127.0.0.46", q0);
  rig.credentials.password = "wrong";
  KortexGen3Driver bad(rig.connection, rig.credentials, rig.model, drivers::LimiterConfig{}, {});
  EXPECT_EQ(rig.arm.WhilePumping([&] { return bad.Configure(); }), drivers::ReturnType::kError);
  EXPECT_NE(bad.error().find("Gen3 at 127.0.0.46"), std::string::npos) << bad.error();
  EXPECT_NE(bad.error().find("Session.CreateSession"), std::string::npos) << bad.error();
  EXPECT_NE(bad.error().find("INVALID_PASSWORD"), std::string::npos) << bad.error();

  ASSERT_EQ(rig.Configure(), drivers::ReturnType::kOk) << rig.driver->error();
  EXPECT_EQ(rig.Activate(), drivers::ReturnType::kError);
  EXPECT_NE(rig.driver->error().find("J6 is at 17.2 deg, held at 0.0 deg"), std::string::npos)
      << rig.driver->error();
  EXPECT_EQ(rig.arm.endpoint().servoing_mode(), pb::SINGLE_LEVEL_SERVOING)
      << "a refused activation leaves low-level";

  kortex::ArmConnection nobody = rig.connection;
  nobody.address = "127.0.0.47";
  nobody.connect_timeout_ms = 200;
  KortexGen3Driver absent(nobody, rig.credentials, rig.model, drivers::LimiterConfig{}, {});
  EXPECT_EQ(absent.Configure(), drivers::ReturnType::kError);
  EXPECT_NE(absent.error().find("127.0.0.47"), std::string::npos) << absent.error();
  EXPECT_NE(absent.error().find("connect"), std::string::npos) << absent.error();
}

// An arm that reads the TCP length in the other byte order drops the connection (or waits for a
// frame hundreds of megabytes long): configure says which setting to check, both ways round.
TEST(KortexGen3Driver, WrongTcpLengthByteOrderIsNamed) {
  for (kortex::ByteOrder arm_order : {kortex::ByteOrder::kLittle, kortex::ByteOrder::kBig}) {
    KortexEndpointConfig endpoint = testing::PumpedArm::Config("127.0.0.55");
    endpoint.tcp_length_order = arm_order;
    Rig rig(endpoint, model::FullJoints::Zero());
    rig.connection.tcp_length_order =
        arm_order == kortex::ByteOrder::kBig ? kortex::ByteOrder::kLittle : kortex::ByteOrder::kBig;
    auto wrong = std::make_unique<KortexGen3Driver>(rig.connection, rig.credentials, rig.model,
                                                    drivers::LimiterConfig{}, KortexDriverConfig{});
    EXPECT_EQ(rig.arm.WhilePumping([&] { return wrong->Configure(); }), drivers::ReturnType::kError);
    const std::string e = wrong->error();
    EXPECT_NE(e.find("Gen3 at 127.0.0.55: configure:"), std::string::npos) << e;
    EXPECT_NE(e.find("Session.CreateSession"), std::string::npos) << e;
    EXPECT_NE(e.find(std::string("check the lab config's tcp_length_byte_order (now \"") +
                     kortex::ByteOrderName(rig.connection.tcp_length_order) + "\""),
              std::string::npos)
        << e;
    // CreateSessionInfo {"admin", 60000, "pw", 600000}: 7 + 4 + 4 + 4 = 19 payload bytes; the frame
    // 22 (header field) + 21 (payload field) = 43 bytes = 0x2B, read in the other order 0x2B000000.
    EXPECT_NE(e.find("our 43-byte frame read " + std::string(kortex::ByteOrderName(arm_order)) +
                     "-endian is 721420288 bytes long"),
              std::string::npos)
        << e;
    rig.connection.tcp_length_order = arm_order;  // the arm's order works
    auto right = std::make_unique<KortexGen3Driver>(rig.connection, rig.credentials, rig.model,
                                                    drivers::LimiterConfig{}, KortexDriverConfig{});
    EXPECT_EQ(rig.arm.WhilePumping([&] { return right->Configure(); }), drivers::ReturnType::kOk) << right->error();
    rig.arm.WhilePumping([&] {
      wrong.reset();
      right.reset();
      return 0;
    });
  }
}

TEST(KortexGen3Driver, CycleAllocatesNothing) {
  model::FullJoints q0 = model::FullJoints::Zero();
  q0 << 0.3, 0.5, -0.4, 1.2, 0.0, 0.0, 0.0;
  Rig rig("127.0.0.48", q0);
  rig.Start();
  drivers::ArmState s;
  auto moving = [&](int k) {
    drivers::ArmCommand c = HoldAt(q0);
    c.q[0] = q0[0] + 0.05 * std::sin(k * 1e-3 * 2.0);
    c.qd[0] = 0.1 * std::cos(k * 1e-3 * 2.0);
    return c;
  };
  for (int k = 0; k < 50; ++k)
    rig.Cycle([&](const drivers::ArmState&) { return moving(k); }, &s);  // buffers grow to size
  std::int64_t allocations = 0;
  for (int k = 50; k < 2050; ++k) {
    const std::int64_t now = rig.arm.now_us();
    drivers::ArmCommand c = moving(k);
    c.utime_us = now;
    {
      testing::ScopedAllocCounter count;
      rig.driver->Read(now, &s);
      rig.driver->Write(now, c);
      allocations += count.count();
    }
    rig.arm.Tick();
  }
  EXPECT_EQ(allocations, 0) << "heap allocations in 2000 cycles of Read + Write";
  EXPECT_GE(rig.driver->stats().feedback_received, 2000u);
}

// The virtual lab's topology: the backpack's two arms served at the addresses of
// data/lab/gen3_arms_virtual.toml (127.0.0.2 and .3, ports 10000 / 10001) and the drivers the
// controller would build from the same file, all pumped from one loop as slb-lab's would be.
TEST(KortexLab, VirtualLabTopology) {
  const fs::path data(SLB_TEST_DATA_DIR);
  const KortexLab lab = LoadKortexLab(data / "lab/gen3_arms_virtual.toml");
  const model::BackpackModel backpack = model::LoadBackpack(data / "backpack.toml");
  std::vector<std::unique_ptr<sim::Gen3Arm>> arms;
  std::vector<sim::Gen3Arm*> arm_ptrs;
  for (const model::ArmModel& m : backpack.arms) {
    arms.push_back(std::make_unique<sim::Gen3Arm>(m, sim::ArmSimConfig{}, 1e-3));
    arms.back()->Reset(Eigen::Map<const model::FullJoints>(m.home_rad.data()));
    arm_ptrs.push_back(arms.back().get());
  }
  std::vector<std::unique_ptr<gen3::KortexEndpoint>> endpoints;
  try {
    endpoints = gen3::MakeKortexEndpoints(lab.arms, lab.credentials, backpack, arm_ptrs);
  } catch (const kortex::TransportError& e) {
    GTEST_SKIP() << "the virtual lab's addresses are in use (another run?): " << e.what();
  }
  std::vector<gen3::KortexEndpoint*> served;
  for (auto& e : endpoints) served.push_back(e.get());
  auto drivers = MakeKortexDrivers(lab, backpack, drivers::LimiterConfig{});
  // Blocking set-up calls on a helper thread while this one serves.
  auto pumping = [&](auto call) {
    auto done = std::async(std::launch::async, call);
    while (done.wait_for(std::chrono::microseconds(0)) != std::future_status::ready) {
      gen3::WaitAndPump(served, MonotonicUs() + 200);
    }
    return done.get();
  };
  for (auto& d : drivers) {
    ASSERT_EQ(pumping([&] { return d->Configure(); }), drivers::ReturnType::kOk) << d->error();
    ASSERT_EQ(pumping([&] { return d->Activate(); }), drivers::ReturnType::kOk) << d->error();
  }
  drivers::ArmState s;
  for (int k = 0; k < 300; ++k) {
    const std::int64_t now = 1'000'000 + k * 1000;
    for (std::size_t a = 0; a < drivers.size(); ++a) {
      drivers[a]->Read(now, &s);
      drivers::ArmCommand c = HoldAt(Eigen::Map<const model::FullJoints>(backpack.arms[a].home_rad.data()));
      c.utime_us = now;
      drivers[a]->Write(now, c);
    }
    gen3::WaitAndPump(served, MonotonicUs() + 300);  // serve what the drivers sent
    for (auto& arm : arms) arm->Step(model::Pose::Identity());
  }
  for (std::size_t a = 0; a < drivers.size(); ++a) {
    EXPECT_FALSE(drivers[a]->faulted()) << drivers[a]->fault();
    EXPECT_GE(drivers[a]->stats().feedback_received, 290u) << drivers[a]->name();
    for (int j = 0; j < 7; ++j) EXPECT_NEAR(arms[a]->true_q()[j], backpack.arms[a].home_rad[j], 1e-4);
    EXPECT_EQ(endpoints[a]->arm_state(), pb::ARMSTATE_SERVOING_LOW_LEVEL);
  }
  for (auto& d : drivers) EXPECT_EQ(pumping([&] { return d->Deactivate(); }), drivers::ReturnType::kOk) << d->error();
  for (auto& e : endpoints) EXPECT_EQ(e->servoing_mode(), pb::SINGLE_LEVEL_SERVOING);
  pumping([&] {
    drivers.clear();
    return 0;
  });
}

TEST(KortexLab, DriversForTheBackpacksArms) {
  const KortexLab lab =
      LoadKortexLab(std::filesystem::path(SLB_TEST_DATA_DIR) / "lab/gen3_arms_virtual.toml");
  EXPECT_EQ(lab.credentials.username, "admin");
  ASSERT_TRUE(lab.driver.feedback_budget_ms.has_value());
  EXPECT_EQ(*lab.driver.feedback_budget_ms, 100.0);
  const model::BackpackModel backpack =
      model::LoadBackpack(std::filesystem::path(SLB_TEST_DATA_DIR) / "backpack.toml");
  const auto drivers = MakeKortexDrivers(lab, backpack, drivers::LimiterConfig{});
  ASSERT_EQ(drivers.size(), 2u);
  EXPECT_EQ(drivers[0]->name(), "Gen3 at 127.0.0.2");
  EXPECT_EQ(drivers[1]->name(), "Gen3 at 127.0.0.3");
  // The [driver] table: the budget in ms; the old key in cycles is refused with its replacement.
  const fs::path dir = fs::temp_directory_path() / ("slb_kortex_lab_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "cred.toml") << "username = \"a\"\npassword = \"b\"\n";
  auto lab_with = [&](const std::string& driver) {
    std::ofstream(dir / "lab.toml") << "credentials = \"cred.toml\"\n[driver]\n"
                                    << driver << "\n[[arm]]\nmount = \"left\"\naddress = \"1.2.3.4\"\n";
    return dir / "lab.toml";
  };
  EXPECT_EQ(*LoadKortexLab(lab_with("feedback_budget_ms = 250")).driver.feedback_budget_ms, 250.0);
  EXPECT_FALSE(LoadKortexLab(lab_with("servoing_wait_ms = 500")).driver.feedback_budget_ms.has_value())
      << "unset: the default tied to the stale-command timeout";
  try {
    LoadKortexLab(lab_with("feedback_budget_cycles = 3"));
    FAIL() << "the old key loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("driver.feedback_budget_cycles: replaced by feedback_budget_ms"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(LoadKortexLab(lab_with("feedback_budget_ms = 0")), Error);
  EXPECT_THROW(LoadKortexLab(lab_with("servoing_wait_ms = 1")), Error);
  fs::remove_all(dir);
  const model::BackpackModel four =
      model::LoadBackpack(std::filesystem::path(SLB_TEST_DATA_DIR) / "backpack_4arms.toml");
  EXPECT_THROW(MakeKortexDrivers(lab, four, drivers::LimiterConfig{}), Error) << "two mounts without an arm";
}

}  // namespace
}  // namespace slb::gen3
