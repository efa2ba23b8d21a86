// Tests of analysis/stats/wilcoxon: the exact null distribution against brute-force enumeration
// of all 2^n sign vectors, FACTS.md section 4 (exact p table for n = 10, reference data, the ties
// example in both conventions), the normal approximation against a hand-written formula, SciPy's
// exact path with ties, and the rounding rule for differences.
#include "analysis/stats/wilcoxon.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/error.h"
#include "tests/analysis_stats/reference_data.h"

namespace slb::analysis {
namespace {

// Brute force: P(W+ <= w) and P(W+ >= w) for scores s (any real ranks) by enumerating all signs.
void BruteTails(const std::vector<double>& s, double w, double* le, double* ge) {
  const int n = static_cast<int>(s.size());
  long c_le = 0, c_ge = 0;
  for (long mask = 0; mask < (1L << n); ++mask) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i)
      if (mask & (1L << i)) sum += s[i];
    if (sum <= w + 1e-9) ++c_le;
    if (sum >= w - 1e-9) ++c_ge;
  }
  *le = static_cast<double>(c_le) / static_cast<double>(1L << n);
  *ge = static_cast<double>(c_ge) / static_cast<double>(1L << n);
}

// Pairs (a, b) with differences d = +-rank for rank 1..n; `positive` lists the ranks with d > 0.
void SignedRankPairs(int n, const std::vector<int>& positive, std::vector<double>* a, std::vector<double>* b) {
  a->assign(n, 0.0);
  b->assign(n, 0.0);
  for (int r = 1; r <= n; ++r) {
    const bool pos = std::find(positive.begin(), positive.end(), r) != positive.end();
    (*a)[r - 1] = 100.0 + (pos ? r : -r);
    (*b)[r - 1] = 100.0;
  }
}

TEST(WilcoxonTest, CountsMatchEnumeration) {
  for (int n = 0; n <= 14; ++n) {
    const std::vector<std::uint64_t> counts = SignedRankCounts(n);
    std::vector<std::uint64_t> brute(n * (n + 1) / 2 + 1, 0);
    for (long mask = 0; mask < (1L << n); ++mask) {
      int sum = 0;
      for (int i = 0; i < n; ++i)
        if (mask & (1L << i)) sum += i + 1;
      ++brute[sum];
    }
    EXPECT_EQ(counts, brute) << n;
  }
  // Total is 2^n even at the largest n supported.
  std::uint64_t total = 0;
  for (std::uint64_t c : SignedRankCounts(50)) total += c;
  EXPECT_EQ(total, std::uint64_t{1} << 50);
}

TEST(WilcoxonTest, ExactTableForTenPairs) {
  // FACTS: T -> two-sided p for n = 10.
  const std::vector<std::pair<std::vector<int>, double>> table = {
      {{}, 0.001953125}, {{3}, 0.009765625}, {{5}, 0.01953125}, {{8}, 0.048828125}, {{9}, 0.064453125}};
  for (const auto& [positive, p] : table) {
    std::vector<double> a, b;
    SignedRankPairs(10, positive, &a, &b);
    for (const WilcoxonConvention c : {WilcoxonConvention::kR, WilcoxonConvention::kScipy}) {
      const WilcoxonResult r = WilcoxonSignedRank(a, b, {c});
      EXPECT_EQ(r.method, "exact");
      EXPECT_DOUBLE_EQ(r.p, p);
      EXPECT_EQ(r.t, positive.empty() ? 0.0 : positive[0]);
      // Mirror image: W+ and W- swap, p unchanged.
      const WilcoxonResult m = WilcoxonSignedRank(b, a, {c});
      EXPECT_DOUBLE_EQ(m.p, p);
      EXPECT_EQ(m.v, 55.0 - r.v);
    }
  }
}

TEST(WilcoxonTest, ExactMatchesBruteForceForRandomData) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> nd(0.3, 1.0);
  for (int n = 1; n <= 16; ++n) {
    std::vector<double> a(n), b(n, 0.0);
    for (double& v : a) v = nd(rng);
    const WilcoxonResult r = WilcoxonSignedRank(a, b);
    ASSERT_EQ(r.method, "exact");
    std::vector<double> s(n);
    for (int i = 0; i < n; ++i) s[i] = i + 1;
    double le, ge;
    BruteTails(s, r.v, &le, &ge);
    const double expected = std::min(1.0, 2.0 * (r.v > n * (n + 1) / 4.0 ? ge : le));
    EXPECT_DOUBLE_EQ(r.p, expected) << n;
  }
}

