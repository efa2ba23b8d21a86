// Tests of analysis/stats/holm: hand-computed step-down values, capping at 1, monotonicity, and
// agreement with the definition (reject while p_(i) <= alpha/(m - i + 1)).
#include "analysis/stats/holm.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "common/error.h"

namespace slb::analysis {
namespace {

TEST(HolmTest, HandExample) {
  // Sorted 0.005 x4 = 0.02, 0.01 x3 = 0.03, 0.03 x2 = 0.06, 0.04 x1 = 0.04 -> max so far 0.06.
  const std::vector<double> adj = HolmAdjust({0.01, 0.04, 0.03, 0.005});
  ASSERT_EQ(adj.size(), 4u);
  EXPECT_NEAR(adj[0], 0.03, 1e-15);
  EXPECT_NEAR(adj[1], 0.06, 1e-15);
  EXPECT_NEAR(adj[2], 0.06, 1e-15);
  EXPECT_NEAR(adj[3], 0.02, 1e-15);
  EXPECT_EQ(HolmAdjust({0.5, 0.6}), (std::vector<double>{1.0, 1.0}));
  EXPECT_EQ(HolmAdjust({0.2}), (std::vector<double>{0.2}));
}

TEST(HolmTest, AgreesWithStepDownDecisions) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 0.08);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> p(1 + trial % 7);
    for (double& v : p) v = u(rng);
    const std::vector<double> adj = HolmAdjust(p);
    for (const double alpha : {0.01, 0.05}) {
      // Definition: sort, reject H_(i) while p_(i) <= alpha/(m - i + 1), stop at the first failure.
      std::vector<size_t> order(p.size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return p[a] < p[b]; });
      std::vector<bool> reject(p.size(), false);
      for (size_t i = 0; i < order.size(); ++i) {
        if (p[order[i]] > alpha / static_cast<double>(p.size() - i)) break;
        reject[order[i]] = true;
      }
      for (size_t i = 0; i < p.size(); ++i) EXPECT_EQ(adj[i] <= alpha, reject[i]) << trial;
    }
    for (size_t i = 0; i < p.size(); ++i) EXPECT_GE(adj[i], p[i]);
  }
}

TEST(HolmTest, RejectsBadInput) {
  EXPECT_THROW(HolmAdjust({}), Error);
  EXPECT_THROW(HolmAdjust({0.1, 1.5}), Error);
  EXPECT_THROW(HolmAdjust({-0.1}), Error);
}

}  // namespace
}  // namespace slb::analysis
