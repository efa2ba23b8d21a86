// The wire-level arm client against the virtual arm's endpoint on loopback: sessions on both
// connections, the cycle (frame ids, round-trip times, stale and lost answers), the frame id's
// wrap, the TCP keep-alive (in real time, against the arm on its own thread), errors that name
// the address and the call.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "common/clock.h"
#include "gen3/kortex/arm_client.h"
#include "gen3/kortex_endpoint.h"
#include "tests/gen3/pumped_arm.h"

namespace slb::kortex {
namespace {

model::ArmModel Gen3() {
  return model::LoadArmModel(std::filesystem::path(SLB_TEST_DATA_DIR) / "robots/gen3.toml");
}

struct Rig {
  explicit Rig(const std::string& address, std::uint32_t session_timeout_ms = 60000)
      : server(Gen3(), sim::ArmSimConfig{}, model::FullJoints::Zero(), EndpointConfig(address)) {
    connection.address = address;
    connection.tcp_port = server.tcp_port();
    connection.udp_port = server.udp_port();
    connection.session_inactivity_timeout_ms = session_timeout_ms;
    credentials.username = "admin";
    credentials.password = "pw";
  }
  static gen3::KortexEndpointConfig EndpointConfig(const std::string& address) {
    gen3::KortexEndpointConfig c;
    c.address = address;
    c.tcp_port = 0;
    c.udp_port = 0;
    c.username = "admin";
    c.password = "pw";
    return c;
  }
  gen3::KortexArmServer server;
  ArmConnection connection;
  Credentials credentials;
};

// The client and a virtual arm pumped by this thread (pumped_arm.h): the answer to each Refresh
// is served before the next poll, whatever the machine's load.
struct Pumped {
  explicit Pumped(const std::string& address) : arm(address, model::FullJoints::Zero()) {
    ArmConnection c;
    c.address = address;
    c.tcp_port = arm.endpoint().tcp_port();
    c.udp_port = arm.endpoint().udp_port();
    client = arm.WhilePumping([&] { return std::make_unique<ArmClient>(c, Credentials{"admin", "pw", {}}); });
    arm.WhilePumping([&] {
      client->SetServoingMode(pb::LOW_LEVEL_SERVOING);
      while (client->GetArmState() != pb::ARMSTATE_SERVOING_LOW_LEVEL) {  // the endpoint's transition
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      seed = client->RefreshFeedback();
      return 0;
    });
    for (int j = 0; j < 7; ++j) pos[j] = seed.actuator[j].position_deg;
  }
  ~Pumped() {
    arm.WhilePumping([&] {
      client.reset();
      return 0;
    });
  }
  testing::PumpedArm arm;
  std::unique_ptr<ArmClient> client;
  ArmSample seed;
  std::array<float, 7> pos{}, vel{};
};

TEST(ArmClient, Cycle) {
  Pumped p("127.0.0.31");
  ASSERT_EQ(p.seed.actuators, 7);
  EXPECT_EQ(p.client->name(), "Gen3 at 127.0.0.31");
  std::string error;
  for (int k = 0; k < 300; ++k) {
    ASSERT_TRUE(p.client->SendRefresh(p.pos, p.vel, &error)) << error;
    p.arm.Tick();
    ArmSample s;
    ASSERT_EQ(p.client->PollFeedback(5000, &s, &error), ArmClient::Poll::kFresh) << error;
    EXPECT_EQ(s.frame_id, p.client->frame_id());
    EXPECT_GT(s.rtt_us, 0);
    EXPECT_EQ(s.state, pb::ARMSTATE_SERVOING_LOW_LEVEL);
    ASSERT_TRUE(p.client->Service(&error)) << error;
  }
  EXPECT_EQ(p.client->counts().refreshes_sent, 300u);
  EXPECT_EQ(p.client->counts().feedback_received, 300u);
  // Two Refreshes before one poll: the poll returns the answer to the second; the answer to the
  // first, read on the way, counts as late.
  ASSERT_TRUE(p.client->SendRefresh(p.pos, p.vel, &error));
  ASSERT_TRUE(p.client->SendRefresh(p.pos, p.vel, &error));
  p.arm.Tick();
  ArmSample s;
  ASSERT_EQ(p.client->PollFeedback(5000, &s, &error), ArmClient::Poll::kFresh) << error;
  EXPECT_EQ(s.frame_id, p.client->frame_id());
  EXPECT_EQ(p.client->counts().late, 1u);
  EXPECT_EQ(p.client->counts().feedback_received, 302u);

  p.arm.WhilePumping([&] {
    p.client->Close(/*restore_single_level=*/true);
    return 0;
  });
  EXPECT_EQ(p.arm.endpoint().servoing_mode(), pb::SINGLE_LEVEL_SERVOING);
  EXPECT_EQ(p.arm.endpoint().open_sessions(), 0u) << "both sessions closed";
  EXPECT_EQ(p.arm.endpoint().arm_state(), pb::ARMSTATE_SERVOING_READY) << "left cleanly, no watchdog fault";
}

TEST(ArmClient, FrameIdWrapsAt65535) {
  Pumped p("127.0.0.32");
  p.client->set_frame_id(65534);
  std::string error;
  std::vector<std::uint32_t> ids;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(p.client->SendRefresh(p.pos, p.vel, &error));
    p.arm.Tick();
    ArmSample s;
    ASSERT_EQ(p.client->PollFeedback(5000, &s, &error), ArmClient::Poll::kFresh) << error;
    ids.push_back(s.frame_id);
  }
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{65535, 0, 1}));
}

