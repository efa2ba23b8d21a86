// Tests of analysis/stats/shapiro_wilk: FACTS.md section 4 (R's shapiro.test), W recomputed
// directly from the coefficients, the exact n = 3 law, invariances and the null distribution of p.
#include "analysis/stats/shapiro_wilk.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "common/error.h"
#include "tests/analysis_stats/reference_data.h"

namespace slb::analysis {
namespace {

struct Case {
  std::vector<double> x;
  double w, p, w_tol, p_tol;
};

TEST(ShapiroWilkTest, MatchesR) {
  const std::vector<Case> cases = {
      {{148, 154, 158, 160, 161, 162, 166, 170, 182, 195, 236}, 0.78881, 0.006704, 5e-6, 5e-7},
      {{2.1, 3.4, 1.9, 5.6, 4.4, 3.8, 2.9, 4.1, 3.3, 5.0}, 0.977267398452778, 0.948884728453626, 1e-12, 1e-10},
      {{1, 2, 4}, 0.964285714285714, 0.636886845028963, 1e-13, 1e-12},
      {{1, 2, 3, 4, 10}, 0.835788316420997, 0.153612583765517, 1e-12, 1e-10},
      {testing::kC1, 0.9533192484, 0.7078313155, 1e-10, 1e-9},
  };
  for (const Case& c : cases) {
    const ShapiroWilkResult r = ShapiroWilk(c.x);
    EXPECT_EQ(r.n, static_cast<int>(c.x.size()));
    EXPECT_NEAR(r.w, c.w, c.w_tol) << c.x.size();
    EXPECT_NEAR(r.p, c.p, c.p_tol) << c.x.size();
  }
}

TEST(ShapiroWilkTest, CoefficientsAreNormalisedAndAntisymmetric) {
  for (int n : {3, 4, 5, 6, 7, 11, 12, 50, 999, 5000}) {
    const std::vector<double> a = ShapiroWilkCoefficients(n);
    ASSERT_EQ(static_cast<int>(a.size()), n);
    double ss = 0.0;
    for (int i = 0; i < n; ++i) {
      ss += a[i] * a[i];
      EXPECT_NEAR(a[i], -a[n - 1 - i], 1e-15) << n;
      if (i + 1 < n) {
        EXPECT_LE(a[i], a[i + 1]) << n;
      }
    }
    EXPECT_NEAR(ss, 1.0, 1e-12) << n;
    EXPECT_GT(a[n - 1], 0.0);
  }
}

TEST(ShapiroWilkTest, WEqualsTheDefinitionFromCoefficients) {
  // W = (sum a_i x_(i))^2 / sum (x_i - mean)^2, computed the textbook way.
  std::mt19937_64 rng(11);
  std::gamma_distribution<double> skewed(2.0, 1.5);
  for (int n : {3, 4, 5, 6, 10, 11, 12, 25, 100, 1000}) {
    std::vector<double> x(n);
    for (double& v : x) v = skewed(rng);
    std::vector<double> s = x;
    std::sort(s.begin(), s.end());
    const std::vector<double> a = ShapiroWilkCoefficients(n);
    double num = 0.0, mean = 0.0, ss = 0.0;
    for (int i = 0; i < n; ++i) {
      num += a[i] * s[i];
      mean += s[i] / n;
    }
    for (double v : s) ss += (v - mean) * (v - mean);
    EXPECT_NEAR(ShapiroWilk(x).w, num * num / ss, 1e-12) << n;
  }
}

TEST(ShapiroWilkTest, ExactLawForThreeValues) {
  // n = 3: a = (-1/sqrt2, 0, 1/sqrt2), W = (x3 - x1)^2 / (2 SS), p = (6/pi)(asin(sqrt W) - pi/3).
  for (const std::vector<double>& x : {std::vector<double>{0, 1, 5}, std::vector<double>{-2, 3, 3.5}}) {
    const double mean = (x[0] + x[1] + x[2]) / 3.0;
    double ss = 0.0;
    for (double v : x) ss += (v - mean) * (v - mean);
    const double w = (x[2] - x[0]) * (x[2] - x[0]) / (2.0 * ss);
    const ShapiroWilkResult r = ShapiroWilk(x);
    EXPECT_NEAR(r.w, w, 1e-14);
    EXPECT_NEAR(r.p, std::max(0.0, 6.0 / std::numbers::pi * (std::asin(std::sqrt(w)) - std::numbers::pi / 3.0)), 1e-13);
  }
  // Equally spaced values: W = 1, p = 1.
  EXPECT_NEAR(ShapiroWilk({1, 2, 3}).w, 1.0, 1e-15);
  EXPECT_NEAR(ShapiroWilk({1, 2, 3}).p, 1.0, 1e-13);
}

TEST(ShapiroWilkTest, InvariantToOrderLocationAndScale) {
  std::vector<double> x = {2.1, 3.4, 1.9, 5.6, 4.4, 3.8, 2.9, 4.1, 3.3, 5.0, 7.7, 0.2, 3.3};
  const ShapiroWilkResult r0 = ShapiroWilk(x);
  std::vector<double> y(x.size());
  for (size_t i = 0; i < x.size(); ++i) y[i] = 1000.0 - 3.5 * x[x.size() - 1 - i];
  const ShapiroWilkResult r1 = ShapiroWilk(y);
  EXPECT_NEAR(r0.w, r1.w, 1e-12);
  EXPECT_NEAR(r0.p, r1.p, 1e-10);
}

TEST(ShapiroWilkTest, PIsUniformUnderNormality) {
  // Under H0 about 5% of p-values fall below 0.05 (for n <= 11 and n >= 12 branches).
  std::mt19937_64 rng(2024);
  std::normal_distribution<double> normal(10.0, 2.0);
  for (int n : {8, 30}) {
    int below = 0;
    const int reps = 4000;
    for (int k = 0; k < reps; ++k) {
      std::vector<double> x(n);
      for (double& v : x) v = normal(rng);
      if (ShapiroWilk(x).p < 0.05) ++below;
    }
    EXPECT_NEAR(static_cast<double>(below) / reps, 0.05, 0.012) << n;  // ~3.5 binomial SDs
  }
}

TEST(ShapiroWilkTest, DetectsNonNormality) {
  std::vector<double> x(200);
  std::mt19937_64 rng(5);
  std::exponential_distribution<double> e(1.0);
  for (double& v : x) v = e(rng);
  EXPECT_LT(ShapiroWilk(x).p, 1e-6);
}

TEST(ShapiroWilkTest, RejectsBadInput) {
  EXPECT_THROW(ShapiroWilk({1.0, 2.0}), Error);
  EXPECT_THROW(ShapiroWilk(std::vector<double>(5001, 1.0)), Error);
  EXPECT_THROW(ShapiroWilk({3.0, 3.0, 3.0, 3.0}), Error);
  EXPECT_THROW(ShapiroWilk({1.0, std::nan(""), 3.0}), Error);
  EXPECT_NO_THROW(ShapiroWilk(std::vector<double>{1, 2, 3, 5, 8, 13}));
}

}  // namespace
}  // namespace slb::analysis
