// End-to-end tests of `slb stats` and `slb filter`: run the built binary on temporary CSV files,
// parse the JSON / CSV it prints and check values (FACTS.md sections 3 and 4) and exit codes
// (0 success, 2 bad input with a message on stderr).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "analysis/io/csv.h"

namespace slb::analysis {
namespace {

namespace fs = std::filesystem;

struct SlbRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("slb_cli_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

  // Runs `slb <args>`; stdout captured, stderr to a file.
  SlbRun Slb(const std::string& args) const {
    const std::string err_path = (dir_ / "stderr.txt").string();
    const std::string cmd = std::string(SLB_BINARY_DIR) + "/apps/slb/slb " + args + " 2>" + err_path;
    SlbRun r;
    FILE* pipe = ::popen(cmd.c_str(), "r");
    EXPECT_NE(pipe, nullptr);
    if (pipe == nullptr) return r;
    std::array<char, 4096> buf;
    size_t got;
    while ((got = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), got);
    const int status = ::pclose(pipe);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream e(err_path);
    std::stringstream ss;
    ss << e.rdbuf();
    r.err = ss.str();
    return r;
  }

  static nlohmann::json Json(const SlbRun& r) {
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out);
  }

  std::string Reference() const {
    return Write("ref.csv",
                 "participant,c1,c2,c3\n"
                 "p1,12.1,14.3,15.2\np2,10.4,11.9,13.8\np3,11.8,11.2,14.1\np4,9.7,12.5,12.9\n"
                 "p5,13.2,14.8,13.9\np6,10.9,12.0,14.6\np7,12.6,13.1,15.8\np8,11.1,10.8,12.2\n"
                 "p9,10.2,12.9,13.5\np10,12.9,13.7,16.1\n");
  }

  fs::path dir_;
};

TEST_F(CliTest, ShapiroJson) {
  const nlohmann::json j = Json(Slb("stats shapiro " + Reference() + " --json"));
  ASSERT_EQ(j["results"].size(), 3u);  // the text column "participant" is skipped
  EXPECT_EQ(j["results"][0]["column"], "c1");
  EXPECT_EQ(j["results"][0]["n"], 10);
  EXPECT_NEAR(j["results"][0]["w"].get<double>(), 0.9533192484, 1e-10);
  EXPECT_NEAR(j["results"][0]["p"].get<double>(), 0.7078313155, 1e-9);
  const nlohmann::json one = Json(Slb("stats shapiro " + Reference() + " --columns c1 --json"));
  EXPECT_EQ(one["results"].size(), 1u);
  const SlbRun text = Slb("stats shapiro " + Reference());
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("W = 0.953319"), std::string::npos) << text.out;
}

TEST_F(CliTest, FriedmanJson) {
  const nlohmann::json j = Json(Slb("stats friedman " + Reference() + " --json"));
  EXPECT_EQ(j["n"], 10);
  EXPECT_EQ(j["k"], 3);
  EXPECT_EQ(j["df"], 2);
  EXPECT_NEAR(j["chi2"].get<double>(), 14.6, 1e-12);
  EXPECT_NEAR(j["p"].get<double>(), 6.75538775193844e-4, 1e-15);
  EXPECT_NEAR(j["kendall_w"].get<double>(), 0.73, 1e-13);
  // W's percentile-bootstrap CI (tested against the ideal bootstrap in rank_effect_size_test).
  ASSERT_TRUE(j["kendall_w_ci"].is_array());
  EXPECT_LT(j["kendall_w_ci"][0].get<double>(), 0.73);
  EXPECT_GE(j["kendall_w_ci"][1].get<double>(), 0.73);
  EXPECT_LE(j["kendall_w_ci"][1].get<double>(), 1.0);
  EXPECT_NE(j["kendall_w_ci_method"].get<std::string>().find("B = 2000"), std::string::npos);
  EXPECT_EQ(j.size(), 8u);
}