TEST(ArmClient, QuietArmGivesNoFeedbackThenFreshAgain) {
  Pumped p("127.0.0.33");
  std::string error;
  p.arm.endpoint().Silence(p.arm.now_us() + 20'000);
  int none = 0;
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(p.client->SendRefresh(p.pos, p.vel, &error));
    p.arm.Tick();
    ArmSample s;
    if (p.client->PollFeedback(200, &s, &error) == ArmClient::Poll::kNone) ++none;
  }
  EXPECT_EQ(none, 20) << "the silent arm answers nothing";
  ASSERT_TRUE(p.client->SendRefresh(p.pos, p.vel, &error));
  p.arm.Tick();
  ArmSample s;
  EXPECT_EQ(p.client->PollFeedback(5000, &s, &error), ArmClient::Poll::kFresh) << error;
  EXPECT_GE(p.arm.endpoint().counts().dropped, 20u);
}

// Kinova-kortex2_Gen3_G3L issues 54 and 106: a Refresh the arm cannot take (not, or not yet, in
// low-level servoing) is answered ERROR_DEVICE / WRONG_SERVOING_MODE; the client says so
// (kNotLowLevel) and takes the answers once the arm is in low-level servoing.
TEST(ArmClient, RefreshBeforeLowLevelIsWrongServoingModeThenServed) {
  gen3::KortexEndpointConfig config = testing::PumpedArm::Config("127.0.0.37");
  config.servoing_transition_ms = 200.0;
  testing::PumpedArm arm(model::FullJoints::Zero(), config);
  ArmConnection c;
  c.address = "127.0.0.37";
  c.tcp_port = arm.endpoint().tcp_port();
  c.udp_port = arm.endpoint().udp_port();
  auto client = arm.WhilePumping([&] { return std::make_unique<ArmClient>(c, Credentials{"admin", "pw", {}}); });
  const ArmSample seed = arm.WhilePumping([&] { return client->RefreshFeedback(); });
  EXPECT_EQ(seed.state, pb::ARMSTATE_SERVOING_READY) << "RefreshFeedback is answered in single-level servoing";
  std::array<float, 7> pos{}, vel{};
  for (int j = 0; j < 7; ++j) pos[j] = seed.actuator[j].position_deg;
  std::string error;
  ArmSample s;
  ASSERT_TRUE(client->SendRefresh(pos, vel, &error)) << error;
  arm.Tick();
  EXPECT_EQ(client->PollFeedback(5000, &s, &error), ArmClient::Poll::kNotLowLevel) << error;
  EXPECT_NE(error.find("WRONG_SERVOING_MODE"), std::string::npos) << error;
  arm.WhilePumping([&] {
    client->SetServoingMode(pb::LOW_LEVEL_SERVOING);
    return 0;
  });
  // The endpoint's 200 ms transition on its clock (one ms per Tick; the set-up call's return may
  // have used a little of it): not yet, then served.
  int not_yet = 0, fresh = 0;
  for (int k = 0; k < 300; ++k) {
    ASSERT_TRUE(client->SendRefresh(pos, vel, &error)) << error;
    arm.Tick();
    const ArmClient::Poll p = client->PollFeedback(5000, &s, &error);
    if (p == ArmClient::Poll::kNotLowLevel) {
      EXPECT_EQ(fresh, 0) << "no refusal once served";
      ++not_yet;
    } else {
      ASSERT_EQ(p, ArmClient::Poll::kFresh) << error;
      EXPECT_EQ(s.state, pb::ARMSTATE_SERVOING_LOW_LEVEL);
      ++fresh;
    }
  }
  EXPECT_GE(not_yet, 100);
  EXPECT_LE(not_yet, 201);
  EXPECT_EQ(not_yet + fresh, 300);
  EXPECT_EQ(client->counts().not_low_level, static_cast<std::uint64_t>(not_yet) + 1);
  arm.WhilePumping([&] {
    client.reset();
    return 0;
  });
}

