// End-to-end tests of `slb sway`: the built binary on a CSV in cm and a TSV (values against the
// SciPy references of sway_test.cc), on a trial written into a database through the store (a CoP
// circle of known path length and area, from two plates' forces and moments), and its errors
// (exit 2 with the file, column or trial named).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "analysis/io/csv.h"
#include "analysis/stats/ellipse.h"
#include "model/study.h"
#include "reference_data.h"
#include "store/database.h"
#include "store/sample_io.h"
#include "store/sample_io.h"
#include "tests/support/subprocess.h"

namespace slb::analysis {
namespace {

namespace fs = std::filesystem;
using slb::testing::RunCommand;

class SwayCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("slb_sway_cli_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string Slb(const std::string& args) {
    return std::string(SLB_BINARY_DIR) + "/apps/slb/slb sway " + args;
  }

  std::string WriteSignals(const std::string& name, char sep, const std::string& x_header,
                           const std::string& y_header) {
    std::vector<double> x, y;
    testdata::Signals(256, 100.0, &x, &y);
    std::ofstream out(Path(name));
    out << "t[s]" << sep << x_header << sep << y_header << "\n";
    for (int i = 0; i < 256; ++i)
      out << FormatNumber(i / 100.0) << sep << FormatNumber(x[i]) << sep << FormatNumber(y[i]) << "\n";
    return Path(name);
  }

