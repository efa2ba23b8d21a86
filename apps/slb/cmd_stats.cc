// `slb stats`: statistical tests on a wide CSV (rows = participants, columns = conditions):
// shapiro, friedman, wilcoxon, cohend. Parses options and prints; the work is
// analysis/report/csv_stats.h (conventions: analysis/stats/README.md).
#include <cstdio>

#include "analysis/report/csv_stats.h"
#include "command.h"
#include "common/options.h"

namespace slb::cli {
namespace {

constexpr const char* kUsage =
    "usage: slb stats <test> FILE [options]   (slb stats <test> --help for its options)\n\n"
    "FILE is a CSV with a header row of column names and one row per participant (a wide table, e.g.\n"
    "participant_means/<task>_<metric>.csv of slb export csv). Identifier and counter columns (trial_id,\n"
    "repetition, participant, ...) are refused unless --columns names the columns to test.\n"
    "tests:\n"
    "  shapiro   Shapiro-Wilk normality test (Royston AS R94, as R) of each numeric column\n"
    "  friedman  Friedman test with tie correction over the numeric columns; Kendall's W, 95 % CI\n"
    "  wilcoxon  Wilcoxon signed-rank test of two paired columns (R or SciPy conventions); r_rb, 95 % CI\n"
    "  cohend    Cohen's d for two paired columns: d_z, d_av and Hedges' g of d_av\n";

int Print(const analysis::CsvStatsResult& r, bool json) {
  if (!r.columns_note.empty()) std::fprintf(stderr, "slb stats: %s\n", r.columns_note.c_str());
  std::fputs(json ? (r.json.dump() + "\n").c_str() : r.text.c_str(), stdout);
  return 0;
}

// shapiro and friedman: FILE [--columns A,B,...] [--json].
int RunColumns(const std::vector<std::string>& args, analysis::CsvTest test, const char* name, const char* about) {
  std::vector<std::string> files;
  std::string columns;
  bool json = false;
  Options o(std::string("slb stats ") + name, "FILE [--columns A,B,...] [--json]", about);
  o.Positional("FILE", &files, "CSV file, one row per participant", 1, 1)
      .Value("columns", &columns, "A,B,...", "the columns to use (default: every numeric column)")
      .Flag("json", &json, "print JSON instead of text");
  if (!o.Parse(args)) return 0;
  analysis::CsvStatsRequest q;
  q.test = test;
  q.file = files.at(0);
  if (o.Given("columns")) q.columns = analysis::SplitColumnList(columns, "--columns");
  return Print(analysis::RunCsvStats(q), json);
}

// wilcoxon and cohend: FILE --a C1 --b C2 [--json].
int RunPaired(const std::vector<std::string>& args, analysis::CsvTest test, const char* name, const char* about) {
  std::vector<std::string> files;
  std::string convention = "r";
  bool json = false;
  analysis::CsvStatsRequest q;
  q.test = test;
  const bool wilcoxon = test == analysis::CsvTest::kWilcoxon;
  Options o(std::string("slb stats ") + name,
            std::string("FILE --a C1 --b C2 ") + (wilcoxon ? "[--convention r|scipy] " : "") + "[--json]", about);
  o.Positional("FILE", &files, "CSV file, one row per participant", 1, 1)
      .Value("a", &q.a, "C1", "first column").Required()
      .Value("b", &q.b, "C2", "second column").Required()
      .Flag("json", &json, "print JSON instead of text");
  if (wilcoxon) {
    o.Value("convention", &convention, "NAME",
            "r: R wilcox.test (exact if n < 50 without ties/zeros, else normal with continuity correction; V = W+); "
            "scipy: SciPy 1.10 (exact if n <= 50 without zeros; normal without correction; T = min(W+, W-))");
  }
  if (!o.Parse(args)) return 0;
  q.file = files.at(0);
  q.wilcoxon.convention = analysis::ParseWilcoxonConvention(convention);
  return Print(analysis::RunCsvStats(q), json);
}

int Run(const std::vector<std::string>& args) {
  using analysis::CsvTest;
  return RunSubcommands(
      args, "stats", kUsage,
      {{"shapiro",
        [](const auto& a) {
          return RunColumns(a, CsvTest::kShapiro, "shapiro", "Shapiro-Wilk normality test per column (as R shapiro.test).");
        }},
       {"friedman",
        [](const auto& a) {
          return RunColumns(a, CsvTest::kFriedman, "friedman",
                            "Friedman rank-sum test over the columns (conditions), tie-corrected, with Kendall's W.");
        }},
       {"wilcoxon",
        [](const auto& a) {
          return RunPaired(a, CsvTest::kWilcoxon, "wilcoxon", "Paired Wilcoxon signed-rank test of C1 - C2, two-sided.");
        }},
       {"cohend", [](const auto& a) {
          return RunPaired(a, CsvTest::kCohenD, "cohend", "Paired effect sizes of C1 - C2: d_z, d_av, Hedges' g.");
        }}});
}

const Registrar registrar({"stats", "statistics on a wide CSV: shapiro, friedman, wilcoxon, cohend", Run});

}  // namespace
}  // namespace slb::cli