TEST(WilcoxonTest, ReferenceDataC1VersusC2) {
  const WilcoxonResult r = WilcoxonSignedRank(testing::kC1, testing::kC2);
  EXPECT_EQ(r.method, "exact");
  EXPECT_EQ(r.n, 10);
  EXPECT_EQ(r.n_used, 10);
  EXPECT_EQ(r.v, 4.0);
  EXPECT_EQ(r.t, 4.0);
  EXPECT_DOUBLE_EQ(r.p, 0.013671875);
  EXPECT_FALSE(r.correction);
  const WilcoxonResult s = WilcoxonSignedRank(testing::kC1, testing::kC2, {WilcoxonConvention::kScipy});
  EXPECT_EQ(s.method, "exact");
  EXPECT_DOUBLE_EQ(s.p, 0.013671875);
}

TEST(WilcoxonTest, TiesExampleBothConventions) {
  const std::vector<double> t1 = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  const std::vector<double> t2 = {2, 2, 5, 5, 7, 7, 9, 9, 12, 12};
  const WilcoxonResult r = WilcoxonSignedRank(t1, t2);
  EXPECT_EQ(r.method, "normal");
  EXPECT_TRUE(r.correction);
  EXPECT_EQ(r.n_zero, 1);
  EXPECT_EQ(r.n_used, 9);
  EXPECT_EQ(r.v, 0.0);
  EXPECT_NEAR(r.p, 0.0079709, 5e-8);
  const WilcoxonResult s = WilcoxonSignedRank(t1, t2, {WilcoxonConvention::kScipy});
  EXPECT_EQ(s.method, "normal");
  EXPECT_FALSE(s.correction);
  EXPECT_EQ(s.t, 0.0);
  EXPECT_NEAR(s.p, 0.0066556, 5e-8);
}

TEST(WilcoxonTest, NormalApproximationMatchesHandFormula) {
  // n = 60 > 50: both conventions use the normal approximation.
  std::mt19937_64 rng(9);
  std::normal_distribution<double> nd(0.25, 1.0);
  std::vector<double> a(60), b(60);
  for (size_t i = 0; i < a.size(); ++i) {
    a[i] = std::round(nd(rng) * 10.0) / 10.0;  // one decimal: creates ties
    b[i] = 0.0;
  }
  // Hand computation: average ranks of |d| over non-zero d, tie groups by exact value.
  std::vector<double> d;
  for (double v : a)
    if (v != 0.0) d.push_back(v);
  const double n = d.size();
  double w_plus = 0.0, w_minus = 0.0, tie = 0.0;
  for (double di : d) {
    double less = 0.0, equal = 0.0;
    for (double dj : d) {
      less += std::abs(dj) < std::abs(di);
      equal += std::abs(dj) == std::abs(di);
    }
    const double rank = less + (equal + 1.0) / 2.0;
    (di > 0 ? w_plus : w_minus) += rank;
    tie += equal * equal - 1.0;  // sum over groups of t^3 - t
  }
  const double mu = n * (n + 1) / 4.0;
  const double sigma = std::sqrt(n * (n + 1) * (2 * n + 1) / 24.0 - tie / 48.0);
  const double z_r = (w_plus - mu - (w_plus > mu ? 0.5 : -0.5)) / sigma;
  const double p_r = std::erfc(std::abs(z_r) / std::sqrt(2.0));
  const double z_s = (std::min(w_plus, w_minus) - mu) / sigma;
  const double p_s = std::erfc(std::abs(z_s) / std::sqrt(2.0));

  const WilcoxonResult r = WilcoxonSignedRank(a, b);
  EXPECT_EQ(r.method, "normal");
  EXPECT_EQ(r.v, w_plus);
  EXPECT_NEAR(r.z, z_r, 1e-12);
  EXPECT_NEAR(r.p, p_r, 1e-14);
  const WilcoxonResult s = WilcoxonSignedRank(a, b, {WilcoxonConvention::kScipy});
  EXPECT_EQ(s.method, "normal");
  EXPECT_EQ(s.t, std::min(w_plus, w_minus));
  EXPECT_NEAR(s.p, p_s, 1e-14);
}

