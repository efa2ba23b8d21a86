// The arms are safe whatever the controller sends: limits at the driver, stale commands hold.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "drivers/command_limiter.h"
#include "model/braking.h"
#include "mpc/mpc_config.h"

namespace slb::drivers {
namespace {

model::ArmModel Gen3() { return model::LoadArmModel(std::filesystem::path(SLB_TEST_DATA_DIR) / "robots/gen3.toml"); }

TEST(CommandLimiter, ClampsIntoLimitsAndHoldsOnStaleOrInvalid) {
  const model::ArmModel arm = Gen3();
  CommandLimiter lim(arm, LimiterConfig{0.035, 0.02});
  ArmState s;
  s.q[1] = 2.24 - 0.036;  // J2 just inside its margin (limit 2.24 rad: ros2_kortex gen3_macro.xacro 7e0ac342)
  ArmCommand c;
  c.utime_us = 1000;
  c.q[1] = 5.0;
  c.qd[0] = 10.0;
  c.qdd[2] = -20.0;
  std::uint32_t flags = 0;
  ArmCommand out = lim.Apply(1000, c, s, &flags);
  EXPECT_EQ(flags, kLimiterClamped | kLimiterStepCapped);
  EXPECT_DOUBLE_EQ(out.q[1], 2.24 - 0.035) << "the position limit minus the margin wins over the step";
  EXPECT_DOUBLE_EQ(out.qd[0], 1.3963);
  EXPECT_DOUBLE_EQ(out.qdd[2], -1.56);

  s.qd[0] = 1.0;
  s.q[0] = 0.5;
  s.q[1] = 0.0;
  out = lim.Apply(1000 + 21000, c, s, &flags);
  EXPECT_EQ(flags, kLimiterHold);
  EXPECT_DOUBLE_EQ(out.q[0], 0.5) << "the braking ramp starts at the measured state";
  EXPECT_DOUBLE_EQ(out.qd[0], 1.0);
  EXPECT_DOUBLE_EQ(out.qdd[0], -1.56) << "decelerates at the acceleration limit";
  EXPECT_NEAR(lim.hold_stop(0), 0.5 + 1.0 / (2 * 1.56), 1e-12) << "comes to rest v^2/2a further";
  // The ramp is fixed when the hold begins: a measured state that moved on does not move it.
  s.q[0] = 0.9;
  s.qd[0] = 0.9;
  out = lim.Apply(1000 + 21000 + 200000, c, s, &flags);
  EXPECT_NEAR(out.q[0], 0.5 + 1.0 * 0.2 - 0.5 * 1.56 * 0.04, 1e-12);
  EXPECT_NEAR(out.qd[0], 1.0 - 1.56 * 0.2, 1e-12);
  out = lim.Apply(1000 + 21000 + 2000000, c, s, &flags);
  EXPECT_NEAR(out.q[0], 0.5 + 1.0 / (2 * 1.56), 1e-12) << "at rest at the stop point";
  EXPECT_EQ(out.qd[0], 0.0);
  EXPECT_EQ(out.qdd[0], 0.0);

  c.utime_us = 30000;
  c.q[3] = std::numeric_limits<double>::quiet_NaN();
  out = lim.Apply(30000, c, s, &flags);
  EXPECT_EQ(flags, kLimiterHold | kLimiterInvalid);
  EXPECT_TRUE(out.q.allFinite());
  EXPECT_EQ(lim.hold_count(), 4u);
}

// The step cap: no output moves a joint further than v_max (1 + step_margin) cycle_s from the
// previous output, whatever is asked, the first step counted from the measured position; a stream
// asking for a jump gets a ramp at exactly the cap, and a return from a hold is capped too.
TEST(CommandLimiter, StepCapClipsEveryStepAboveTheCap) {
  const model::ArmModel arm = Gen3();
  LimiterConfig config;
  CommandLimiter lim(arm, config);
  // From data/robots/gen3.toml: J1 1.3963 rad/s, J6 1.2218 rad/s; 1 ms; 10 %.
  const double cap1 = 1.3963 * 1.1 * 1e-3, cap6 = 1.2218 * 1.1 * 1e-3;
  EXPECT_DOUBLE_EQ(lim.max_step(0), cap1);
  EXPECT_DOUBLE_EQ(lim.max_step(5), cap6);
  ArmState s;
  s.q[0] = 0.3;
  s.q[5] = -0.2;
  ArmCommand c;
  std::uint32_t flags = 0;
  // A step under the cap passes untouched.
  c.utime_us = 1000;
  c.q = s.q;
  c.q[0] = 0.3 + 0.9 * cap1;
  ArmCommand out = lim.Apply(1000, c, s, &flags);
  EXPECT_EQ(flags, kLimiterOk);
  EXPECT_DOUBLE_EQ(out.q[0], 0.3 + 0.9 * cap1);
  // A jump of 1 rad on J1 and -0.5 rad on J6, asked for 50 cycles: a ramp at the cap.
  c.q[0] = 1.3;
  c.q[5] = -0.7;
  for (int k = 1; k <= 50; ++k) {
    c.utime_us = 1000 + 1000 * k;
    out = lim.Apply(c.utime_us, c, s, &flags);
    ASSERT_EQ(flags, kLimiterClamped | kLimiterStepCapped) << k;
    ASSERT_NEAR(out.q[0], 0.3 + 0.9 * cap1 + k * cap1, 1e-12) << k;
    ASSERT_NEAR(out.q[5], -0.2 - k * cap6, 1e-12) << k;
  }
  EXPECT_EQ(lim.step_capped_count(), 50u);
  // Stale: the hold starts from the measured state (J1 at 0.3), as the ramp's contract says...
  out = lim.Apply(1000 + 1000 * 80, c, s, &flags);
  EXPECT_EQ(flags, kLimiterHold);
  EXPECT_DOUBLE_EQ(out.q[0], 0.3);
  // ...and the return to the controller's command (still far) steps from the hold's output.
  c.utime_us = 1000 + 1000 * 81;
  out = lim.Apply(c.utime_us, c, s, &flags);
  EXPECT_NEAR(out.q[0], 0.3 + cap1, 1e-12);
  // After Reset (an activation) the first step counts from the measured position.
  lim.Reset();
  s.q[0] = -0.4;
  c.utime_us += 1000;
  out = lim.Apply(c.utime_us, c, s, &flags);
  EXPECT_NEAR(out.q[0], -0.4 + cap1, 1e-12);
  // Whatever is asked: a fuzzed stream never steps further than the cap.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> wild(-10.0, 10.0);
  ArmCommand prev = out;
  for (int k = 0; k < 5000; ++k) {
    for (int j = 0; j < 7; ++j) c.q[j] = wild(rng);
    c.utime_us += 1000;
    out = lim.Apply(c.utime_us, c, s, &flags);
    for (int j = 0; j < 7; ++j) ASSERT_LE(std::abs(out.q[j] - prev.q[j]), lim.max_step(j) + 1e-12) << k << " J" << j + 1;
    prev = out;
  }
}

// Bridging a gap in the feedback: the previous output at rest, or the hold's ramp continued.
TEST(CommandLimiter, BridgeRepeatsTheLastCommandAtRest) {
  const model::ArmModel arm = Gen3();
  CommandLimiter lim(arm, LimiterConfig{});
  ArmState s;
  s.q[3] = 1.0;
  ArmCommand c;
  c.utime_us = 1000;
  c.q = s.q;
  c.q[3] = 1.001;
  c.qd[3] = 0.5;
  std::uint32_t flags = 0;
  lim.Apply(1000, c, s, &flags);
  ArmCommand b = lim.Bridge(2000, s);
  EXPECT_DOUBLE_EQ(b.q[3], 1.001);
  EXPECT_EQ(b.qd[3], 0.0);
  EXPECT_EQ(b.qdd[3], 0.0);
  EXPECT_EQ(b.utime_us, 2000);
  // During a braking hold the bridge follows the hold's ramp.
  s.qd[3] = 0.5;
  const ArmCommand h = lim.Apply(1000 + 30000, c, s, &flags);  // stale: the hold
  ASSERT_EQ(flags, kLimiterHold);
  b = lim.Bridge(1000 + 30000 + 100000, s);
  EXPECT_NEAR(b.q[3], h.q[3] + 0.5 * 0.1 - 0.5 * 1.56 * 0.01, 1e-12);
  EXPECT_NEAR(b.qd[3], 0.5 - 1.56 * 0.1, 1e-12);
}

// Closed form of the ramp (model/braking.h) against its own definition: stop point, stop time,
// continuity at the stop, and the mean acceleration of a joint slower than one step's braking.
TEST(BrakeRamp, ClosedForm) {
  const model::BrakeRamp r(0.3, -0.8, 2.0);
  EXPECT_DOUBLE_EQ(r.stop_time_s(), 0.4);
  EXPECT_DOUBLE_EQ(r.stop_rad(), 0.3 - 0.16);
  const model::JointTarget mid = r.At(0.1);
  EXPECT_DOUBLE_EQ(mid.q, 0.3 - 0.08 + 0.01);
  EXPECT_DOUBLE_EQ(mid.qd, -0.6);
  EXPECT_DOUBLE_EQ(mid.qdd, 2.0);
  EXPECT_NEAR(r.At(0.4 - 1e-12).q, r.stop_rad(), 1e-12);
  EXPECT_EQ(r.At(0.5).qd, 0.0);
  EXPECT_DOUBLE_EQ(model::BrakeRamp(0, 0.001, 2.0).MeanAcceleration(1e-3), -1.0);
  EXPECT_DOUBLE_EQ(model::BrakeRamp(0, 1.0, 2.0).MeanAcceleration(1e-3), -2.0);
}

// The MPC's limits (data/mpc.toml) and the arm's (data/robots/gen3.toml) are two files: every
// posture, velocity and acceleration the MPC may plan is one the driver lets through unchanged
// (positions inside the limits less the limiter's margin), so a plan is never clamped behind the
// controller's back.
TEST(CommandLimiter, TheMpcPlansInsideWhatTheDriverLetsThrough) {
  const model::ArmModel arm = Gen3();
  const mpc::MpcConfig mpc = mpc::LoadMpcConfig(std::filesystem::path(SLB_TEST_DATA_DIR) / "mpc.toml");
  const LimiterConfig limiter;
  for (int j = 0; j < model::kActiveJoints; ++j) {
    const model::JointLimits& l = arm.limits[static_cast<std::size_t>(j)];
    if (!l.continuous()) {
      EXPECT_GE(mpc.q_min_rad(j), l.lower_rad + limiter.margin_rad - 1e-12) << "J" << j + 1;
      EXPECT_LE(mpc.q_max_rad(j), l.upper_rad - limiter.margin_rad + 1e-12) << "J" << j + 1;
    }
    EXPECT_LE(mpc.qd_max_rad_s(j), l.velocity_radps) << "J" << j + 1;
    EXPECT_LE(mpc.u_max_rad_s2(j), l.acceleration_radps2) << "J" << j + 1;
  }
}

}  // namespace
}  // namespace slb::drivers
