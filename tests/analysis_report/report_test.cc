// The report of a synthetic study: every output file exists and is what it claims (PNG magic,
// SVG root element, self-contained HTML), stats.json equals a stored golden file whose means are
// the synthetic study's closed forms and whose statistics are those of the means by hand formulas
// and enumeration, analyses are stored and reused as documented, the CSV export round-trips.
#include "tests/support/test_files.h"
#include "analysis/report/report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>

#include "analysis/io/csv.h"
#include "analysis/metrics/analysis_store.h"
#include "analysis/metrics/study_stats.h"
#include "analysis/stats/results_text.h"
#include "common/error.h"
#include "tests/analysis_report/report_fixture.h"

namespace slb::analysis {
namespace {

using testutil::ReadBytes;

// stats.json of slb::testing::WriteSmallStudy's study, written once by the report and kept: the
// report must keep writing it. After a deliberate change of the analysis, regenerate it with
//   SLB_REGENERATE_GOLDEN=1 build/tests/analysis_report/analysis_report_test
//       --gtest_filter=ReportTest.WritesEveryFileSelfContainedAndStoresTheFirstAnalysis
// (one command line)
// and say in the commit why its numbers moved; TheGoldenFileIsTheSyntheticStudysClosedForms must
// still pass (it checks the file against closed forms, not against this code).
const std::string kGolden = SLB_REPORT_GOLDEN;

nlohmann::json Golden() { return nlohmann::json::parse(ReadBytes(kGolden)); }

// `got` equals `want` member for member; numbers to 1e-12 relative (another libm may round the last
// bits of a logarithm differently), everything else exactly.
void ExpectSameJson(const nlohmann::json& got, const nlohmann::json& want, const std::string& path) {
  if (got.is_number() && want.is_number()) {
    const double a = got.get<double>(), b = want.get<double>();
    EXPECT_LE(std::abs(a - b), 1e-12 * std::abs(b) + 1e-300) << path << ": " << a << " vs " << b;
    return;
  }
  ASSERT_EQ(got.type_name(), std::string(want.type_name())) << path;
  if (want.is_object()) {
    ASSERT_EQ(got.size(), want.size()) << path << ": " << got.dump().substr(0, 200);
    for (const auto& [key, value] : want.items()) {
      ASSERT_TRUE(got.contains(key)) << path << ": no " << key;
      ExpectSameJson(got.at(key), value, path + "." + key);
    }
  } else if (want.is_array()) {
    ASSERT_EQ(got.size(), want.size()) << path;
    for (std::size_t i = 0; i < want.size(); ++i)
      ExpectSameJson(got[i], want[i], path + "[" + std::to_string(i) + "]");
  } else {
    EXPECT_EQ(got, want) << path;
  }
}

// The per-participant means of a metric as columns in the study's condition order.
std::vector<std::vector<double>> Columns(const nlohmann::json& means) {
  std::vector<std::vector<double>> columns(3);
  for (const auto& [pid, by_condition] : means.items()) {
    for (int c = 0; c < 3; ++c)
      columns[c].push_back(
          by_condition.at(std::string(model::ConditionName(model::kConditions[c]))).get<double>());
  }
  return columns;
}

class ReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new slb::testing::ScratchDir();
    slb::testing::WriteSmallStudy(Db());
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string Db() { return (dir_->path() / "study.db").string(); }
  static slb::testing::ScratchDir* dir_;
};
slb::testing::ScratchDir* ReportTest::dir_ = nullptr;

TEST_F(ReportTest, WritesEveryFileSelfContainedAndStoresTheFirstAnalysis) {
  ReportRequest request;
  request.db_path = Db();
  request.out_dir = dir_->path() / "report1";
  const ReportSummary s = GenerateReport(request);
  ASSERT_TRUE(s.analysis_id.has_value());
  EXPECT_EQ(*s.analysis_id, 1);
  EXPECT_TRUE(s.stored_new);
  EXPECT_EQ(s.trials, 4 * 2 * 3 * 2);
  EXPECT_EQ(s.figures, 2 + 1);  // Fig. 3 per task, Fig. 4
  for (const char* f : {"index.html", "report.md", "stats.json"}) {
    EXPECT_GT(std::filesystem::file_size(request.out_dir / f), 100u) << f;
  }
  int pngs = 0, svgs = 0;
  for (const auto& e : std::filesystem::directory_iterator(request.out_dir / "figures")) {
    const std::string text = ReadBytes(e.path());
    ASSERT_FALSE(text.empty()) << e.path();
    if (e.path().extension() == ".png") {
      ++pngs;
      EXPECT_EQ(text.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << e.path();
    } else if (e.path().extension() == ".svg") {
      ++svgs;
      const std::size_t root = text.find("<svg");
      ASSERT_NE(root, std::string::npos) << e.path();
      EXPECT_TRUE(std::isspace(static_cast<unsigned char>(text[root + 4])) || text[root + 4] == '>') << e.path();
      EXPECT_NE(text.find("</svg>"), std::string::npos) << e.path();
    }
  }
  EXPECT_EQ(pngs, 3);
  EXPECT_EQ(svgs, 3);
  for (const char* name : {"frontal_bow_fig3", "lateral_bow_fig3", "cop_sup_fig4"}) {
    EXPECT_TRUE(std::filesystem::exists(request.out_dir / "figures" / (std::string(name) + ".png"))) << name;
  }
  // index.html: every src/href is a data: URI, and every figure is embedded.
  const std::string html = ReadBytes(request.out_dir / "index.html");
  // (std::regex recurses per character and overflows the stack on the embedded images: plain find.)
  int embedded = 0;
  for (const std::string attr : {"src=", "href=", "src =", "href ="}) {
    for (std::size_t pos = html.find(attr); pos != std::string::npos; pos = html.find(attr, pos + 1)) {
      std::size_t v = pos + attr.size();
      while (v < html.size() && (html[v] == '"' || html[v] == '\'' || html[v] == ' ')) ++v;
      EXPECT_EQ(html.compare(v, 5, "data:"), 0) << "external reference: " << html.substr(pos, 60);
      ++embedded;
    }
  }
  EXPECT_EQ(embedded, 3);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_NE(html.find("Friedman"), std::string::npos);
  EXPECT_NE(html.find("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"), std::string::npos);
  // Numbered captions, a parameter table, descriptive statistics and results sentences.
  for (const char* text :
       {"<b>Figure 1.</b> Frontal bow trials.", "<b>Figure 2.</b> Lateral bow trials.",
        "<b>Figure 3.</b> CoP-SUP distance.", "<th>parameter</th><th>value</th>",
        "<td>cutoff_hz</td><td>2</td>", "mean \u00b1 SD (mm)", "median [IQR] (mm)",
        "Friedman test, 4 participants with every condition: \u03c7\u00b2(2) = ",
        "Warning: with n = 4 participants an exact Wilcoxon signed-rank test cannot give p below 0.125",
        "HOnly vs Comp: V = ", "4 participants."}) {
    EXPECT_NE(html.find(text), std::string::npos) << text;
  }
  EXPECT_EQ(html.find("\"parameters\": {"), std::string::npos);  // no raw JSON line
  // report.md links the figures it ships.
  const std::string md = ReadBytes(request.out_dir / "report.md");
  EXPECT_NE(md.find("](figures/frontal_bow_fig3.png)"), std::string::npos);
  EXPECT_NE(md.find("prediction ellipse"), std::string::npos);
  EXPECT_NE(md.find("**Figure 3.**"), std::string::npos);

  // stats.json is the stored golden file (its values are anchored by TheGoldenFileIs...ClosedForms
  // below), and the page gives the Friedman result of its means.
  const nlohmann::json j = nlohmann::json::parse(ReadBytes(request.out_dir / "stats.json"));
  if (std::getenv("SLB_REGENERATE_GOLDEN") != nullptr) {
    std::ofstream(kGolden, std::ios::binary) << ReadBytes(request.out_dir / "stats.json");
    GTEST_SKIP() << "wrote " << kGolden;
  }
  ExpectSameJson(j, Golden(), "stats.json");
  for (const char* task : {"frontal_bow", "lateral_bow"}) {
    for (const char* metric : {"com_sup", "cop_sup"}) {
      const FriedmanResult f = Friedman(Columns(j["tasks"][task][metric]["means"]));
      EXPECT_NE(html.find(FriedmanSentence(f)), std::string::npos) << FriedmanSentence(f);
    }
  }
}

// ---- The golden file's anchors ---------------------------------------------------------------
//
// Written here from the definitions, not with the analysis's code: rank sums and the chi-square
// law with 2 degrees of freedom (P(X > x) = exp(-x / 2)) for Friedman, the exact law of W+ by
// enumerating the 2^n signs for Wilcoxon (R's wilcox.test, exact below 50 pairs without ties or
// zeros), Holm's step-down, the sample moments. Shapiro-Wilk has no closed form; it is checked
// against R in tests/analysis_stats (ShapiroWilkTest.MatchesR).

double Mean(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}
double Sd(const std::vector<double>& x) {
  const double m = Mean(x);
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}
// Type-7 quantile of the sorted copy.
double Quantile(std::vector<double> x, double q) {
  std::sort(x.begin(), x.end());
  const double h = q * static_cast<double>(x.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(h));
  const std::size_t k = std::min(i + 1, x.size() - 1);
  return x[i] + (h - static_cast<double>(i)) * (x[k] - x[i]);
}

// Friedman's chi2 with the tie correction (average ranks within each row), its p for 3 columns
// and Kendall's W.
void ExpectFriedman(const std::vector<std::vector<double>>& columns, const nlohmann::json& f,
                    const std::string& what) {
  const std::size_t k = columns.size(), n = columns[0].size();
  ASSERT_EQ(k, 3u);
  std::vector<double> rank_sums(k, 0.0);
  double ties = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < k; ++j) {
      double below = 0.0, equal = 0.0;
      for (std::size_t l = 0; l < k; ++l) {
        below += columns[l][i] < columns[j][i] ? 1.0 : 0.0;
        equal += columns[l][i] == columns[j][i] ? 1.0 : 0.0;
      }
      rank_sums[j] += below + (equal + 1.0) / 2.0;
      ties += (equal * equal - 1.0) / equal;  // sum over the row's tie groups of (t^3 - t), per member
    }
  }
  double sum_sq = 0.0;
  for (double r : rank_sums) sum_sq += r * r;
  const double nk = static_cast<double>(n), kk = static_cast<double>(k);
  const double chi2 = (12.0 * sum_sq - 3.0 * nk * nk * kk * (kk + 1.0) * (kk + 1.0)) /
                      (nk * kk * (kk + 1.0) - ties / (kk - 1.0));
  EXPECT_NEAR(f["chi2"].get<double>(), chi2, 1e-12) << what;
  EXPECT_NEAR(f["p"].get<double>(), std::exp(-chi2 / 2.0), 1e-12) << what;
  EXPECT_NEAR(f["kendall_w"].get<double>(), chi2 / (nk * (kk - 1.0)), 1e-12) << what;
  EXPECT_EQ(f["df"].get<int>(), 2) << what;
  for (std::size_t j = 0; j < k; ++j) EXPECT_DOUBLE_EQ(f["rank_sums"][j].get<double>(), rank_sums[j]) << what;
  // W's bootstrap interval: resampled W lie in [0, 1], so does the interval, ordered.
  ASSERT_TRUE(f["kendall_w_ci"].is_array()) << what;
  EXPECT_GE(f["kendall_w_ci"][0].get<double>(), 0.0) << what;
  EXPECT_LE(f["kendall_w_ci"][0].get<double>(), f["kendall_w_ci"][1].get<double>()) << what;
  EXPECT_LE(f["kendall_w_ci"][1].get<double>(), 1.0) << what;
  EXPECT_EQ(f["kendall_w_ci_resamples"].get<int>(), 2000) << what;
}