TEST(WilcoxonTest, RUsesNormalWithTiesButScipyStaysExact) {
  // d = 1, -1, 2, 3, 4: ranks 1.5, 1.5, 3, 4, 5, W+ = 13.5, W- = 1.5, no zeros.
  const std::vector<double> a = {1, -1, 2, 3, 4}, b(5, 0.0);
  const WilcoxonResult r = WilcoxonSignedRank(a, b);
  EXPECT_EQ(r.method, "normal");
  EXPECT_TRUE(r.ties);
  EXPECT_EQ(r.v, 13.5);
  const WilcoxonResult s = WilcoxonSignedRank(a, b, {WilcoxonConvention::kScipy});
  EXPECT_EQ(s.method, "exact");
  EXPECT_EQ(s.t, 1.5);
  // SciPy: r = int(13.5) = 13 against the untied distribution of ranks 1..5.
  double le, ge;
  BruteTails({1, 2, 3, 4, 5}, 13.0, &le, &ge);
  EXPECT_DOUBLE_EQ(s.p, std::min(1.0, 2.0 * std::min(le, ge)));
  EXPECT_DOUBLE_EQ(s.p, 0.1875);
}

TEST(WilcoxonTest, ScipyCentreGivesOne) {
  // n = 4, W+ = 5 = floor(10 / 2): p = 1 by SciPy's rule.
  std::vector<double> a, b;
  SignedRankPairs(4, {1, 4}, &a, &b);
  EXPECT_EQ(WilcoxonSignedRank(a, b, {WilcoxonConvention::kScipy}).p, 1.0);
  EXPECT_EQ(WilcoxonSignedRank(a, b).p, 1.0);
}

TEST(WilcoxonTest, ZerosSendScipyToNormalAndRToNormal) {
  std::vector<double> a, b;
  SignedRankPairs(10, {2}, &a, &b);
  a.push_back(5.0);
  b.push_back(5.0);
  const WilcoxonResult r = WilcoxonSignedRank(a, b);
  EXPECT_EQ(r.method, "normal");
  EXPECT_EQ(r.n, 11);
  EXPECT_EQ(r.n_used, 10);
  EXPECT_EQ(r.v, 2.0);
  const WilcoxonResult s = WilcoxonSignedRank(a, b, {WilcoxonConvention::kScipy});
  EXPECT_EQ(s.method, "normal");
  EXPECT_EQ(s.n_used, 10);
}

TEST(WilcoxonTest, LargeSamplesSwitchAtTheDocumentedSizes) {
  for (int n : {49, 50, 51}) {
    std::vector<double> a(n), b(n, 0.0);
    for (int i = 0; i < n; ++i) a[i] = (i % 3 == 0 ? -1.0 : 1.0) * (i + 1);
    EXPECT_EQ(WilcoxonSignedRank(a, b).method, n < 50 ? "exact" : "normal") << n;
    EXPECT_EQ(WilcoxonSignedRank(a, b, {WilcoxonConvention::kScipy}).method, n <= 50 ? "exact" : "normal") << n;
  }
}

TEST(WilcoxonTest, RoundingRuleMergesFloatNoise) {
  // 10.9 - 12.0 and 13.2 - 14.3 are both -1.1 in decimal but differ in binary.
  const std::vector<double> a = {10.9, 13.2, 0.1 + 0.2, 5.0, 7.0}, b = {12.0, 14.3, 0.3, 2.0, 1.0};
  ASSERT_NE(a[0] - b[0], a[1] - b[1]);
  ASSERT_NE(a[2] - b[2], 0.0);
  const WilcoxonResult r = WilcoxonSignedRank(a, b);
  EXPECT_EQ(r.n_zero, 1);
  EXPECT_EQ(r.n_used, 4);
  EXPECT_TRUE(r.ties);
  EXPECT_EQ(r.v, 7.0);  // ranks: 1.5, 1.5 (negative), 3, 4 (positive)
  WilcoxonOptions exact_equality;
  exact_equality.tie_rel_tol = 0.0;
  const WilcoxonResult e = WilcoxonSignedRank(a, b, exact_equality);
  EXPECT_EQ(e.n_zero, 0);
  EXPECT_FALSE(e.ties);
}

TEST(WilcoxonTest, RejectsBadInput) {
  EXPECT_THROW(WilcoxonSignedRank({1, 2}, {1}), Error);
  EXPECT_THROW(WilcoxonSignedRank({}, {}), Error);
  EXPECT_THROW(WilcoxonSignedRank({1, 2, 3}, {1, 2, 3}), Error);
  EXPECT_THROW(WilcoxonSignedRank({1, std::nan("")}, {0, 0}), Error);
  EXPECT_THROW(ParseWilcoxonConvention("python"), Error);
  EXPECT_EQ(ParseWilcoxonConvention("scipy"), WilcoxonConvention::kScipy);
}

}  // namespace
}  // namespace slb::analysis
