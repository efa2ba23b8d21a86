// The jog's profile (lib/gen3/gen3_jog.h) against its closed form and finite differences of
// itself: the duration from the speed or the acceleration bound, the peak speed and acceleration
// never above them, position continuous at both ends, velocity and acceleration the derivatives of
// the position; targets past the limits and the held joints refused.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "gen3/gen3_jog.h"
#include "gen3/kortex/angles.h"

namespace slb::gen3 {
namespace {

model::ArmModel Gen3() {
  return model::LoadArmModel(std::filesystem::path(SLB_TEST_DATA_DIR) / "robots/gen3.toml");
}

TEST(JogPlan, DurationPeaksAndDerivatives) {
  const model::ArmModel m = Gen3();
  const drivers::LimiterConfig limits;
  const double A = 0.9 * 1.56;  // J1-J4: 0.9 x data/robots/gen3.toml's acceleration_limit
  struct Case {
    double degrees, speed;
  };
  for (const Case c : {Case{5, 0.05}, Case{5, 0.5}, Case{-20.4, 0.5}, Case{25, 0.5}, Case{-30, 0.2}}) {
    const JogPlan p = PlanJog(m, limits, 4, 0.4, c.degrees, c.speed);
    ASSERT_EQ(p.error, "") << c.degrees;
    const double D = c.degrees * kortex::kDegToRad;
    const double T = std::max(M_PI * std::abs(D) / (2 * c.speed), M_PI * std::sqrt(std::abs(D) / (2 * A)));
    EXPECT_NEAR(p.duration_s, T, 1e-12);
    EXPECT_NEAR(p.to_rad, 0.4 + D, 1e-12);
    EXPECT_LE(p.peak_speed_radps, c.speed + 1e-12);
    EXPECT_LE(p.peak_accel_radps2, A + 1e-12);
    // The one bound that sets T is met with equality.
    EXPECT_TRUE(std::abs(p.peak_speed_radps - c.speed) < 1e-9 || std::abs(p.peak_accel_radps2 - A) < 1e-9);
    // Samples: finite differences of q give qd, of qd give qdd; the extremes match the peaks.
    const double h = 1e-6;
    double v_max = 0, a_max = 0;
    for (int k = 1; k < 1000; ++k) {
      const double t = T * k / 1000.0;
      const model::JointTarget x = p.At(t), xp = p.At(t + h), xm = p.At(t - h);
      ASSERT_NEAR((xp.q - xm.q) / (2 * h), x.qd, 1e-6) << t;
      ASSERT_NEAR((xp.qd - xm.qd) / (2 * h), x.qdd, 1e-5) << t;
      v_max = std::max(v_max, std::abs(x.qd));
      a_max = std::max(a_max, std::abs(x.qdd));
    }
    EXPECT_NEAR(v_max, p.peak_speed_radps, 1e-5);
    EXPECT_NEAR(a_max, p.peak_accel_radps2, 2e-2 * p.peak_accel_radps2);
    EXPECT_EQ(p.At(0).q, 0.4);
    EXPECT_EQ(p.At(0).qd, 0.0);
    EXPECT_NEAR(p.At(T - 1e-9).q, p.to_rad, 1e-12);
    EXPECT_EQ(p.At(T + 1.0).q, p.to_rad);
    EXPECT_EQ(p.At(T + 1.0).qd, 0.0);
  }
  // 0.5 rad/s is reached from |D| = 2 V^2 / A = 0.356 rad (20.4 deg) on.
  EXPECT_NEAR(PlanJog(m, limits, 1, 0.0, 2 * 0.25 / A * kortex::kRadToDeg, 0.5).peak_speed_radps, 0.5, 1e-12);
  EXPECT_LT(PlanJog(m, limits, 1, 0.0, 10.0, 0.5).peak_speed_radps, 0.4);
}

TEST(JogPlan, RefusesWhatItMayNotDo) {
  const model::ArmModel m = Gen3();
  const drivers::LimiterConfig limits;
  // J2's limit 2.24 rad less the 0.035 margin: 2.205.
  EXPECT_EQ(PlanJog(m, limits, 2, 2.0, 11.0, 0.1).error, "");  // 2.192
  EXPECT_NE(PlanJog(m, limits, 2, 2.0, 12.0, 0.1).error.find("outside its limits"),
            std::string::npos);  // 2.209
  EXPECT_NE(PlanJog(m, limits, 4, -2.5, -3.0, 0.1).error.find("J4 would go"), std::string::npos);
  EXPECT_EQ(PlanJog(m, limits, 1, 3.0, 30.0, 0.1).error, "") << "J1 is continuous";
  EXPECT_NE(PlanJog(m, limits, 5, 0.0, 5.0, 0.1).error.find("J1-J4"), std::string::npos);
  EXPECT_NE(PlanJog(m, limits, 4, 0.0, 31.0, 0.1).error.find("--degrees"), std::string::npos);
  EXPECT_NE(PlanJog(m, limits, 4, 0.0, 0.0, 0.1).error.find("--degrees"), std::string::npos);
  EXPECT_NE(PlanJog(m, limits, 4, 0.0, 5.0, 0.6).error.find("--speed"), std::string::npos);
}

}  // namespace
}  // namespace slb::gen3