TEST_F(CliTest, WilcoxonJsonBothConventions) {
  const nlohmann::json j = Json(Slb("stats wilcoxon " + Reference() + " --a c1 --b c2 --json"));
  EXPECT_EQ(j["n"], 10);
  EXPECT_EQ(j["n_used"], 10);
  EXPECT_EQ(j["v"].get<double>(), 4.0);
  EXPECT_EQ(j["t"].get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(j["p"].get<double>(), 0.013671875);
  EXPECT_EQ(j["method"], "exact");
  EXPECT_EQ(j["zero_method"], "wilcox");
  EXPECT_EQ(j["correction"], false);
  // r_rb = (4 - 51) / 55 and effectsize's Fisher-z CI (rank_effect_size_test.cc has the derivation).
  EXPECT_NEAR(j["r_rb"].get<double>(), -0.8545454545454545, 1e-12);
  EXPECT_NEAR(j["r_rb_ci"][0].get<double>(), -0.9619941837206667, 1e-9);
  EXPECT_NEAR(j["r_rb_ci"][1].get<double>(), -0.5179561828249588, 1e-9);
  EXPECT_EQ(j.size(), 10u);

  const std::string ties = Write("ties.csv", "t1,t2\n1,2\n2,2\n3,5\n4,5\n5,7\n6,7\n7,9\n8,9\n9,12\n10,12\n");
  const nlohmann::json r = Json(Slb("stats wilcoxon " + ties + " --a t1 --b t2 --json"));
  EXPECT_EQ(r["method"], "normal");
  EXPECT_EQ(r["correction"], true);
  EXPECT_EQ(r["n_used"], 9);
  EXPECT_EQ(r["v"].get<double>(), 0.0);
  EXPECT_NEAR(r["p"].get<double>(), 0.0079709, 5e-8);
  const nlohmann::json s = Json(Slb("stats wilcoxon " + ties + " --a t1 --b t2 --convention scipy --json"));
  EXPECT_EQ(s["method"], "normal");
  EXPECT_EQ(s["correction"], false);
  EXPECT_NEAR(s["p"].get<double>(), 0.0066556, 5e-8);
}

TEST_F(CliTest, CohenDJson) {
  const nlohmann::json j = Json(Slb("stats cohend " + Reference() + " --a c2 --b c3 --json"));
  EXPECT_NEAR(j["d_z"].get<double>(), -1.206390950, 1e-9);
  EXPECT_NEAR(j["d_av"].get<double>(), -1.174588527, 1e-9);
  EXPECT_NEAR(j["hedges_g"].get<double>(), -1.124958026, 1e-9);
  EXPECT_EQ(j.size(), 3u);
}

TEST_F(CliTest, FilterMatchesFactsInBothPaddings) {
  std::ostringstream csv;
  csv << "time,x\n";
  csv.precision(17);
  for (int n = 0; n < 20; ++n)
    csv << n * 0.01 << "," << std::sin(2.0 * std::numbers::pi * n / 100.0) + (n % 3 == 0 ? 0.5 : 0.0) + 0.1 * n << "\n";
  const std::string file = Write("signal.csv", csv.str());
  const SlbRun m = Slb("filter " + file + " --fs 100 --cutoff 2 --keep time");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const CsvTable tm = CsvTable::Parse(m.out, "stdout");
  const std::vector<double> ym = tm.Numeric("x");
  ASSERT_EQ(ym.size(), 20u);
  EXPECT_NEAR(ym[0], 0.720834997584362, 1e-12);
  EXPECT_NEAR(ym[9], 1.50938615567389, 1e-12);
  EXPECT_NEAR(ym[19], 2.218771111521382, 1e-12);
  EXPECT_EQ(tm.Numeric("time")[7], 0.07);  // kept column copied as text
  const SlbRun s = Slb("filter " + file + " --fs 100 --cutoff 2 --pad scipy --order 1");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const std::vector<double> ys = CsvTable::Parse(s.out, "stdout").Numeric("x");
  EXPECT_NEAR(ys[0], 0.635401129780491, 1e-12);
  EXPECT_NEAR(ys[1], 0.718684593944075, 1e-12);
  EXPECT_NEAR(ys[19], 2.385753862475463, 1e-12);
}

TEST_F(CliTest, BadInputExitsWithTwoAndAMessage) {
  const std::string ref = Reference();
  struct Case {
    std::string args, message;
  };
  const std::string text_cell = Write("text.csv", "a,b\n1,2\n3,x\n4,5\n");
  const std::string ragged = Write("ragged.csv", "a,b\n1,2\n3\n4,5\n");
  const std::string gap = Write("gap.csv", "a,b\n1,2\n3,\n4,5\n");
  const std::string two_rows = Write("two.csv", "a,b\n1,2\n3,4\n");
  const std::string constant = Write("const.csv", "a,b\n1,2\n1,3\n1,5\n1,4\n");
  const std::string same = Write("same.csv", "a,b\n1,1\n2,2\n3,3\n");
  // A long table (metrics.csv-like): its id and counter columns are not conditions.
  const std::string ids = Write("ids.csv", "participant,trial_id,repetition,HOnly,NoComp\nP1,1,1,2.5,3.1\nP2,2,1,2.2,3.4\n"
                                           "P3,3,2,2.9,3.3\n");
  const std::vector<Case> cases = {
      {"stats shapiro " + text_cell + " --json", text_cell + ":3:2: column 'b': 'x' is not a finite number"},
      {"stats friedman " + ragged, ragged + ":3:2: row has 1 fields but the header has 2"},
      {"stats wilcoxon " + gap + " --a a --b b", gap + ":3:2: column 'b': empty cell"},
      {"stats shapiro " + two_rows, "needs at least 3"},
      {"stats shapiro " + constant + " --columns a", "all values are identical"},
      {"stats friedman " + ids, ids + ": columns trial_id, repetition look like identifiers or counters"},
      {"stats shapiro " + ids, "--columns HOnly,NoComp"},
      {"stats friedman " + ref + " --columns c1,,c2", "an empty column name"},
      {"stats wilcoxon " + same + " --a a --b b", "differences are zero"},
      {"stats friedman " + same, "all values identical"},
      {"stats cohend " + ref + " --a c1 --b c9", "no column named 'c9'"},
      {"stats cohend " + ref + " --a c1", "missing --b"},
      {"stats wilcoxon " + ref + " --a c1 --b c2 --convention python", "expected r or scipy"},
      {"stats anova " + ref, "unknown sub-command 'anova'"},
      {"stats shapiro /nonexistent/x.csv", "cannot open"},
      {"filter " + two_rows + " --fs 100 --cutoff 2", "needs at least 4"},
      {"filter " + text_cell + " --fs 100 --cutoff 70", "Nyquist"},
      {"filter " + text_cell + " --fs 100 --cutoff 2 --pad octave", "--pad: 'octave' is not one of matlab, scipy"},
      {"filter " + text_cell + " --cutoff 2", "--fs"},
  };
  for (const Case& c : cases) {
    const SlbRun r = Slb(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\nstderr: " << r.err;
  }
}

// Issue 9 item 8: a condition column that is all NaN, or written with decimal commas, used to be
// taken for a label column and dropped (Friedman with k = 2 instead of 3, exit 0). It is refused,
// naming the cell; label columns are still skipped, and the columns used are said on stderr.
TEST_F(CliTest, ADataColumnIsNeverDroppedSilently) {
  const std::string nan = Write("nan.csv", "participant,c1,c2,c3\np1,1,2,NaN\np2,2,3,NaN\np3,3,1,NaN\n");
  const std::string comma =
      Write("comma.csv", "participant,c1,c2,c3\np1,1.5,2.5,\"3,5\"\np2,2.5,1.5,\"1,5\"\np3,3.5,2.5,\"4,5\"\n");
  for (const std::string test : {"friedman", "shapiro"}) {
    const SlbRun r = Slb("stats " + test + " " + nan + " --json");
    EXPECT_EQ(r.exit_code, 2) << test << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find(nan + ":2:4: column 'c3': 'NaN' is not a finite number (NaN and Inf are not data"),
              std::string::npos)
        << r.err;
    const SlbRun c = Slb("stats " + test + " " + comma);
    EXPECT_EQ(c.exit_code, 2) << test << "\n" << c.out << c.err;
    EXPECT_NE(c.err.find(comma + ":2:4: column 'c3': '3,5' is not a finite number (a decimal comma?"),
              std::string::npos)
        << c.err;
  }
  const std::string series = Write("series.csv", "label,x,y\na,1,NaN\nb,2,NaN\nc,3,NaN\nd,4,NaN\ne,5,NaN\nf,6,NaN\n");
  const SlbRun f = Slb("filter " + series + " --fs 100 --cutoff 2 --order 1");
  EXPECT_EQ(f.exit_code, 2) << f.out << f.err;
  EXPECT_NE(f.err.find(series + ":2:3: column 'y': 'NaN'"), std::string::npos) << f.err;
  // The reference data: three columns used, the participant labels skipped, and both said.
  const SlbRun ok = Slb("stats friedman " + Reference() + " --json");
  EXPECT_EQ(Json(ok)["k"], 3);
  EXPECT_NE(ok.err.find("ref.csv: columns used: c1, c2, c3; label column skipped: participant"), std::string::npos)
      << ok.err;
}

TEST_F(CliTest, HelpOnEveryCommand) {
  for (const std::string args : {"stats --help", "stats shapiro --help", "stats friedman --help",
                                 "stats wilcoxon --help", "stats cohend --help", "filter --help"}) {
    const SlbRun r = Slb(args);
    EXPECT_EQ(r.exit_code, 0) << args;
    EXPECT_NE(r.out.find("slb"), std::string::npos) << args;
  }
  EXPECT_EQ(Slb("stats").exit_code, 2);
  // A sub-command's --help is its own page (its options), not the group's usage.
  const SlbRun sub = Slb("stats wilcoxon --help");
  EXPECT_NE(sub.out.find("usage: slb stats wilcoxon"), std::string::npos) << sub.out;
  EXPECT_NE(sub.out.find("--convention"), std::string::npos) << sub.out;
  // No arguments is an error: the usage goes to stderr, stdout stays empty.
  const SlbRun none = Slb("stats");
  EXPECT_TRUE(none.out.empty()) << none.out;
  EXPECT_NE(none.err.find("usage: slb stats"), std::string::npos) << none.err;
}

}  // namespace
}  // namespace slb::analysis
