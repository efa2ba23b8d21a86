#include "common/units.h"

#include <gtest/gtest.h>

namespace slb {
namespace {

TEST(Units, FactorsToSi) {
  EXPECT_DOUBLE_EQ(*ToSiFactor(Dimension::kLength, "mm"), 1e-3);
  EXPECT_DOUBLE_EQ(*ToSiFactor(Dimension::kLength, "cm"), 1e-2);
  EXPECT_DOUBLE_EQ(*ToSiFactor(Dimension::kMass, "g"), 1e-3);
  EXPECT_DOUBLE_EQ(*ToSiFactor(Dimension::kAngle, "deg"), 3.14159265358979323846 / 180);
  EXPECT_DOUBLE_EQ(*ToSiFactor(Dimension::kTime, "ms"), 1e-3);
  EXPECT_FALSE(ToSiFactor(Dimension::kLength, "kg").has_value());
  EXPECT_FALSE(ToSiFactor(Dimension::kMass, "").has_value());
  EXPECT_NE(AcceptedUnits(Dimension::kLength).find("mm"), std::string::npos);
}

}  // namespace
}  // namespace slb
