// Tests of analysis/stats/effect_size: the FACTS.md section 4 table (three pairs, three variants)
// and the scale/sign behaviour of d.
#include "analysis/stats/effect_size.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/error.h"
#include "tests/analysis_stats/reference_data.h"

namespace slb::analysis {
namespace {

TEST(EffectSizeTest, FactsTable) {
  struct Row {
    const std::vector<double>* x;
    const std::vector<double>* y;
    double d_z, d_av, g;
  };
  const std::vector<Row> rows = {
      {&testing::kC1, &testing::kC2, -1.056400633, -0.979828280, -0.938427085},
      {&testing::kC1, &testing::kC3, -2.650804094, -2.223424989, -2.129477454},
      {&testing::kC2, &testing::kC3, -1.206390950, -1.174588527, -1.124958026},
  };
  for (const Row& row : rows) {
    const CohenDResult r = CohenDPaired(*row.x, *row.y);
    EXPECT_EQ(r.n, 10);
    EXPECT_NEAR(r.d_z, row.d_z, 1e-9);
    EXPECT_NEAR(r.d_av, row.d_av, 1e-9);
    EXPECT_NEAR(r.hedges_g, row.g, 1e-9);
  }
}

TEST(EffectSizeTest, SignFlipsAndScaleCancels) {
  const CohenDResult a = CohenDPaired(testing::kC1, testing::kC3);
  std::vector<double> x = testing::kC3, y = testing::kC1;
  for (double& v : x) v = 2.5 * v - 7.0;
  for (double& v : y) v = 2.5 * v - 7.0;
  const CohenDResult b = CohenDPaired(x, y);
  EXPECT_NEAR(b.d_z, -a.d_z, 1e-12);
  EXPECT_NEAR(b.d_av, -a.d_av, 1e-12);
  EXPECT_NEAR(b.hedges_g, -a.hedges_g, 1e-12);
  // Hedges' factor for n = 10 pairs: 1 - 3/(4*20 - 9) = 68/71.
  EXPECT_NEAR(a.hedges_g / a.d_av, 68.0 / 71.0, 1e-15);
}

TEST(EffectSizeTest, RejectsBadInput) {
  EXPECT_THROW(CohenDPaired({1, 2}, {1}), Error);
  EXPECT_THROW(CohenDPaired({1}, {2}), Error);
  EXPECT_THROW(CohenDPaired({1, 2, 3}, {0, 1, 2}), Error);  // constant difference: SD(d) = 0
  EXPECT_THROW(CohenDPaired({1, std::nan(""), 3}, {0, 1, 2}), Error);
}

}  // namespace
}  // namespace slb::analysis
