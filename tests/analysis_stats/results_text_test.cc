// Descriptive statistics and results sentences against hand-computed values of the FACTS.md
// section 4 reference data (column c1: sum 114.9, sum of squared deviations 13.169; type-7
// quartiles from the sorted column) and R's results on it (Friedman chi2 = 14.6, p = 6.755e-4,
// W = 0.73; c1 vs c2 V = 4, p = 0.013671875; d_av = -0.979828280), and the exact-p floor 2 / 2^n.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/stats/descriptives.h"
#include "analysis/stats/results_text.h"
#include "common/error.h"
#include "tests/analysis_stats/reference_data.h"

namespace slb::analysis {
namespace {

using testing::kC1;
using testing::kC2;
using testing::kC3;

TEST(DescriptivesTest, MatchesHandComputedReferenceColumn) {
  const Descriptives d = Describe(kC1);
  EXPECT_EQ(d.n, 10);
  EXPECT_NEAR(d.mean, 11.49, 1e-12);
  EXPECT_NEAR(d.sd, std::sqrt(13.169 / 9.0), 1e-12);
  EXPECT_NEAR(d.median, (11.1 + 11.8) / 2, 1e-12);
  EXPECT_NEAR(d.q1, 10.4 + 0.25 * (10.9 - 10.4), 1e-12);
  EXPECT_NEAR(d.q3, 12.1 + 0.75 * (12.6 - 12.1), 1e-12);
  EXPECT_NEAR(d.iqr(), 12.475 - 10.525, 1e-12);
  EXPECT_TRUE(std::isnan(Describe({1.0}).sd));
  EXPECT_THROW(Describe({}), Error);
  EXPECT_THROW(Describe({1.0, std::nan("")}), Error);
}

TEST(ResultsTextTest, PValuesInApaForm) {
  EXPECT_EQ(FormatP(std::exp(-3.0)), "= .050");  // 0.0498
  EXPECT_EQ(FormatP(0.013671875), "= .014");
  EXPECT_EQ(FormatP(6.75538775193844e-4), "< .001");
  EXPECT_EQ(FormatP(0.75), "= .750");
  EXPECT_EQ(FormatP(1.0), "= 1.000");
  EXPECT_EQ(FormatStat(-0.979828280), "\u22120.98");
  EXPECT_EQ(FormatStat(-0.001), "0.00");
  EXPECT_EQ(FormatCi(-0.9619941837206667, -0.5179561828249588), "95 % CI [\u22120.96, \u22120.52]");
  EXPECT_EQ(FormatCi(0.4444, 1.0, 0.99), "99 % CI [0.44, 1.00]");
}

TEST(ResultsTextTest, SentencesMatchRonTheReferenceData) {
  EXPECT_EQ(FriedmanSentence(Friedman({kC1, kC2, kC3})), "\u03c7\u00b2(2) = 14.60, p < .001, W = 0.73");
  const WilcoxonResult w = WilcoxonSignedRank(kC1, kC2);
  EXPECT_EQ(WilcoxonSentence(w, CohenDPaired(kC1, kC2)), "V = 4, p = .014, d_av = \u22120.98");
  // Three participants ranking three conditions the same way (the example).
  const FriedmanResult f = Friedman({{1, 2, 3}, {4, 5, 6}, {7, 8, 9}});
  EXPECT_EQ(FriedmanSentence(f), "\u03c7\u00b2(2) = 6.00, p = .050, W = 1.00");
}

TEST(ResultsTextTest, SmallSamplesCannotReachSignificance) {
  EXPECT_DOUBLE_EQ(MinExactWilcoxonP(3), 0.25);
  EXPECT_DOUBLE_EQ(MinExactWilcoxonP(10), 0.001953125);  // FACTS.md: smallest p with n = 10
  // The floor is what the exact test gives when every difference has one sign.
  EXPECT_DOUBLE_EQ(WilcoxonSignedRank({1, 2, 3}, {2, 4, 6}).p, MinExactWilcoxonP(3));
  EXPECT_DOUBLE_EQ(WilcoxonSignedRank({1, 2, 3, 4, 5}, {2, 4, 6, 8, 10}).p, MinExactWilcoxonP(5));
  EXPECT_NE(SmallSampleWarning(3, 0.05).find("cannot give p below 0.25"), std::string::npos);
  EXPECT_NE(SmallSampleWarning(5, 0.05).find("at least 6 participants"), std::string::npos);
  EXPECT_NE(SmallSampleWarning(1, 0.05).find("n = 1 participant "), std::string::npos);
  EXPECT_EQ(SmallSampleWarning(6, 0.05), "");  // 2 / 64 = 0.03125
}

}  // namespace
}  // namespace slb::analysis