// A read-only client (slb gen3 probe) never sends what could move the arm or change its mode.
TEST(ArmClient, ReadOnlySendsNothingThatMoves) {
  testing::PumpedArm arm("127.0.0.38", model::FullJoints::Zero());
  ArmConnection c;
  c.address = "127.0.0.38";
  c.tcp_port = arm.endpoint().tcp_port();
  c.udp_port = arm.endpoint().udp_port();
  auto client = arm.WhilePumping(
      [&] { return std::make_unique<ArmClient>(c, Credentials{"admin", "pw", {}}, Access::kReadOnly); });
  EXPECT_THROW(client->SetServoingMode(pb::LOW_LEVEL_SERVOING), CallError);
  std::string error;
  EXPECT_FALSE(client->SendRefresh({}, {}, &error));
  EXPECT_NE(error.find("read-only"), std::string::npos) << error;
  arm.WhilePumping([&] {
    EXPECT_EQ(client->GetArmState(), pb::ARMSTATE_SERVOING_READY);
    EXPECT_EQ(client->GetServoingMode(), pb::SINGLE_LEVEL_SERVOING);
    EXPECT_EQ(client->GetActuatorCount(), 7);
    for (int d = 1; d <= 7; ++d) EXPECT_EQ(client->GetControlMode(d), pb::POSITION);
    EXPECT_THROW(client->GetControlMode(0), CallError) << "the base has no ActuatorConfig";
    client->RefreshFeedback();
    client->Close(/*restore_single_level=*/true);
    return 0;
  });
  const gen3::KortexEndpointCounts& n = arm.endpoint().counts();
  EXPECT_EQ(n.Calls(uid::kSetServoingMode), 0u);
  EXPECT_EQ(n.Calls(uid::kRefresh), 0u);
  EXPECT_EQ(n.Calls(uid::kCloseSession), 2u);
  EXPECT_EQ(arm.endpoint().open_sessions(), 0u);
}

TEST(ArmClient, KeepAliveHoldsTheTcpSession) {
  Rig rig("127.0.0.34", /*session_timeout_ms=*/400);
  ArmClient arm(rig.connection, rig.credentials);
  EXPECT_EQ(arm.keepalive_period_us(), 100'000) << "a quarter of the shorter timeout";
  std::string error;
  const std::int64_t end = MonotonicUs() + 1'000'000;
  while (MonotonicUs() < end) {
    ASSERT_TRUE(arm.Service(&error)) << error;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_EQ(arm.GetArmState(), pb::ARMSTATE_SERVOING_READY) << "the session outlived its 400 ms timeout";
  EXPECT_GE(arm.counts().keepalives_sent, 8u);
  // Without the keep-alive it expires, and the error names the address and the call.
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  try {
    arm.GetArmState();
    FAIL() << "an expired session answered";
  } catch (const CallError& e) {
    EXPECT_EQ(e.sub_code(), sub_error::kInvalidSession);
    EXPECT_NE(std::string(e.what()).find("127.0.0.34:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("Base.GetArmState"), std::string::npos) << e.what();
  }
}

TEST(ArmClient, ConnectErrorsNameTheAddress) {
  ArmConnection c;
  c.address = "127.0.0.35";
  c.tcp_port = 1;  // nobody listens
  c.connect_timeout_ms = 200;
  Credentials cr{"admin", "pw", {}};
  try {
    ArmClient arm(c, cr);
    FAIL();
  } catch (const TransportError& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.35:1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("connect"), std::string::npos) << e.what();
  }
  Rig rig("127.0.0.36");
  Credentials wrong{"admin", "nope", {}};
  try {
    ArmClient arm(rig.connection, wrong);
    FAIL();
  } catch (const CallError& e) {
    EXPECT_EQ(e.sub_code(), sub_error::kInvalidPassword);
    EXPECT_NE(std::string(e.what()).find("Session.CreateSession"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace slb::kortex
