// The arms are safe whatever the controller sends: limits at the driver, stale commands hold.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "drivers/sim_gen3_driver.h"

namespace slb::drivers {
namespace {

model::ArmModel Gen3() { return model::LoadArmModel(std::filesystem::path(SLB_TEST_DATA_DIR) / "robots/gen3.toml"); }

TEST(CommandLimiter, ClampsIntoLimitsAndHoldsOnStaleOrInvalid) {
  const model::ArmModel arm = Gen3();
  CommandLimiter lim(arm, LimiterConfig{0.035, 0.02});
  ArmState s;
  ArmCommand c;
  c.utime_us = 1000;
  c.q[1] = 5.0;
  c.qd[0] = 10.0;
  c.qdd[2] = -20.0;
  std::uint32_t flags = 0;
  ArmCommand out = lim.Apply(1000, c, s, &flags);
  EXPECT_EQ(flags, kLimiterClamped);
  EXPECT_DOUBLE_EQ(out.q[1], 2.41 - 0.035);
  EXPECT_DOUBLE_EQ(out.qd[0], 1.3963);
  EXPECT_DOUBLE_EQ(out.qdd[2], -1.56);

  out = lim.Apply(1000 + 21000, c, s, &flags);
  EXPECT_EQ(flags, kLimiterHold);
  s.qd[0] = 1.0;
  s.q[0] = 0.5;
  out = lim.Apply(1000 + 21000, c, s, &flags);
  EXPECT_NEAR(out.q[0], 0.5 + 1.0 / (2 * 1.56), 1e-12) << "brakes to rest at the acceleration limit";
  EXPECT_EQ(out.qd[0], 0.0);

  c.utime_us = 30000;
  c.q[3] = std::numeric_limits<double>::quiet_NaN();
  out = lim.Apply(30000, c, s, &flags);
  EXPECT_EQ(flags, kLimiterHold | kLimiterInvalid);
  EXPECT_TRUE(out.q.allFinite());
  EXPECT_EQ(lim.hold_count(), 3u);
}

TEST(SimGen3Driver, LifecycleAndFuzzedCommandsStayInsideLimits) {
  const model::ArmModel model = Gen3();
  sim::ArmSimConfig cfg;
  sim::Gen3Arm arm(model, cfg, 1e-3);
  arm.Reset(model::FullJoints::Zero());
  SimGen3Driver driver(&arm, model, LimiterConfig{});
  ArmCommand c;
  EXPECT_EQ(driver.Write(0, c), ReturnType::kError) << "not configured";
  ASSERT_EQ(driver.Configure(), ReturnType::kOk);
  EXPECT_EQ(driver.Write(0, c), ReturnType::kError) << "not active";
  ASSERT_EQ(driver.Activate(), ReturnType::kOk);

  std::mt19937 rng(11);
  std::uniform_real_distribution<double> wild(-20.0, 20.0);
  ArmState s;
  model::FullJoints prev_qd = model::FullJoints::Zero();
  for (int i = 1; i <= 20000; ++i) {
    const std::int64_t now = i * 1000;
    ASSERT_EQ(driver.Read(now, &s), ReturnType::kOk);
    if (i % 500 != 0) {  // every 500th command goes stale
      for (int j = 0; j < 7; ++j) {
        c.q[j] = wild(rng);
        c.qd[j] = wild(rng);
        c.qdd[j] = wild(rng);
      }
      c.utime_us = now;
    }
    driver.Write(now, c);
    arm.Step(model::Pose::Identity());
    for (int j = 0; j < 7; ++j) {
      const model::JointLimits& l = model.limits[j];
      ASSERT_LE(std::abs(arm.true_qd()[j]), l.velocity_radps + 1e-12);
      ASSERT_LE(std::abs(arm.true_qd()[j] - prev_qd[j]), l.acceleration_radps2 * 1e-3 + 1e-12);
      if (!l.continuous()) {
        ASSERT_GE(arm.true_q()[j], l.lower_rad);
        ASSERT_LE(arm.true_q()[j], l.upper_rad);
      }
    }
    prev_qd = arm.true_qd();
  }
  EXPECT_GT(driver.limiter().clamped_count(), 1000u);
  // Stop sending: the arm comes to rest.
  for (int i = 0; i < 3000; ++i) {
    driver.Write(30'000'000 + i * 1000, c);  // c is stale now
    arm.Step(model::Pose::Identity());
  }
  EXPECT_LT(arm.true_qd().cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(driver.Deactivate(), ReturnType::kOk);
}

}  // namespace
}  // namespace slb::drivers