// W+ of a - b and its exact two-sided p (R: 2 min(P(W+ <= v), P(W+ >= v)), at most 1).
std::pair<double, double> ExactWilcoxon(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d;
  for (std::size_t i = 0; i < a.size(); ++i) d.push_back(a[i] - b[i]);
  std::vector<double> magnitude;
  for (double x : d) magnitude.push_back(std::abs(x));
  const std::size_t n = d.size();
  double v = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    double rank = 1.0;
    for (std::size_t l = 0; l < n; ++l) rank += magnitude[l] < magnitude[i] ? 1.0 : 0.0;
    if (d[i] > 0) v += rank;
  }
  // W+ over every sign pattern of the ranks 1..n.
  double at_most = 0.0, at_least = 0.0;
  const std::size_t patterns = std::size_t{1} << n;
  for (std::size_t m = 0; m < patterns; ++m) {
    double w = 0.0;
    for (std::size_t r = 0; r < n; ++r) w += (m >> r & 1u) ? static_cast<double>(r + 1) : 0.0;
    at_most += w <= v ? 1.0 : 0.0;
    at_least += w >= v ? 1.0 : 0.0;
  }
  return {v, std::min(1.0, 2.0 * std::min(at_most, at_least) / static_cast<double>(patterns))};
}

TEST(ReportGoldenTest, TheGoldenFileIsTheSyntheticStudysClosedForms) {
  const nlohmann::json g = Golden();
  const StudyModels models = LoadStudyModels(MetricsParams{});
  ASSERT_EQ(g["participants"].size(), 4u);
  for (int t = 0; t < 2; ++t) {
    const std::string task(model::TaskName(model::kTasks[t]));
    for (int p = 0; p < 4; ++p) {
      const slb::testing::SmallStudyParticipant who = slb::testing::SmallParticipant(p);
      for (int c = 0; c < 3; ++c) {
        const std::string condition(model::ConditionName(model::kConditions[c]));
        // The means of the two repetitions: CoM-SUP of the tilted trunk (without the backpack the
        // textbook closed form, with it the model evaluated at the pose, no markers, no filter);
        // CoP-SUP = the plates' CoP offset (the SUP is the origin).
        double com = 0.0, cop = 0.0;
        for (int rep = 1; rep <= 2; ++rep) {
          const slb::testing::SyntheticTrial trial = slb::testing::SmallStudyTrial(p, t, c, rep, 120, models);
          com += 0.5 * (c == 0 ? slb::testing::ClosedFormComSup(who.height_m, who.mass_kg, trial.tilt_rad)
                               : slb::testing::ModelComSup(models.anthropometrics, models.backpack,
                                                           who.height_m, who.mass_kg, trial));
          cop += 0.5 * std::hypot(trial.plates[0].cop_offset.x(), trial.plates[0].cop_offset.y());
        }
        const std::string at = task + " " + who.id + " " + condition;
        EXPECT_NEAR(g["tasks"][task]["com_sup"]["means"][who.id][condition].get<double>(), com, 1e-9) << at;
        EXPECT_NEAR(g["tasks"][task]["cop_sup"]["means"][who.id][condition].get<double>(), cop, 1e-9) << at;
      }
    }
    for (const char* metric : {"com_sup", "cop_sup"}) {
      const nlohmann::json& m = g["tasks"][task][metric];
      const std::string what = task + " " + metric;
      const auto columns = Columns(m["means"]);
      EXPECT_EQ(m["n"].get<int>(), 4) << what;
      ExpectFriedman(columns, m["friedman"], what);
      // Post-hoc pairs (HOnly-NoComp, HOnly-Comp, NoComp-Comp) and Holm over the three.
      const std::pair<int, int> pairs[3] = {{0, 1}, {0, 2}, {1, 2}};
      std::vector<double> p(3);
      for (int r = 0; r < 3; ++r) {
        const auto& a = columns[pairs[r].first];
        const auto& b = columns[pairs[r].second];
        const auto [v, exact_p] = ExactWilcoxon(a, b);
        const nlohmann::json& row = m["posthoc"][r];
        EXPECT_EQ(row["a"], std::string(model::ConditionName(model::kConditions[pairs[r].first]))) << what;
        EXPECT_EQ(row["b"], std::string(model::ConditionName(model::kConditions[pairs[r].second]))) << what;
        EXPECT_EQ(row["v"].get<double>(), v) << what << " " << r;
        EXPECT_NEAR(row["p"].get<double>(), exact_p, 1e-15) << what << " " << r;
        // The rank-biserial r of 4 pairs: (W+ - W-) / 10, inside its CI (the Fisher-z closed form
        // is checked against effectsize's definition in tests/analysis_stats).
        EXPECT_NEAR(row["r_rb"].get<double>(), (v - (10.0 - v)) / 10.0, 1e-15) << what << " " << r;
        EXPECT_LE(row["r_rb_ci"][0].get<double>(), row["r_rb"].get<double>()) << what << " " << r;
        EXPECT_GE(row["r_rb_ci"][1].get<double>(), row["r_rb"].get<double>()) << what << " " << r;
        p[r] = exact_p;
        std::vector<double> d;
        for (std::size_t i = 0; i < a.size(); ++i) d.push_back(a[i] - b[i]);
        EXPECT_NEAR(row["d_z"].get<double>(), Mean(d) / Sd(d), 1e-9) << what << " " << r;
        EXPECT_NEAR(row["d_av"].get<double>(),
                    (Mean(a) - Mean(b)) / std::sqrt((Sd(a) * Sd(a) + Sd(b) * Sd(b)) / 2.0), 1e-9)
            << what << " " << r;
      }
      std::vector<int> order = {0, 1, 2};
      std::sort(order.begin(), order.end(), [&](int x, int y) { return p[x] < p[y]; });
      double running = 0.0;
      for (int i = 0; i < 3; ++i) {
        running = std::max(running, std::min(1.0, (3.0 - i) * p[order[i]]));
        EXPECT_NEAR(m["posthoc"][order[i]]["p_holm"].get<double>(), running, 1e-15) << what;
      }
      for (int c = 0; c < 3; ++c) {
        const nlohmann::json& d = m["descriptives"][std::string(model::ConditionName(model::kConditions[c]))];
        EXPECT_NEAR(d["mean"].get<double>(), Mean(columns[c]), 1e-15) << what;
        EXPECT_NEAR(d["sd"].get<double>(), Sd(columns[c]), 1e-12) << what;
        EXPECT_NEAR(d["median"].get<double>(), Quantile(columns[c], 0.5), 1e-15) << what;
        EXPECT_NEAR(d["q1"].get<double>(), Quantile(columns[c], 0.25), 1e-15) << what;
        EXPECT_NEAR(d["q3"].get<double>(), Quantile(columns[c], 0.75), 1e-15) << what;
      }
    }
  }
}

