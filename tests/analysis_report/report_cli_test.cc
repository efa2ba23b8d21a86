// The `slb report`, `slb reanalyze` and `slb export csv` commands on the built binary: exit codes
// on bad input (missing database, not a database, bad parameters), a new analysis id per
// reanalyze, the report's files.
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>
#include <sqlite3.h>

#include "analysis/io/csv.h"
#include "tests/support/small_disk.h"
#include "tests/support/test_files.h"
#include "tests/analysis_report/report_fixture.h"

namespace {

struct Result {
  int code{-1};
  std::string out;  // stdout and stderr
};

Result RunSlb(const std::string& args) {
  const std::string cmd = std::string(SLB_CLI_PATH) + " " + args + " 2>&1";
  Result r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) r.out += buf.data();
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class ReportCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new slb::testing::ScratchDir();
    slb::testing::WriteSmallStudy(Db(), 3, 80, 1);
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string Db() { return (dir_->path() / "study.db").string(); }
  static std::string Path(const char* name) { return (dir_->path() / name).string(); }
  static slb::testing::ScratchDir* dir_;
};
slb::testing::ScratchDir* ReportCliTest::dir_ = nullptr;

TEST_F(ReportCliTest, BadInputGivesExitCode2AndAMessage) {
  Result r = RunSlb("report --db " + Path("missing.db") + " --out " + Path("out"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("missing.db"), std::string::npos) << r.out;
  std::ofstream(Path("text.db")) << "hello\n";
  r = RunSlb("report --db " + Path("text.db") + " --out " + Path("out"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("text.db"), std::string::npos) << r.out;
  r = RunSlb("reanalyze --db " + Path("missing.db"));
  EXPECT_EQ(r.code, 2) << r.out;
  r = RunSlb("reanalyze --db " + Db() + " --order 0");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("order"), std::string::npos) << r.out;
  r = RunSlb("reanalyze --db " + Db() + " --pad octave");
  EXPECT_EQ(r.code, 2) << r.out;
  r = RunSlb("reanalyze --db " + Db() + " --cutoff 80");  // above Nyquist of 100 Hz data
  EXPECT_EQ(r.code, 2) << r.out;
  r = RunSlb("report --db " + Db());
  EXPECT_EQ(r.code, 2) << r.out;
  r = RunSlb("report --db " + Db() + " --out " + Path("out") + " --analysis abc");
  EXPECT_EQ(r.code, 2) << r.out;
  r = RunSlb("export xml --db " + Db() + " --out " + Path("x"));
  EXPECT_EQ(r.code, 2) << r.out;
  r = RunSlb("export csv --db " + Path("text.db") + " --out " + Path("x"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_FALSE(std::filesystem::exists(Path("missing.db")));
}

TEST_F(ReportCliTest, ReportReanalyzeExport) {
  Result r = RunSlb("report --db " + Db() + " --out " + Path("rep"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(std::filesystem::exists(Path("rep/index.html")));
  EXPECT_TRUE(std::filesystem::exists(Path("rep/stats.json")));
  EXPECT_TRUE(std::filesystem::exists(Path("rep/figures/frontal_bow_fig3.svg")));
  // Nothing from gnuplot on a 3-participant study (no "empty y range" warnings, no notes).
  EXPECT_EQ(r.out.find("gnuplot"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("range"), std::string::npos) << r.out;
  r = RunSlb("reanalyze --db " + Db() + " --cutoff 3 --order 2 --pad scipy");
  ASSERT_EQ(r.code, 0) << r.out;
  const int first = std::stoi(r.out);
  r = RunSlb("reanalyze --db " + Db());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(std::stoi(r.out), first + 1);
  r = RunSlb("report --db " + Db() + " --out " + Path("rep2") + " --analysis " + std::to_string(first));
  ASSERT_EQ(r.code, 0) << r.out;
  r = RunSlb("report --db " + Db() + " --out " + Path("rep3") + " --analysis 99");
  EXPECT_EQ(r.code, 2) << r.out;
  r = RunSlb("export csv --db " + Db() + " --out " + Path("csv"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(std::filesystem::exists(Path("csv/metrics.csv")));
  // metrics.csv is a long table (one row per trial): `slb stats` refuses its id-like columns...
  r = RunSlb("stats friedman " + Path("csv/metrics.csv"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("metrics.csv"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("repetition, attempt, trial_id"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--columns"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("chi2"), std::string::npos) << r.out;
  r = RunSlb("stats shapiro " + Path("csv/metrics.csv"));
  EXPECT_EQ(r.code, 2) << r.out;
  // ...unless --columns names the columns; the wide per-participant file works as it is.
  r = RunSlb("stats shapiro " + Path("csv/metrics.csv") + " --columns com_sup_mean_m --json");
  EXPECT_EQ(r.code, 0) << r.out;
  r = RunSlb("stats friedman " + Path("csv/participant_means/frontal_bow_com_sup.csv") + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("\"n\":3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"k\":3"), std::string::npos) << r.out;
  r = RunSlb("report --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--analysis"), std::string::npos);
}

// Runs `sql` on `path` through SQLite's own API, as another tool (or damage) would.
void RawExec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
  char* message = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message), SQLITE_OK) << (message ? message : "");
  sqlite3_free(message);
  sqlite3_close(db);
}

// Issue 22 finding 3 at the tools: 3 s of one trial's mocap deleted behind slbalance's back. Before,
// report, reanalyze and the exports exited 0 with changed results. Now every reader of that trial
// exits 2 naming the trial and the stream; --leave-out-damaged leaves it out and lists it (and then
// stores no analysis); store verify finds it; store recover copies every other trial into a new file
// that verifies whole and reports as before without the damaged trial.
TEST_F(ReportCliTest, ADamagedTrialIsRefusedByEveryReaderOrLeftOutAndListed) {
  const std::string db = Path("damaged.db");
  slb::testing::WriteSmallStudy(db, 3, 80, 1);
  constexpr int kTrial = 5;  // a completed trial of P01 (ids 1-18: 3 participants x 2 tasks x 3 conditions)
  const std::string where = "trial " + std::to_string(kTrial) + ", stream mocap_samples";
  RawExec(db, "DELETE FROM mocap_samples WHERE trial_id = " + std::to_string(kTrial) +
                  " AND utime >= (SELECT min(utime) + 300000 FROM mocap_samples WHERE trial_id = " +
                  std::to_string(kTrial) + ")");
  Result r = RunSlb("store verify --db " + db);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(where), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 damaged"), std::string::npos) << r.out;
  r = RunSlb("store verify --db " + db + " --full --json");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("\"integrity_check\": [\n    \"ok\""), std::string::npos) << r.out;  // SQLite sees no damage
  EXPECT_NE(r.out.find("\"whole\": false"), std::string::npos) << r.out;

  for (const std::string& cmd : {"report --db " + db + " --out " + Path("damaged_rep"), "reanalyze --db " + db,
                                 "export csv --db " + db + " --out " + Path("damaged_csv"),
                                 "export bids --db " + db + " --out " + Path("damaged_bids"),
                                 "export c3d --db " + db + " --trial " + std::to_string(kTrial) + " --out " +
                                     Path("damaged.c3d")}) {
    r = RunSlb(cmd);
    EXPECT_EQ(r.code, 2) << cmd << "\n" << r.out;
    EXPECT_NE(r.out.find(where), std::string::npos) << cmd << "\n" << r.out;
  }
  // The CSV export writes trial by trial (trials 1-4 come before the damaged one): what it wrote,
  // and the folder it made, are removed again.
  EXPECT_FALSE(std::filesystem::exists(Path("damaged_csv"))) << "a failed export leaves no half export";
  EXPECT_EQ(RunSlb("reanalyze --db " + db).code, 2);
  r = RunSlb("report --db " + db + " --out " + Path("damaged_rep2") + " --leave-out-damaged");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("left out: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(where), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("not stored"), std::string::npos) << r.out;  // no analysis into a failing file
  // The study-wide exports the same way: every other trial exported, the damaged one named.
  r = RunSlb("export csv --db " + db + " --out " + Path("damaged_csv2") + " --leave-out-damaged");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("left out: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(where), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("exported 17 trials"), std::string::npos) << r.out;  // 18 completed, one damaged
  EXPECT_EQ(slb::analysis::CsvTable::Read(Path("damaged_csv2") + "/metrics.csv").num_rows(), 17);
  r = RunSlb("export bids --db " + db + " --out " + Path("damaged_bids2") + " --leave-out-damaged");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("trial " + std::to_string(kTrial) + ": left out"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(where), std::string::npos) << r.out;

  const std::string fresh = Path("recovered.db");
  r = RunSlb("store recover --db " + db + " --out " + fresh);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("1 left behind"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(where), std::string::npos) << r.out;
  r = RunSlb("store verify --db " + fresh + " --full");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("0 damaged"), std::string::npos) << r.out;
  r = RunSlb("report --db " + fresh + " --out " + Path("recovered_rep"));
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(RunSlb("store recover --db " + db + " --out " + fresh).code, 2);  // never over an existing file
}

// Issue 22: a subfolder of the output folder planted as a link (figures, trials -> elsewhere) is
// refused with the link named, exit 2, and nothing is written where it points.
TEST_F(ReportCliTest, ALinkedSubfolderInsideOutIsRefusedAndItsTargetUntouched) {
  const std::filesystem::path elsewhere = Path("elsewhere");
  std::filesystem::create_directories(elsewhere);
  std::filesystem::create_directories(Path("linked_rep"));
  std::filesystem::create_symlink(elsewhere, std::filesystem::path(Path("linked_rep")) / "figures");
  Result r = RunSlb("report --db " + Db() + " --out " + Path("linked_rep"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("figures: is a symbolic link inside the output folder"), std::string::npos) << r.out;
  std::filesystem::create_directories(Path("linked_csv"));
  std::filesystem::create_symlink(elsewhere, std::filesystem::path(Path("linked_csv")) / "trials");
  r = RunSlb("export csv --db " + Db() + " --out " + Path("linked_csv"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("trials: is a symbolic link inside the output folder"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::is_empty(elsewhere));
}

// Issue 22 finding 9: a disk that fills during `slb report` left 0-byte figures and said "is gnuplot
// installed?". On a tmpfs with room for stats.json and little more (a mount namespace of its own,
// `unshare -m`, so nothing is mounted outside this test): exit 3, "disk full", and no figure and no
// 0-byte file left in the output folder.
TEST_F(ReportCliTest, ADiskThatFillsDuringTheFiguresSaysDiskFullAndLeavesNoFigure) {
  if (!slb::testing::SmallDiskPossible()) GTEST_SKIP() << "needs root and unshare -m";
  Result r = RunSlb("report --db " + Db() + " --out " + Path("full_sizes"));
  ASSERT_EQ(r.code, 0) << r.out;
  const auto stats = std::filesystem::file_size(std::filesystem::path(Path("full_sizes")) / "stats.json");
  const auto room_kib = (stats + 4095) / 4096 * 4 + 16;  // stats.json's pages and 16 KiB: not the figures
  const std::string mnt = Path("full_mnt"), seen = Path("full_seen");
  std::filesystem::create_directories(mnt);
  std::filesystem::create_directories(seen);
  ASSERT_EQ(slb::testing::RunOnSmallDisk(
                mnt, static_cast<long>(room_kib),
                std::string(SLB_CLI_PATH) + " report --db " + Db() + " --out " + mnt + "/rep > " + seen +
                    "/out.txt 2>&1; echo \\$? > " + seen + "/rc; find " + mnt + "/rep -type f -size 0 > " + seen +
                    "/empty; find " + mnt + "/rep/figures -name '*.png' -o -name '*.svg' > " + seen +
                    "/figures 2>/dev/null; true"),
            0);
  auto read = [&](const char* name) { return slb::testutil::ReadBytes(seen + "/" + name); };
  const std::string out = read("out.txt");
  EXPECT_EQ(read("rc"), "3\n") << out;
  EXPECT_NE(out.find("disk full"), std::string::npos) << out;
  EXPECT_EQ(out.find("is gnuplot"), std::string::npos) << out;
  EXPECT_EQ(read("empty"), "") << "0-byte files left";
  EXPECT_EQ(read("figures"), "") << "figures left that may be cut short";
}

}  // namespace
