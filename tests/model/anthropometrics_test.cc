// Winter's table as data: fractions, composites, a participant's segments.
#include "model/anthropometrics.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "test_paths.h"

namespace slb::model {
namespace {

TEST(Anthropometrics, WinterFractionsSumToOne) {
  const AnthropometricTable t = LoadAnthropometricTable(test::Data("anthropometrics/winter.toml"));
  EXPECT_NEAR(t.TotalMassFraction(), 1.0, 1e-12);
  // Independent sum of the published fractions (FACTS §2).
  EXPECT_NEAR(0.081 + 0.497 + 2 * (0.028 + 0.016 + 0.006) + 2 * (0.100 + 0.0465 + 0.0145), 1.0, 1e-12);
  EXPECT_NEAR(t.Composite("total_leg").mass_fraction, 0.161, 1e-12);
  EXPECT_NEAR(t.Composite("hat").mass_fraction, 0.678, 1e-12);
  EXPECT_NEAR(t.Composite("hat").mass_fraction + 2 * t.Composite("total_leg").mass_fraction, 1.0, 1e-12);
  EXPECT_NEAR(t.LengthFraction("hip_height"), 0.530, 0);
}

TEST(Anthropometrics, ParticipantSegments) {
  const AnthropometricTable t = LoadAnthropometricTable(test::Data("anthropometrics/winter.toml"));
  const HumanSegments h = ComputeHumanSegments(t, 1.74, 73.7);
  EXPECT_NEAR(h.trunk_mass_kg, 0.497 * 73.7, 1e-12);
  EXPECT_NEAR(h.leg_mass_kg, 0.161 * 73.7, 1e-12);
  EXPECT_NEAR(h.hat_mass_kg, 0.678 * 73.7, 1e-12);
  EXPECT_NEAR(h.leg_length_m, 0.530 * 1.74, 1e-12);
  EXPECT_NEAR(h.trunk_length_m, (0.818 - 0.530) * 1.74, 1e-12);
  EXPECT_NEAR(h.hip_width_m, 0.191 * 1.74, 1e-12);
  EXPECT_NEAR(h.leg_com_fraction, 0.447, 0);
  EXPECT_NEAR(h.trunk_com_fraction, 0.50, 0);
}

TEST(Anthropometrics, RejectsImplausibleParticipants) {
  const AnthropometricTable t = LoadAnthropometricTable(test::Data("anthropometrics/winter.toml"));
  EXPECT_THROW(ComputeHumanSegments(t, 0.3, 70), Error);
  EXPECT_THROW(ComputeHumanSegments(t, 1.7, -5), Error);
  EXPECT_THROW(ComputeHumanSegments(t, 1.7, 400), Error);
}

}  // namespace
}  // namespace slb::model