// Issue 25 item 7: the page says what it is of before anything else (version, date, database,
// analysis), gives the results before the parameter tables, and says when no post-hoc pair can
// reach alpha: 4 participants, 3 pairs: the exact signed-rank test's smallest p is 2 / 2^4 =
// .125, Holm's smallest adjusted p 3 x .125 = .375; n = 7 is the first with 3 x 2 / 2^7 <= .05.
TEST_F(ReportTest, ThePageSaysWhatItIsResultsFirstAndWhenNoPairCanBeSignificant) {
  ReportRequest request;
  request.db_path = Db();
  request.out_dir = dir_->path() / "report_page";
  GenerateReport(request);
  const std::string md = ReadBytes(request.out_dir / "report.md");
  const std::size_t heading = md.find("# Balance study report\n\n");
  ASSERT_EQ(heading, 0u) << md.substr(0, 200);
  const std::string first = md.substr(24, md.find('\n', 24) - 24);
  EXPECT_EQ(first.rfind("slbalance ", 0), 0u) << first;
  EXPECT_NE(first.find(", written 20"), std::string::npos) << first;
  EXPECT_NE(
      first.find(" UTC; database " + std::filesystem::path(Db()).filename().string() + "; analysis 1 ("),
      std::string::npos)
      << first;
  EXPECT_LT(md.find("## Task frontal_bow"), md.find("## Parameters and conventions"));
  EXPECT_NE(
      md.find(
          "With n = 4 and 3 post-hoc pairs no pair can reach \u03b1 = .05 after Holm's correction, "
          "whatever the data: the smallest p a Wilcoxon signed-rank test can give for 4 pairs is p = .125 "
          "(every difference of one sign), and Holm's smallest adjusted p is 3 \u00d7 that, p = .375. A "
          "pair can reach .05 from n = 7."),
      std::string::npos)
      << md;
}

