// Results sentences in the usual (APA 7) form, and what a sample size allows:
//   Friedman:  "χ²(2) = 6.00, p = .050, W = 1.00"
//   Wilcoxon:  "V = 4, p = .014, d_av = −0.98"   (R's V = W+; d_av as in effect_size.h)
//   intervals: "95 % CI [0.44, 1.00]"
// p: three decimals without the leading zero, "p < .001" below 0.001 (APA 7, section 6.36);
// statistics with two decimals; V as an integer (or with .5 for tied ranks); minus as U+2212.
#pragma once

#include <optional>
#include <string>

#include "analysis/stats/effect_size.h"
#include "analysis/stats/friedman.h"
#include "analysis/stats/wilcoxon.h"

namespace slb::analysis {

/// "= .050", "< .001", "= 1.000" (without the "p ").
std::string FormatP(double p);
/// Two decimals with a true minus sign: "−0.98", "14.60".
std::string FormatStat(double v, int decimals = 2);

/// "95 % CI [0.44, 1.00]" (two decimals, true minus signs).
std::string FormatCi(double low, double high, double level = 0.95);

std::string FriedmanSentence(int df, double chi2, double p, double kendall_w);
std::string FriedmanSentence(const FriedmanResult& r);
/// With `d_av` the sentence ends in ", d_av = ..." (the pair's Cohen's d_av of a - b).
std::string WilcoxonSentence(double v, double p, std::optional<double> d_av = std::nullopt);
std::string WilcoxonSentence(const WilcoxonResult& r, const std::optional<CohenDResult>& d = std::nullopt);

/// The smallest two-sided p an exact signed-rank test can give with n non-zero, untied pairs:
/// 2 / 2^n (every difference of one sign; e.g. n = 3: 0.25, n = 10: 0.001953125, FACTS.md section 4).
double MinExactWilcoxonP(int n);

/// A warning when, with n pairs, no exact Wilcoxon signed-rank test can reach p < alpha (n <= 5
/// at alpha = .05); empty otherwise.
std::string SmallSampleWarning(int n, double alpha);

}  // namespace slb::analysis
