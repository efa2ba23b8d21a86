// End-to-end: a small simulated study (2 participants x the short demo protocol, 3 trials each) is
// exported with `slb export bids` and judged by the BIDS validator (npm bids-validator 1.15.0,
// pinned in tests/tools/bids, installed by scripts/setup-tools): zero errors and no MISSING_SESSION;
// and a visit with a redo, a quit and a resume exported as one session without the superseded attempt. The
// validator must be able to fail here: a copy of the dataset with TaskName removed from one sidecar must give
// an error. The exported values are checked against the database: as many motion.tsv rows as stored mocap
// frames, and a marker coordinate read back equal.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "analysis/io/csv.h"
#include "store/database.h"
#include "store/sample_io.h"
#include "tests/support/subprocess.h"
#include "tests/support/test_files.h"

namespace slb::analysis {
namespace {

namespace fs = std::filesystem;
using slb::testing::RunCommand;

const std::string kSlb = std::string(SLB_BINARY_DIR) + "/apps/slb/slb";

class BidsValidatorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("slb_bids_validator_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const auto sim = RunCommand(kSlb + " simulate-study --participants 2 --seed 5 --db " + Db() +
                                " --protocol " + SLB_TEST_PROTOCOLS_DIR + "/short_demo.toml");
    ASSERT_EQ(sim.exit_code, 0) << sim.out;
    const auto exp = RunCommand(kSlb + " export bids --db " + Db() + " --out " + Out().string());
    ASSERT_EQ(exp.exit_code, 0) << exp.out;
    export_out_ = exp.out;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string Db() { return (dir_ / "study.db").string(); }
  static fs::path Out() { return dir_ / "bids"; }

  // Runs the validator on `dataset`; fails the test (never skips) when it is not installed.
  static nlohmann::json Validate(const fs::path& dataset) {
    if (!fs::exists(SLB_BIDS_VALIDATOR)) {
      ADD_FAILURE() << "the BIDS validator is not installed at " << SLB_BIDS_VALIDATOR << ": run "
                    << SLB_SETUP_TOOLS << " (scripts/test does)";
      return nullptr;
    }
    const std::string json_path = (dir_ / "validator.json").string();
    // stdout (the JSON) to the file; node's warnings on stderr go to the captured output.
    const auto r = RunCommand("(" + std::string(SLB_BIDS_VALIDATOR) + " " + dataset.string() + " --json > " +
                              json_path + ")");
    std::ifstream in(json_path);
    std::stringstream ss;
    ss << in.rdbuf();
    try {
      return nlohmann::json::parse(ss.str());
    } catch (const std::exception& e) {
      ADD_FAILURE() << "validator output is not JSON (exit " << r.exit_code << "): " << r.out
                    << ss.str().substr(0, 2000);
      return nullptr;
    }
  }
  static std::string Describe(const nlohmann::json& issues) {
    std::string s;
    for (const auto& i : issues) {
      s += i.value("key", "?") + ": " + i.value("reason", "") + "\n";
      for (const auto& f : i["files"]) {
        if (f.contains("file") && f["file"].is_object())
          s += "  " + f["file"].value("relativePath", "") + "\n";
        if (f.contains("evidence") && f["evidence"].is_string())
          s += "  " + f["evidence"].get<std::string>().substr(0, 300) + "\n";
      }
    }
    return s;
  }