TEST_F(ReportTest, ReanalyzeAddsAnAnalysisAndKeepsTheEarlierOnes) {
  ReportRequest request;
  request.db_path = Db();
  request.out_dir = dir_->path() / "report2";
  GenerateReport(request);  // analysis 1 exists after this (or already did)
  MetricsParams p;
  p.cutoff_hz = 5.0;
  p.pad = PadConvention::kScipy;
  const std::int64_t id = Reanalyze(Db(), p);
  {
    store::OpenOptions ro;
    ro.read_only = true;
    store::Database db(Db(), ro);
    const auto all = ListAnalyses(&db);
    ASSERT_GE(all.size(), 2u);
    EXPECT_EQ(all.back().id, id);
    EXPECT_EQ(all.front().id, 1);
    EXPECT_EQ(AnalysisParams(&db, 1).cutoff_hz, 2.0);
    EXPECT_FALSE(db.ReadAnalysisResults(1).empty());
    EXPECT_FALSE(db.ReadAnalysisResults(id).empty());
  }
  // Without --analysis the report now cites analysis 1 (default parameters) and stores nothing.
  const ReportSummary again = GenerateReport(request);
  EXPECT_FALSE(again.stored_new);
  ASSERT_TRUE(again.analysis_id.has_value());
  EXPECT_EQ(*again.analysis_id, 1);
  // With --analysis the report uses that analysis's parameters.
  request.analysis_id = id;
  const ReportSummary with = GenerateReport(request);
  EXPECT_EQ(*with.analysis_id, id);
  for (const auto& n : with.notes) EXPECT_EQ(n.find("differ"), std::string::npos) << n;
  const nlohmann::json j = nlohmann::json::parse(ReadBytes(request.out_dir / "stats.json"));
  EXPECT_EQ(j["parameters"]["cutoff_hz"], 5.0);
  EXPECT_EQ(j["parameters"]["pad"], "scipy");
  EXPECT_EQ(j["analysis_id"], id);
  request.analysis_id = 999;
  EXPECT_THROW(GenerateReport(request), Error);
}

