#include "analysis/stats/results_text.h"

#include <cmath>
#include <cstdio>

namespace slb::analysis {
namespace {

// Replaces a leading '-' by U+2212 MINUS SIGN.
std::string TrueMinus(std::string s) {
  if (!s.empty() && s[0] == '-') s = "\u2212" + s.substr(1);
  return s;
}

}  // namespace

std::string FormatP(double p) {
  if (!std::isfinite(p)) return "= n/a";
  if (p < 0.001) return "< .001";
  char buf[16];
  std::snprintf(buf, sizeof buf, "%.3f", p);
  std::string s = buf;
  if (s.rfind("0.", 0) == 0) s = s.substr(1);  // ".050"; 1.000 keeps its digit
  return "= " + s;
}

std::string FormatStat(double v, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);  // "0.00", not "−0.00"
  return TrueMinus(s);
}

std::string FormatCi(double low, double high, double level) {
  char pct[16];
  std::snprintf(pct, sizeof pct, "%g", 100.0 * level);
  return std::string(pct) + " % CI [" + FormatStat(low) + ", " + FormatStat(high) + "]";
}

std::string FriedmanSentence(int df, double chi2, double p, double kendall_w) {
  return "\u03c7\u00b2(" + std::to_string(df) + ") = " + FormatStat(chi2) + ", p " + FormatP(p) +
         ", W = " + FormatStat(kendall_w);
}

std::string FriedmanSentence(const FriedmanResult& r) {
  return FriedmanSentence(r.df, r.chi2, r.p, r.kendall_w);
}

std::string WilcoxonSentence(double v, double p, std::optional<double> d_av) {
  const bool whole = v == std::floor(v);
  std::string s = "V = " + FormatStat(v, whole ? 0 : 1) + ", p " + FormatP(p);
  if (d_av) s += ", d_av = " + FormatStat(*d_av);
  return s;
}

std::string WilcoxonSentence(const WilcoxonResult& r, const std::optional<CohenDResult>& d) {
  return WilcoxonSentence(r.v, r.p, d ? std::optional<double>(d->d_av) : std::nullopt);
}

double MinExactWilcoxonP(int n) { return n <= 0 ? 1.0 : std::min(1.0, std::ldexp(2.0, -n)); }

std::string SmallSampleWarning(int n, double alpha) {
  const double p_min = MinExactWilcoxonP(n);
  if (p_min < alpha) return "";
  char buf[256];
  std::snprintf(
      buf, sizeof buf,
      "with n = %d participant%s an exact Wilcoxon signed-rank test cannot give p below %.4g, so no "
      "post-hoc pair can be significant at alpha = %.2g (whatever the Friedman test says); at least %d "
      "participants are needed",
      n, n == 1 ? "" : "s", p_min, alpha, static_cast<int>(std::ceil(std::log2(2.0 / alpha) + 1e-12)));
  return buf;
}

}  // namespace slb::analysis
