// The bus's trust model (comm/bus_trust.h, the checks of TrialEventInbox) and the plausibility of
// feedback (comm/plausible.h), against the limits of the shipped robot file.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "comm/bus_trust.h"
#include "comm/plausible.h"
#include "comm/trial_wire.h"
#include "common/error.h"
#include "common/realtime.h"
#include "model/backpack.h"
#include "model/study.h"

namespace slb::comm {
namespace {

TEST(BusTrust, NoncesAreNonZeroAndDistinct) {
  std::set<std::int64_t> seen;
  for (int i = 0; i < 1000; ++i) {
    const std::int64_t n = NewNonce();
    EXPECT_GT(n, 0);
    seen.insert(n);
  }
  EXPECT_EQ(seen.size(), 1000u);
}

TEST(BusTrust, SequenceGateTakesOnlyNewerMessages) {
  SequenceGate g;
  EXPECT_TRUE(g.Accept(5));
  EXPECT_FALSE(g.Accept(5));
  EXPECT_FALSE(g.Accept(4));
  EXPECT_TRUE(g.Accept(6));
  g.Reset();
  EXPECT_TRUE(g.Accept(1));
}

TEST(BusTrust, UrlsWithTtlAboveZeroAreRefusedUnlessAllowed) {
  EXPECT_EQ(CheckLcmUrl("udpm://239.255.76.67:7667?ttl=0", false), "");
  EXPECT_EQ(CheckLcmUrl("udpm://239.255.76.67:7667", false), "");
  EXPECT_EQ(CheckLcmUrl("file:///tmp/x.log?mode=r", false), "");
  EXPECT_THROW(CheckLcmUrl("udpm://239.255.76.67:7667?ttl=1", false), Error);
  EXPECT_THROW(CheckLcmUrl("udpm://239.255.76.67:7667?recv_buf_size=100&ttl=32", false), Error);
  EXPECT_THROW(CheckLcmUrl("udpm://239.255.76.67:7667?ttl=x", false), Error);
  const std::string w = CheckLcmUrl("udpm://239.255.76.67:7667?ttl=1", true);
  EXPECT_NE(w.find("WARNING"), std::string::npos) << w;
  EXPECT_NE(w.find("ttl=1"), std::string::npos) << w;
}

class Plausible : public ::testing::Test {
 protected:
  model::BackpackModel backpack_ = model::LoadBackpack(std::string(SLB_TEST_DATA_DIR) + "/backpack.toml");
  PlausibleBounds b_;
  drivers::ArmState Home() const {
    drivers::ArmState s;
    for (int j = 0; j < 7; ++j) s.q[j] = backpack_.arms[0].home_rad[static_cast<std::size_t>(j)];
    return s;
  }
};

TEST_F(Plausible, ArmStatusWithinTheRobotFilesLimitsPlusMargin) {
  std::string why;
  EXPECT_TRUE(PlausibleArm(Home(), backpack_.arms[0], b_, &why)) << why;
  // J2 limit of the Gen3 file: +-2.24 rad; 2.24 + 0.1 is still a measurement, 2.24 + 0.3 is not.
  drivers::ArmState s = Home();
  s.q[1] = 2.34;
  EXPECT_TRUE(PlausibleArm(s, backpack_.arms[0], b_, &why)) << why;
  s.q[1] = 2.54;
  EXPECT_FALSE(PlausibleArm(s, backpack_.arms[0], b_, &why));
  EXPECT_NE(why.find("joint 2"), std::string::npos) << why;
  s.q[1] = 1e300;  // finite but absurd (issue 9: commands up to 1e308 followed)
  EXPECT_FALSE(PlausibleArm(s, backpack_.arms[0], b_, &why));
  s = Home();
  s.q[0] = 1e6;  // J1 is continuous: multi-turn counts within ~16 turns only
  EXPECT_FALSE(PlausibleArm(s, backpack_.arms[0], b_, &why));
  s = Home();
  s.qd[3] = 1.3963 * 1.5 + 0.2;  // past 1.5 x the velocity limit + 0.1 rad/s
  EXPECT_FALSE(PlausibleArm(s, backpack_.arms[0], b_, &why));
  s = Home();
  s.tau[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(PlausibleArm(s, backpack_.arms[0], b_, &why));
  drivers::ArmCommand c;
  for (int j = 0; j < 7; ++j) c.q[j] = Home().q[j];
  EXPECT_TRUE(PlausibleCommand(c, backpack_.arms[0], b_, &why)) << why;
  c.q[2] = 1e308;
  EXPECT_FALSE(PlausibleCommand(c, backpack_.arms[0], b_, &why));
}

TEST_F(Plausible, MarkersPlatesAndBelt) {
  std::string why;
  model::MarkerFrame f(2);
  f.position << 0.1, 0.2, 0.9, 0.1, 1.0, 1.5;
  EXPECT_TRUE(PlausibleMarkers(f, b_, &why)) << why;
  f.position(2, 1) = 1e9;
  EXPECT_FALSE(PlausibleMarkers(f, b_, &why));
  f.occluded[1] = 1;  // an occluded marker's position means nothing
  EXPECT_TRUE(PlausibleMarkers(f, b_, &why)) << why;
  model::PlateReading r;
  r.force_n = model::Vec3(0, 0, -720);
  EXPECT_TRUE(PlausiblePlate(r, b_, &why)) << why;
  r.force_n.z() = -1e7;
  EXPECT_FALSE(PlausiblePlate(r, b_, &why));
  EXPECT_TRUE(PlausibleBelt(-0.465, b_, &why));
  EXPECT_FALSE(PlausibleBelt(1e6, b_, &why));  // issue 9: stored as study data
  EXPECT_FALSE(PlausibleBelt(std::nan(""), b_, &why));
}

slb_lcm::trial_event_t Start(Stamp* s, std::int64_t utime) {
  TrialStart t;
  t.task = model::Task::kFrontalBow;
  t.condition = model::Condition::kComp;
  t.participant = "P01";
  t.height_m = 1.74;
  t.mass_kg = 73.7;
  t.session = s->session;
  t.nonce = s->nonce;
  return ToMessage(utime, t, s);
}

TEST(TrialEventInbox, TakesOnlyTheRunningTrialsRunnerMessages) {
  TrialEventInbox in("test");
  Stamp runner{NewNonce(), NewNonce(), 0};
  const std::int64_t now = BusClockUs();
  in.OnEvent(Start(&runner, now));
  ASSERT_TRUE(in.pending_start);
  EXPECT_EQ(in.pending_start->nonce, runner.nonce);
  EXPECT_TRUE(in.running());
  in.pending_start.reset();

  Stamp other{NewNonce(), NewNonce(), 100};
  in.OnEvent(Start(&other, now));  // another session while a trial runs
  EXPECT_FALSE(in.pending_start);
  EXPECT_EQ(in.refused.wrong_session, 1);

  Stamp wrong_trial{runner.session, NewNonce(), 1000};
  in.OnEvent(MakeEvent(now, 0, kEventTrialEnd, "", Sender::kRunner, &wrong_trial));
  EXPECT_TRUE(in.running());
  EXPECT_EQ(in.refused.wrong_trial, 1);

  in.OnEvent(MakeEvent(now, 0, kEventTrialEnd, "", Sender::kLab, &runner));
  EXPECT_EQ(in.refused.wrong_sender, 1);
  in.OnEvent(MakeEvent(now + 5'000'000, 0, kEventTrialEnd, "", Sender::kRunner, &runner));
  EXPECT_EQ(in.refused.bad_time, 1);
  slb_lcm::trial_event_t alive = MakeEvent(now, 0, kEventRunnerAlive, "", Sender::kRunner, &runner);
  in.OnEvent(alive);
  in.OnEvent(alive);  // the same message again
  EXPECT_EQ(in.refused.replayed, 1);
  EXPECT_TRUE(in.running());

  // Commands: the running trial's only, in order.
  EXPECT_TRUE(in.AcceptRunnerCommand(runner.session, runner.nonce, ++runner.seq, now));
  EXPECT_FALSE(in.AcceptRunnerCommand(runner.session, runner.nonce, runner.seq, now));
  EXPECT_FALSE(in.AcceptRunnerCommand(0, 0, runner.seq + 10, now));
  EXPECT_FALSE(in.AcceptRunnerCommand(runner.session, runner.nonce + 1, runner.seq + 10, now));

  // Silence: no valid message for kRunnerSilenceUs.
  EXPECT_FALSE(in.RunnerSilent(in.last_runner_us + kRunnerSilenceUs - 1000));
  EXPECT_TRUE(in.RunnerSilent(in.last_runner_us + kRunnerSilenceUs + 1000));

  in.OnEvent(MakeEvent(now, 0, kEventTrialEnd, "timeout", Sender::kRunner, &runner));
  EXPECT_FALSE(in.running());
  EXPECT_FALSE(in.RunnerSilent(in.last_runner_us + 10 * kRunnerSilenceUs));
  in.OnEvent(Start(&other, now));  // idle: a new session may start
  EXPECT_TRUE(in.pending_start);
  EXPECT_EQ(in.session, other.session);
}

}  // namespace
}  // namespace slb::comm
