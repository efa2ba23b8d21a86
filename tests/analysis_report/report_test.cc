// The report of a synthetic study: every output file exists and is what it claims (PNG magic,
// SVG root element, self-contained HTML), stats.json equals the statistics of the recomputed
// metrics, analyses are stored and reused as documented, the CSV export round-trips.
#include "analysis/report/report.h"

#include <fstream>
#include <cctype>
#include <sstream>

#include <gtest/gtest.h>

#include "analysis/io/csv.h"
#include "analysis/metrics/analysis_store.h"
#include "analysis/metrics/study_stats.h"
#include "common/error.h"
#include "tests/analysis_report/report_fixture.h"

namespace slb::analysis {
namespace {

std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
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
  EXPECT_EQ(s.figures, 2 * (3 + 3));
  for (const char* f : {"index.html", "report.md", "stats.json"}) {
    EXPECT_GT(std::filesystem::file_size(request.out_dir / f), 100u) << f;
  }
  int pngs = 0, svgs = 0;
  for (const auto& e : std::filesystem::directory_iterator(request.out_dir / "figures")) {
    const std::string text = Slurp(e.path());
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
  EXPECT_EQ(pngs, 12);
  EXPECT_EQ(svgs, 12);
  for (const char* name : {"frontal_bow_com_sup_HOnly", "frontal_bow_com_sup_means", "frontal_bow_grf",
                           "lateral_bow_cop_sup_means", "lateral_bow_com_sup_Comp"}) {
    EXPECT_TRUE(std::filesystem::exists(request.out_dir / "figures" / (std::string(name) + ".png"))) << name;
  }
  // index.html: every src/href is a data: URI, and every figure is embedded.
  const std::string html = Slurp(request.out_dir / "index.html");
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
  EXPECT_EQ(embedded, 12);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_NE(html.find("Friedman"), std::string::npos);
  // report.md links the figures it ships.
  const std::string md = Slurp(request.out_dir / "report.md");
  EXPECT_NE(md.find("](figures/frontal_bow_grf.png)"), std::string::npos);
  EXPECT_NE(md.find("prediction ellipse"), std::string::npos);

  // stats.json = the statistics of the recomputed study.
  const nlohmann::json j = nlohmann::json::parse(Slurp(request.out_dir / "stats.json"));
  store::OpenOptions ro;
  ro.read_only = true;
  store::Database db(Db(), ro);
  const StudyMetrics study = ComputeStudy(&db, MetricsParams{});
  EXPECT_EQ(j, nlohmann::json::parse(StatsJson(study, 1).dump()));
  for (const char* task : {"frontal_bow", "lateral_bow"}) {
    for (const char* metric : {"com_sup", "cop_sup"}) {
      const nlohmann::json& m = j["tasks"][task][metric];
      for (const char* key : {"means", "friedman", "posthoc", "shapiro"}) ASSERT_TRUE(m.contains(key)) << key;
      const auto& means = study.means.at(task).at(metric);
      std::vector<std::vector<double>> columns(3);
      for (const auto& [pid, by_condition] : means) {
        for (int c = 0; c < 3; ++c) {
          const std::string cond = study.conditions[c];
          EXPECT_DOUBLE_EQ(m["means"][pid][cond].get<double>(), by_condition.at(cond));
          columns[c].push_back(by_condition.at(cond));
        }
      }
      const FriedmanResult f = Friedman(columns);
      EXPECT_DOUBLE_EQ(m["friedman"]["chi2"].get<double>(), f.chi2);
      EXPECT_DOUBLE_EQ(m["friedman"]["kendall_w"].get<double>(), f.kendall_w);
      const WilcoxonResult w = WilcoxonSignedRank(columns[0], columns[2]);
      EXPECT_EQ(m["posthoc"][1]["a"], "HOnly");
      EXPECT_EQ(m["posthoc"][1]["b"], "Comp");
      EXPECT_DOUBLE_EQ(m["posthoc"][1]["p"].get<double>(), w.p);
      EXPECT_DOUBLE_EQ(m["posthoc"][1]["d_z"].get<double>(), CohenDPaired(columns[0], columns[2]).d_z);
      EXPECT_DOUBLE_EQ(m["shapiro"]["Comp"]["w"].get<double>(), ShapiroWilk(columns[2]).w);
    }
  }
  EXPECT_FALSE(j["conventions"]["wilcoxon"].get<std::string>().empty());
  EXPECT_FALSE(j["conventions"]["ellipse"].get<std::string>().empty());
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
  const nlohmann::json j = nlohmann::json::parse(Slurp(request.out_dir / "stats.json"));
  EXPECT_EQ(j["parameters"]["cutoff_hz"], 5.0);
  EXPECT_EQ(j["parameters"]["pad"], "scipy");
  EXPECT_EQ(j["analysis_id"], id);
  request.analysis_id = 999;
  EXPECT_THROW(GenerateReport(request), Error);
}

TEST_F(ReportTest, CsvExportHasEveryTrialAndItsSeries) {
  const auto out = dir_->path() / "csv";
  const int n = ExportCsv(Db(), out, std::nullopt);
  EXPECT_EQ(n, 48);
  const CsvTable metrics = CsvTable::Read((out / "metrics.csv").string());
  EXPECT_EQ(metrics.num_rows(), 48);
  for (const char* c : {"participant", "task", "condition", "repetition", "com_sup_mean_m", "cop_sup_mean_m"}) {
    EXPECT_TRUE(metrics.HasColumn(c)) << c;
  }
  const std::string first = metrics.Cell(0, metrics.ColumnIndex("series_file"));
  const CsvTable series = CsvTable::Read((out / first).string());
  EXPECT_EQ(series.num_rows(), 120);
  const std::vector<double> d = series.Numeric("com_sup_m");
  double mean = 0.0;
  for (double v : d) mean += v / d.size();
  EXPECT_NEAR(mean, metrics.Numeric("com_sup_mean_m")[0], 1e-12);
  EXPECT_NEAR(series.Numeric("t_s")[1] - series.Numeric("t_s")[0], 0.01, 1e-12);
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