  static fs::path dir_;
  static std::string export_out_;
};

fs::path BidsValidatorTest::dir_;
std::string BidsValidatorTest::export_out_;

TEST_F(BidsValidatorTest, ExportPassesTheValidatorWithZeroErrors) {
  EXPECT_NE(export_out_.find("exported 2 participants, 2 sessions, 6 trials"), std::string::npos)
      << export_out_;
  const nlohmann::json v = Validate(Out());
  ASSERT_FALSE(v.is_null());
  ASSERT_TRUE(v.contains("issues")) << v.dump().substr(0, 2000);
  EXPECT_TRUE(v["issues"]["errors"].empty()) << Describe(v["issues"]["errors"]);
  // Each subject's one visit is ses-1 (the database's session ids, 1 and 2, gave MISSING_SESSION).
  for (const auto& w : v["issues"]["warnings"])
    EXPECT_NE(w.value("key", ""), "MISSING_SESSION") << Describe({w});
  // The validator saw our motion files (its summary lists the datatypes and tasks).
  EXPECT_NE(v["summary"].dump().find("motion"), std::string::npos) << v["summary"].dump();
  EXPECT_NE(v["summary"]["tasks"].dump().find("frontal_bow"), std::string::npos) << v["summary"].dump();
  EXPECT_EQ(v["summary"]["subjects"].size(), 2u) << v["summary"].dump();
}

TEST_F(BidsValidatorTest, TheValidatorCatchesABrokenSidecar) {
  const fs::path broken = dir_ / "broken";
  fs::copy(Out(), broken, fs::copy_options::recursive);
  fs::path sidecar;
  for (const auto& e : fs::recursive_directory_iterator(broken))
    if (e.path().string().ends_with("tracksys-mocap_acq-comp_run-1_motion.json")) sidecar = e.path();
  ASSERT_FALSE(sidecar.empty());
  std::ifstream in(sidecar);
  nlohmann::json j = nlohmann::json::parse(in);
  in.close();
  j.erase("TaskName");  // REQUIRED
  std::ofstream(sidecar) << j.dump(2);
  const nlohmann::json v = Validate(broken);
  ASSERT_FALSE(v.is_null());
  EXPECT_FALSE(v["issues"]["errors"].empty()) << "the validator accepted a motion.json without TaskName";
}

TEST_F(BidsValidatorTest, ExportedMocapEqualsTheDatabase) {
  store::OpenOptions ro;
  ro.read_only = true;
  store::Database db(Db(), ro);
  const std::vector<store::Session> sessions = db.ListSessions("sim01");
  ASSERT_EQ(sessions.size(), 1u);
  const std::vector<store::Trial> trials = db.ListTrials(sessions[0].id);
  ASSERT_EQ(trials.size(), 3u);
  const store::Trial& t = trials[0];  // HOnly, run 1
  const auto frames = store::ReadMocapFrames(&db, t.id);
  ASSERT_FALSE(frames.empty());
  const fs::path stem = Out() / "sub-sim01" / "ses-1" / "motion" /
                        "sub-sim01_ses-1_task-frontalbow_tracksys-mocap_acq-honly_run-1";
  // Headerless data: prepend the channel names and read it as a TSV table.
  const CsvTable channels = CsvTable::Read(stem.string() + "_channels.tsv");
  std::string header;
  for (int r = 0; r < channels.num_rows(); ++r) header += (r ? "\t" : "") + channels.Cell(r, 0);
  std::ifstream in(stem.string() + "_motion.tsv");
  std::stringstream ss;
  ss << header << "\n" << in.rdbuf();
  const CsvTable data = CsvTable::Parse(ss.str(), "motion.tsv", '\t');
  ASSERT_EQ(data.num_rows(), static_cast<int>(frames.size()));
  const store::MarkerPosition& m = frames[10].markers[0];
  ASSERT_FALSE(m.occluded);
  EXPECT_EQ(data.Cell(10, data.ColumnIndex(m.name + "_y")), FormatNumber(m.position_m[1]));
  double latency = 0;
  ASSERT_TRUE(ParseNumber(data.Cell(10, data.num_columns() - 1), &latency));
  EXPECT_NEAR(latency, 1e-6 * static_cast<double>(frames[10].utime - frames[0].utime), 1e-12);
}

// Issue 25 item 9: one visit with a redo, a quit and a resume (two session rows) is one BIDS
// session, ses-1, for every subject (no MISSING_SESSION); the superseded attempt is left out and
// its replacement is run 1; no absolute path in the dataset; 0 errors from the validator.
TEST_F(BidsValidatorTest, AResumedVisitWithARedoIsOneSessionAndValidates) {
  const fs::path dir = dir_ / "resumed";
  fs::create_directories(dir);
  const std::string db = (dir / "visit.db").string();
  const std::string protocol = std::string(SLB_TEST_PROTOCOLS_DIR) + "/short_demo.toml";
  ASSERT_EQ(
      RunCommand(kSlb + " participant add --db " + db + " --id P01 --height 1.74 --mass 73.7").exit_code, 0);
  // Trial 1, trial 2, r + y (redo trial 2: back at the prompt with it), Enter (trial 2 again), quit.
  const auto first = RunCommand("printf '\\n\\nr\\ny\\n\\nq\\n' | " + kSlb + " session run --db " + db +
                                " --participant P01 --protocol " + protocol + " --fast");
  ASSERT_EQ(first.exit_code, 0) << first.out;
  const auto resume = RunCommand(kSlb + " session run --db " + db + " --participant P01 --protocol " +
                                 protocol + " --fast --yes");
  ASSERT_EQ(resume.exit_code, 0) << resume.out;
  {
    store::OpenOptions ro;
    ro.read_only = true;
    store::Database check(db, ro);
    ASSERT_EQ(check.ListSessions("P01").size(), 2u);
  }
  const fs::path out = dir / "bids";
  const auto exp = RunCommand(kSlb + " export bids --db " + db + " --out " + out.string());
  ASSERT_EQ(exp.exit_code, 0) << exp.out;
  EXPECT_NE(exp.out.find("superseded by a redo, not exported"), std::string::npos) << exp.out;
  std::vector<std::string> sessions;
  for (const auto& e : fs::directory_iterator(out / "sub-P01"))
    sessions.push_back(e.path().filename().string());
  EXPECT_EQ(sessions, std::vector<std::string>{"ses-1"});
  const CsvTable scans = CsvTable::Read((out / "sub-P01" / "ses-1" / "sub-P01_ses-1_scans.tsv").string());
  std::set<std::string> trials, attempts;
  for (int r = 0; r < scans.num_rows(); ++r) {
    trials.insert(scans.Cell(r, scans.ColumnIndex("trial_id")));
    EXPECT_EQ(scans.Cell(r, scans.ColumnIndex("status")), "completed");
    EXPECT_NE(scans.Cell(r, scans.ColumnIndex("filename")).find("_run-1_"), std::string::npos)
        << scans.Cell(r, 0);
    if (scans.Cell(r, scans.ColumnIndex("filename")).find("acq-nocomp") != std::string::npos)
      attempts.insert(scans.Cell(r, scans.ColumnIndex("attempt")));
  }
  EXPECT_EQ(trials.size(), 3u) << "the three protocol trials, the superseded attempt left out";
  EXPECT_EQ(attempts, std::set<std::string>{"2"}) << "trial 2 (NoComp) as its redo";
  for (const char* file : {"dataset_description.json", "README"}) {
    const std::string text = slb::testutil::ReadBytes(out / file);
    EXPECT_EQ(text.find(dir.string()), std::string::npos) << file << " holds an absolute path";
    EXPECT_NE(text.find("visit.db"), std::string::npos) << file;
  }
  const nlohmann::json v = Validate(out);
  ASSERT_FALSE(v.is_null());
  EXPECT_TRUE(v["issues"]["errors"].empty()) << Describe(v["issues"]["errors"]);
  for (const auto& w : v["issues"]["warnings"])
    EXPECT_NE(w.value("key", ""), "MISSING_SESSION") << Describe({w});
}

}  // namespace
}  // namespace slb::analysis