  fs::path dir_;
};

// sway_test.cc kScipy, n = 256.
void ExpectScipy256(const nlohmann::json& j) {
  EXPECT_EQ(j["n"].get<int>(), 256);
  EXPECT_NEAR(j["path_length"].get<double>(), 33.406732048184274, 1e-10);
  EXPECT_NEAR(j["mean_velocity"].get<double>(), 13.049504706321981, 1e-10);
  EXPECT_NEAR(j["area_95_prediction"].get<double>(), 4.115032157526907, 1e-9);
  EXPECT_NEAR(j["mean_frequency_hz"].get<double>(), 2.26643301667995, 1e-9);
  EXPECT_NEAR(j["rms"][0].get<double>(), 0.8144508833414377, 1e-12);
  EXPECT_NEAR(j["rms"][1].get<double>(), 0.4525911897066688, 1e-12);
  EXPECT_NEAR(j["range"][0].get<double>(), 3.11094675863327, 1e-12);
  EXPECT_NEAR(j["range"][1].get<double>(), 1.4811344120752805, 1e-12);
}

TEST_F(SwayCliTest, CsvWithUnitsMatchesScipy) {
  const std::string csv = WriteSignals("cop.csv", ',', "COPx[cm]", "COPy[cm]");
  const auto r = RunCommand(Slb(csv + " --x COPx --y COPy --fs 100 --json"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ExpectScipy256(j);
  EXPECT_EQ(j["units"]["length"], "cm");
  EXPECT_EQ(j["units"]["area"], "cm^2");
  EXPECT_EQ(j["units"]["velocity"], "cm/s");
  EXPECT_EQ(j["fs_hz"].get<double>(), 100.0);
  EXPECT_NE(j["conventions"].get<std::string>().find("F(0.95; 2, n-2)"), std::string::npos);
  EXPECT_EQ(j["source"]["x"], "COPx[cm]");
}

TEST_F(SwayCliTest, TsvAndTextOutput) {
  const std::string tsv = WriteSignals("cop.tsv", '\t', "COPx [cm]", "COPy [cm]");
  const auto r = RunCommand(Slb(tsv + " --x COPx --y COPy --fs 100 --json"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  ExpectScipy256(nlohmann::json::parse(r.out));
  const auto text = RunCommand(Slb(tsv + " --x COPx --y COPy --fs 100"));
  ASSERT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.out.find("path length        33.4067 cm"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("conventions: "), std::string::npos);
}

// A public dataset's files as they come: the separator is found from the header (tab, comma,
// semicolon), with CRLF line ends and a UTF-8 BOM, whatever the extension says (a comma file
// named .tsv included); every one gives the SciPy reference values.
TEST_F(SwayCliTest, ReadsAnySeparatorWithCrlfAndBomWhateverTheExtension) {
  std::vector<double> x, y;
  testdata::Signals(256, 100.0, &x, &y);
  int n = 0;
  for (const char sep : {'\t', ',', ';'}) {
    for (const std::string ext : {".txt", ".csv", ".tsv", ".dat", ""}) {
      SCOPED_TRACE("separator '" + std::string(1, sep) + "', extension '" + ext + "'");
      const std::string path = Path("cop" + std::to_string(n++) + ext);
      {
        std::ofstream out(path, std::ios::binary);
        out << "\xEF\xBB\xBF"
            << "t[s]" << sep << "COPx[cm]" << sep << "COPy[cm]\r\n";
        for (int i = 0; i < 256; ++i)
          out << FormatNumber(i / 100.0) << sep << FormatNumber(x[i]) << sep << FormatNumber(y[i]) << "\r\n";
      }
      const auto r = RunCommand(Slb(path + " --x COPx --y COPy --fs 100 --json"));
      ASSERT_EQ(r.exit_code, 0) << r.out;
      const nlohmann::json j = nlohmann::json::parse(r.out);
      ExpectScipy256(j);
      EXPECT_EQ(j["source"]["x"], "COPx[cm]");
    }
  }
}

TEST_F(SwayCliTest, BadInputExitsTwoWithTheReason) {
  const std::string csv = WriteSignals("cop.csv", ',', "COPx[cm]", "COPy[mm]");
  auto r = RunCommand(Slb(csv + " --x COPx --y COPy --fs 100"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("different units"), std::string::npos) << r.out;
  r = RunCommand(Slb(csv + " --x COPz --y COPy --fs 100"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("no column named 'COPz'"), std::string::npos) << r.out;
  r = RunCommand(Slb(csv + " --x COPx --y COPy"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--fs"), std::string::npos) << r.out;
  r = RunCommand(Slb(Path("missing.csv") + " --x a --y b --fs 100"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("cannot open"), std::string::npos) << r.out;
  std::ofstream(Path("short.csv")) << "x,y\n1,2\n2,3\n3,1\n";
  r = RunCommand(Slb(Path("short.csv") + " --x x --y y --fs 100"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("at least 8"), std::string::npos) << r.out;
}

// Two plates (origins 0.2 m apart in y) whose combined CoP runs a circle of radius R about
// (0.1, 0.05), 2 turns in n = 400 samples at 100 Hz, left load 3x the right. Path = (n - 1) chords
// 2 R sin(pi turns / n); area = pi c R^2/2 n/(n - 1) (sway_test.cc CircleClosedForms).
TEST_F(SwayCliTest, StoredTrialCopCircle) {
  const std::string db_path = Path("study.db");
  const int n = 400, turns = 2;
  const double r = 0.01;
  std::int64_t trial = 0;
  {
    store::Database db(db_path);
    db.AddParticipant({"P01", 1.75, 70.0, std::nullopt, std::nullopt, ""});
    const std::int64_t session =
        db.CreateSession({"P01", "balance_study", "", "test", "virtual", std::nullopt});
    store::TrialSpec spec;
    spec.session_id = session;
    spec.task = model::Task::kFrontalBow;
    spec.condition = model::Condition::kHOnly;
    spec.start_utime = 5'000'000;
    trial = db.StartTrial(spec);
    store::SampleWriter insert(&db);
    for (int i = 0; i < n; ++i) {
      const std::int64_t utime = 5'000'000 + 10'000 * i;
      const double a = 2.0 * std::numbers::pi * turns * i / n;
      const double cx = 0.1 + r * std::cos(a), cy = 0.05 + r * std::sin(a);
      // Left plate at y = +0.1 carries 3/4 of the load, the right one at y = -0.1 1/4: the right
      // foot's CoP is fixed at (0.1, -0.1 + 0.02); the left's is placed so the mean is (cx, cy).
      const double fl = -540.0, fr = -180.0;
      const double rx = 0.1, ry = -0.08;
      const double lx = (cx * (fl + fr) - rx * fr) / fl, ly = (cy * (fl + fr) - ry * fr) / fl;
      insert.Insert(store::ForcePlateSample{
          trial, utime, 0, {1.0, 2.0, fl}, {(ly - 0.1) * fl, -lx * fl, 0.0}, {0.0, 0.1, 0.0}});
      insert.Insert(store::ForcePlateSample{
          trial, utime, 1, {0.0, 0.0, fr}, {(ry + 0.1) * fr, -rx * fr, 0.0}, {0.0, -0.1, 0.0}});
    }
    insert.Finish();
    db.FinishTrial(trial, model::TrialStatus::kCompleted, model::StopReason::kTimeout, 4.0);
  }
  const auto out = RunCommand(Slb("--db " + db_path + " --trial " + std::to_string(trial) + " --json"));
  ASSERT_EQ(out.exit_code, 0) << out.out;
  const nlohmann::json j = nlohmann::json::parse(out.out);
  EXPECT_EQ(j["n"].get<int>(), n);
  EXPECT_NEAR(j["fs_hz"].get<double>(), 100.0, 1e-12);
  EXPECT_NEAR(j["path_length"].get<double>(), (n - 1) * 2.0 * r * std::sin(std::numbers::pi * turns / n),
              1e-12);
  EXPECT_NEAR(j["area_95_prediction"].get<double>(),
              std::numbers::pi * PredictionFQuantile(n, 0.95) * r * r / 2.0 * n / (n - 1.0), 1e-12);
  EXPECT_NEAR(j["rms"][0].get<double>(), r / std::sqrt(2.0), 1e-12);
  EXPECT_EQ(j["units"]["length"], "m");
  EXPECT_EQ(j["source"]["plates"].get<int>(), 2);

  // A window of the first 2 s: 200 samples, one turn.
  const auto half =
      RunCommand(Slb("--db " + db_path + " --trial " + std::to_string(trial) + " --to 2 --json"));
  ASSERT_EQ(half.exit_code, 0) << half.out;
  EXPECT_EQ(nlohmann::json::parse(half.out)["n"].get<int>(), 200);

  const auto missing = RunCommand(Slb("--db " + db_path + " --trial 99"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.out.find("no trial with id 99"), std::string::npos) << missing.out;
  const auto mixed = RunCommand(Slb("--db " + db_path + " --trial 1 --x a"));
  EXPECT_EQ(mixed.exit_code, 2);
}

}  // namespace
}  // namespace slb::analysis
