#include "analysis/report/csv_stats.h"

#include <algorithm>
#include <cctype>
#include <cstdarg>
#include <cstdio>
#include <sstream>

#include "analysis/stats/effect_size.h"
#include "analysis/stats/friedman.h"
#include "analysis/stats/rank_effect_size.h"
#include "analysis/stats/shapiro_wilk.h"
#include "common/error.h"
#include "common/text.h"

namespace slb::analysis {
namespace {

std::string Line(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string Line(const char* format, ...) {
  char buf[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  return buf;
}

// Errors from a test do not know the file or the column: add them.
[[noreturn]] void Rethrow(const Error& e, const std::string& file, const std::string& column = "") {
  const std::string what = e.what();
  if (what.rfind(file, 0) == 0) throw Error(what);
  throw Error(file + ": " + (column.empty() ? "" : "column '" + column + "': ") + what);
}

CsvStatsResult Shapiro(const CsvStatsRequest& q) {
  const CsvTable t = CsvTable::Read(q.file);
  t.RequireRows(3, "the Shapiro-Wilk test");
  CsvStatsResult out;
  nlohmann::json results = nlohmann::json::array();
  out.text = "Shapiro-Wilk normality test (Royston AS R94, as R shapiro.test), " + q.file + "\n";
  for (int c : TestColumns(t, q.columns, &out.columns_note)) {
    const std::string& name = t.names()[c];
    ShapiroWilkResult r;
    try {
      r = ShapiroWilk(t.Numeric(c));
    } catch (const Error& e) {
      Rethrow(e, q.file, name);
    }
    results.push_back({{"column", name}, {"n", r.n}, {"w", r.w}, {"p", r.p}});
    out.text += Line("%-16s n = %4d  W = %.6f  p = %.6g\n", name.c_str(), r.n, r.w, r.p);
  }
  out.json = {{"results", results}};
  return out;
}

CsvStatsResult FriedmanCsv(const CsvStatsRequest& q) {
  const CsvTable t = CsvTable::Read(q.file);
  t.RequireRows(2, "the Friedman test");
  CsvStatsResult out;
  std::vector<std::vector<double>> data;
  std::vector<std::string> names;
  for (int c : TestColumns(t, q.columns, &out.columns_note)) {
    data.push_back(t.Numeric(c));
    names.push_back(t.names()[c]);
  }
  if (data.size() < 2)
    throw Error(q.file + ": the Friedman test needs at least 2 numeric columns (conditions)");
  FriedmanResult r;
  try {
    r = Friedman(data);
  } catch (const Error& e) {
    Rethrow(e, q.file);
  }
  out.json = {{"n", r.n}, {"k", r.k}, {"chi2", r.chi2}, {"df", r.df}, {"p", r.p}, {"kendall_w", r.kendall_w}};
  const BootstrapOptions boot;
  std::string ci_text;
  try {
    const BootstrapInterval ci = KendallWBootstrapCi(data, boot);
    out.json["kendall_w_ci"] = {ci.ci.low, ci.ci.high};
    ci_text = Line("95%% CI of W [%.4f, %.4f]: percentile bootstrap over the rows, B = %d, seed %llu\n", ci.ci.low,
                   ci.ci.high, ci.resamples, static_cast<unsigned long long>(ci.seed));
  } catch (const Error& e) {
    out.json["kendall_w_ci"] = nullptr;
    ci_text = "95% CI of W not computed: " + std::string(e.what()) + "\n";
  }
  out.json["kendall_w_ci_method"] = "percentile bootstrap over the rows, B = " + std::to_string(boot.resamples) +
                                    ", std::mt19937_64 seed " + std::to_string(boot.seed);
  out.text = "Friedman rank-sum test (tie-corrected, as R friedman.test), " + q.file + "\n" +
             Line("n = %d participants, k = %d conditions; rank sums:", r.n, r.k);
  for (int j = 0; j < r.k; ++j) out.text += Line(" %s %.1f", names[j].c_str(), r.rank_sums[j]);
  out.text += Line("\nchi2 = %.6g, df = %d, p = %.6g; Kendall's W = %.6g\n", r.chi2, r.df, r.p, r.kendall_w);
  out.text += ci_text;
  return out;
}

void Paired(const CsvStatsRequest& q, const std::string& purpose, std::vector<double>* a,
            std::vector<double>* b) {
  if (q.a.empty() || q.b.empty()) throw Error("--a and --b name the two paired columns (see --help)");
  const CsvTable t = CsvTable::Read(q.file);
  t.RequireRows(2, purpose);
  *a = t.Numeric(q.a);
  *b = t.Numeric(q.b);
}

CsvStatsResult WilcoxonCsv(const CsvStatsRequest& q) {
  std::vector<double> a, b;
  Paired(q, "the Wilcoxon signed-rank test", &a, &b);
  WilcoxonResult r;
  try {
    r = WilcoxonSignedRank(a, b, q.wilcoxon);
  } catch (const Error& e) {
    Rethrow(e, q.file);
  }
  CsvStatsResult out;
  out.json = {{"n", r.n},
              {"n_used", r.n_used},
              {"v", r.v},
              {"t", r.t},
              {"p", r.p},
              {"method", r.method},
              {"zero_method", r.zero_method},
              {"correction", r.correction}};
  const RankBiserialResult rb = MatchedPairsRankBiserial(r);  // r has a non-zero difference
  out.json["r_rb"] = rb.r;
  out.json["r_rb_ci"] = {rb.ci.low, rb.ci.high};
  out.text = Line("Wilcoxon signed-rank test, paired, two-sided, %s - %s (%s convention), %s\n", q.a.c_str(),
                  q.b.c_str(), WilcoxonConventionName(r.convention), q.file.c_str()) +
             Line("n = %d pairs, %d zero differences dropped, %d ranked%s\n", r.n, r.n - r.n_used, r.n_used,
                  r.ties ? ", tied |differences|" : "") +
             Line("V = W+ = %g, T = min(W+, W-) = %g\n", r.v, r.t);
  if (r.method == "exact") {
    out.text += Line("p = %.6g (exact null distribution)\n", r.p);
  } else {
    out.text += Line("p = %.6g (normal approximation, z = %.4f, tie correction, %s continuity correction)\n",
                     r.p, r.z, r.correction ? "with" : "without");
  }
  out.text += Line("matched-pairs rank-biserial r = %.4f, 95%% CI [%.4f, %.4f] (Fisher z, as R effectsize%s)\n", rb.r,
                   rb.ci.low, rb.ci.high, rb.degenerate ? "; every difference of one sign: the point" : "");
  return out;
}

CsvStatsResult CohenDCsv(const CsvStatsRequest& q) {
  std::vector<double> a, b;
  Paired(q, "Cohen's d", &a, &b);
  CohenDResult r;
  try {
    r = CohenDPaired(a, b);
  } catch (const Error& e) {
    Rethrow(e, q.file);
  }
  CsvStatsResult out;
  out.json = {{"d_z", r.d_z}, {"d_av", r.d_av}, {"hedges_g", r.hedges_g}};
  out.text = Line("Cohen's d, paired, %s - %s, n = %d, %s\n", q.a.c_str(), q.b.c_str(), r.n, q.file.c_str()) +
             Line("d_z  = mean(d)/SD(d)                     = % .6f\n", r.d_z) +
             Line("d_av = (mean a - mean b)/sqrt((sa^2+sb^2)/2) = % .6f\n", r.d_av) +
             Line("Hedges' g of d_av                        = % .6f\n", r.hedges_g);
  return out;
}

}  // namespace

bool IsIdLikeColumn(const std::string& name) {
  const std::string n = Lower(name);
  static const char* kWords[] = {"id",      "participant", "subject", "sub",        "session",
                                 "trial",   "idx",         "index",   "repetition", "rep",
                                 "attempt", "run",         "frame",   "frames",     "row"};
  for (const char* w : kWords) {
    if (n == w) return true;
  }
  // participant_id, trial-id; camel case trialId, subjectID (never "valid", "fluid").
  for (const char* suffix : {"_id", "-id", " id", ".id"}) {
    if (n.size() > 3 && n.compare(n.size() - 3, 3, suffix) == 0) return true;
  }
  const std::size_t k = name.size();
  return k > 2 && (name.compare(k - 2, 2, "Id") == 0 || name.compare(k - 2, 2, "ID") == 0) &&
         std::islower(static_cast<unsigned char>(name[k - 3]));
}

std::vector<int> TestColumns(const CsvTable& t, const std::vector<std::string>& names, std::string* note) {
  std::vector<std::string> skipped;
  const std::vector<int> cols = t.DataColumns(names, &skipped);
  if (names.empty()) {
    std::vector<std::string> ids;
    for (int c : cols) {
      if (IsIdLikeColumn(t.names()[c])) ids.push_back(t.names()[c]);
    }
    if (!ids.empty()) {
      std::string list, data;
      for (const auto& i : ids) list += (list.empty() ? "" : ", ") + i;
      int examples = 0;  // up to three numeric measurement columns, as an example
      for (int c : cols) {
        if (examples < 3 && !IsIdLikeColumn(t.names()[c]) && t.ColumnKind(c) == CsvTable::Kind::kNumbers) {
          data += (data.empty() ? "" : ",") + t.names()[c];
          ++examples;
        }
      }
      throw Error(
          t.source() + ": column" + (ids.size() > 1 ? "s " : " ") + list + " look" +
          (ids.size() > 1 ? "" : "s") +
          " like identifiers or counters, not conditions: this is not a wide table (one row per participant, "
          "one column per condition). Name the columns to test with --columns" +
          (data.empty() ? "" : " (e.g. --columns " + data + ")") +
          "; for the study's per-participant means use participant_means/<task>_<metric>.csv of slb export "
          "csv");
    }
  }
  *note = t.DescribeColumns(cols, skipped);
  return cols;
}

std::vector<std::string> SplitColumnList(const std::string& list, const std::string& option) {
  std::vector<std::string> out;
  std::stringstream s(list);
  for (std::string item; std::getline(s, item, ',');) {
    const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
    if (b == std::string::npos)
      throw Error(option + " '" + list + "': an empty column name (expected NAME[,NAME]...)");
    out.push_back(item.substr(b, e - b + 1));
  }
  if (out.empty()) throw Error(option + ": expected NAME[,NAME]...");
  return out;
}

CsvStatsResult RunCsvStats(const CsvStatsRequest& request) {
  switch (request.test) {
    case CsvTest::kShapiro:
      return Shapiro(request);
    case CsvTest::kFriedman:
      return FriedmanCsv(request);
    case CsvTest::kWilcoxon:
      return WilcoxonCsv(request);
    case CsvTest::kCohenD:
      return CohenDCsv(request);
  }
  throw Error("unknown test");
}

}  // namespace slb::analysis