TEST_F(ReportTest, CsvExportHasEveryTrialItsSeriesAndWideMeans) {
  const auto out = dir_->path() / "csv";
  const int n = ExportCsv(Db(), out, std::nullopt);
  EXPECT_EQ(n, 48);
  const CsvTable metrics = CsvTable::Read((out / "metrics.csv").string());
  EXPECT_EQ(metrics.num_rows(), 48);
  for (const char* c : {"participant", "task", "condition", "repetition", "duration_s", "stop_reason",
                        "com_sup_mean_m", "cop_sup_mean_m"}) {
    EXPECT_TRUE(metrics.HasColumn(c)) << c;
  }
  // The synthetic trials ran 120 frames at 100 Hz and ended by timeout (as stored).
  EXPECT_EQ(metrics.Cell(0, metrics.ColumnIndex("duration_s")), "1.200");
  EXPECT_EQ(metrics.Cell(0, metrics.ColumnIndex("stop_reason")), "timeout");
  // A descriptive file name: participant, task, condition and repetition of the row.
  const std::string first = metrics.Cell(0, metrics.ColumnIndex("series_file"));
  EXPECT_EQ(first, "trials/" + metrics.Cell(0, 0) + "_" + metrics.Cell(0, 1) + "_" + metrics.Cell(0, 2) + "_rep" +
                       metrics.Cell(0, 3) + ".csv");
  const CsvTable series = CsvTable::Read((out / first).string());
  EXPECT_EQ(series.num_rows(), 120);
  // Rounded to the stated precision: 6 decimals for metres, 3 for seconds and newtons.
  const std::regex six("-?\\d+\\.\\d{6}"), three("-?\\d+\\.\\d{3}");
  for (int r = 0; r < series.num_rows(); ++r) {
    ASSERT_TRUE(std::regex_match(series.Cell(r, series.ColumnIndex("com_sup_m")), six)) << r;
    ASSERT_TRUE(std::regex_match(series.Cell(r, series.ColumnIndex("t_s")), three)) << r;
    ASSERT_TRUE(std::regex_match(series.Cell(r, series.ColumnIndex("grf_x_n")), three)) << r;
  }
  const std::vector<double> d = series.Numeric("com_sup_m");
  double mean = 0.0;
  for (double v : d) mean += v / d.size();
  EXPECT_NEAR(mean, metrics.Numeric("com_sup_mean_m")[0], 1e-6);  // both rounded to 1 um
  EXPECT_NEAR(series.Numeric("t_s")[1] - series.Numeric("t_s")[0], 0.01, 1e-9);

  // participants.csv, from the stored participants.
  const CsvTable participants = CsvTable::Read((out / "participants.csv").string());
  ASSERT_EQ(participants.num_rows(), 4);
  EXPECT_EQ(participants.Cell(0, 0), "P01");
  EXPECT_DOUBLE_EQ(participants.Numeric("height_m")[0], 1.65);
  EXPECT_DOUBLE_EQ(participants.Numeric("mass_kg")[3], 75.0);
  EXPECT_DOUBLE_EQ(participants.Numeric("completed_trials")[0], 12.0);

  // The wide per-participant means equal the recomputed study's, and feed the Friedman test as is.
  store::OpenOptions ro;
  ro.read_only = true;
  store::Database db(Db(), ro);
  const StudyMetrics study = ComputeStudy(&db, MetricsParams{});
  const CsvTable wide = CsvTable::Read((out / "participant_means" / "lateral_bow_cop_sup.csv").string());
  ASSERT_EQ(wide.names(), (std::vector<std::string>{"participant", "HOnly", "NoComp", "Comp"}));
  ASSERT_EQ(wide.num_rows(), 4);
  std::vector<std::vector<double>> columns;
  for (const char* c : {"HOnly", "NoComp", "Comp"}) {
    columns.push_back(wide.Numeric(c));
    for (int r = 0; r < 4; ++r) {
      EXPECT_NEAR(columns.back()[r],
                  study.means.at(model::Task::kLateralBow).at(kCopSup).at(wide.Cell(r, 0)).at(*model::ParseCondition(c)), 5e-7);
    }
  }
  // (StatsJson is what the report writes as stats.json; computed here so the test stands alone.)
  EXPECT_EQ(Friedman(columns).chi2,
            StatsJson(study, std::nullopt)["tasks"]["lateral_bow"]["cop_sup"]["friedman"]["chi2"].get<double>());
  const CsvTable all = CsvTable::Read((out / "participant_means.csv").string());
  EXPECT_EQ(all.num_columns(), 1 + 2 * 2 * 3);
  EXPECT_EQ(all.Cell(2, all.ColumnIndex("lateral_bow_cop_sup_NoComp")), wide.Cell(2, 2));

  // The data dictionary describes every column of every file written, with its unit.
  const CsvTable dictionary = CsvTable::Read((out / "data_dictionary.csv").string());
  ASSERT_EQ(dictionary.names(), (std::vector<std::string>{"file", "column", "unit", "description"}));
  auto described = [&](const std::string& file, const std::string& column) {
    for (int r = 0; r < dictionary.num_rows(); ++r) {
      if (dictionary.Cell(r, 0) == file && dictionary.Cell(r, 1) == column) return !dictionary.Cell(r, 3).empty();
    }
    return false;
  };
  for (const auto& c : metrics.names()) EXPECT_TRUE(described("metrics.csv", c)) << c;
  for (const auto& c : series.names()) EXPECT_TRUE(described("trials/<participant>_<task>_<condition>_rep<N>.csv", c)) << c;
  for (const auto& c : participants.names()) EXPECT_TRUE(described("participants.csv", c)) << c;
  for (const auto& c : all.names()) EXPECT_TRUE(described("participant_means.csv", c)) << c;
  for (const auto& c : wide.names()) EXPECT_TRUE(described("participant_means/lateral_bow_cop_sup.csv", c)) << c;
}

TEST(ReportSmallStudyTest, OneIncompleteParticipant) {
  // One participant with two of three conditions: no complete case, so every test has a reason,
  // the Shapiro-Wilk reasons stand in their own column and no empty post-hoc table is printed.
  StudyMetrics study;
  study.tasks = {model::Task::kFrontalBow};
  study.conditions = {model::Condition::kHOnly, model::Condition::kNoComp, model::Condition::kComp};
  study.participants = {"P01"};
  study.means[model::Task::kFrontalBow][kComSup]["P01"] = {{model::Condition::kHOnly, 0.03}, {model::Condition::kNoComp, 0.04}};
  study.means[model::Task::kFrontalBow][kCopSup]["P01"] = {{model::Condition::kHOnly, 0.02}, {model::Condition::kNoComp, 0.025}};
  slb::testing::ScratchDir dir;
  ReportSummary summary;
  summary.provenance = "test";
  std::vector<std::string> gnuplot;
  WriteReport(study, StatsJson(study, std::nullopt), summary, dir.path(), RenderOptions{}, &gnuplot);
  EXPECT_TRUE(gnuplot.empty()) << gnuplot.front();
  const std::string html = ReadBytes(dir.path() / "index.html");
  EXPECT_EQ(html.find("1 participants"), std::string::npos);
  EXPECT_NE(html.find("0 completed trials, 1 participant."), std::string::npos);
  EXPECT_NE(html.find("Left out of the tests (missing a condition): P01."), std::string::npos);
  EXPECT_NE(html.find("Friedman test not computed (0 participants with every condition): "), std::string::npos);
  EXPECT_EQ(html.find("<th>pair</th>"), std::string::npos);
  EXPECT_NE(html.find("No post-hoc comparison could be computed:"), std::string::npos);
  // condition | W | p | n | note: the reason is the note, n is a count.
  EXPECT_NE(html.find("<tr><td>HOnly</td><td>-</td><td>-</td><td>0</td><td>"), std::string::npos);
}

TEST(ReportErrorsTest, MissingAndForeignDatabasesAreRefused) {
  slb::testing::ScratchDir dir;
  ReportRequest request;
  request.db_path = (dir.path() / "missing.db").string();
  request.out_dir = dir.path() / "out";
  EXPECT_THROW(GenerateReport(request), Error);
  EXPECT_THROW(Reanalyze(request.db_path, MetricsParams{}), Error);
  EXPECT_FALSE(std::filesystem::exists(request.db_path));  // not created
  const auto text = dir.path() / "notes.txt";
  std::ofstream(text) << "this is not a database\n";
  request.db_path = text.string();
  EXPECT_THROW(GenerateReport(request), Error);
  EXPECT_THROW(ExportCsv(text.string(), dir.path() / "csv", std::nullopt), Error);
}

TEST(Base64Test, MatchesRfc4648Vectors) {
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(Base64(std::string("\xff\x00\x80", 3)), "/wCA");
}

}  // namespace
}  // namespace slb::analysis
