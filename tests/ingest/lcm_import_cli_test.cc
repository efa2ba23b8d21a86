// `slb import lcm` on a log written by the real lcm-logger (Debian's liblcm-bin) while the lab's
// processes run a short session: slb-lab --session and slb-controller --session on a private LCM
// URL, `slb session run --lab lcm` (frontal bow, HOnly / NoComp / Comp, 3 s each) recording the
// same bus live into its own database. The independent reference is that live recording: the
// imported trials must have the same tasks, conditions, stop reasons and durations, nearly the same
// rows per stream (the logger and the runner see the trial's first and last messages in their own
// order), and `slb export csv`'s CoM-SUP and CoP-SUP means (the report's metrics) must agree.
// Each trial's completeness rows (stream_tally.h) agree with the live ones and every trial is whole.
// `slb sway` then measures an imported trial. Bad input: a file that is no log, exit 2. Every
// process signs with a fresh lab key: the log of the authenticated lab is imported with it (--key),
// and under another key nothing is.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "analysis/io/csv.h"
#include "store/completeness.h"
#include "store/database.h"
#include "store/sample_io.h"
#include "tests/support/lab_key_env.h"
#include "tests/support/subprocess.h"

namespace slb::ingest {
namespace {

// Every process this test starts signs and verifies with a fresh lab key (SLB_LAB_KEY).
const slb::testing::LabKeyForTests kLabKey;


namespace fs = std::filesystem;
using slb::testing::RunCommand;
using slb::testing::Spawn;

const std::string kApps = std::string(SLB_BINARY_DIR) + "/apps/";

std::string PrivateUrl() {
  const int port = 11000 + static_cast<int>(getpid() % 1000) * 2;
  return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
}

void Stop(pid_t pid, int signal) {
  kill(pid, signal);
  int status = 0;
  waitpid(pid, &status, 0);
}

class LcmImportCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("slb_lcm_import_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  // A failed run keeps its folder (logs, the lcm-logger file, both databases) for a diagnosis.
  void TearDown() override {
    if (HasFailure())
      std::fprintf(stderr, "kept %s for a diagnosis\n", dir_.c_str());
    else
      fs::remove_all(dir_);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

std::map<std::string, std::vector<std::string>> MetricsByCondition(const std::string& csv) {
  const analysis::CsvTable t = analysis::CsvTable::Read(csv);
  std::map<std::string, std::vector<std::string>> out;
  for (int r = 0; r < t.num_rows(); ++r) {
    out[t.Cell(r, t.ColumnIndex("condition"))] = {t.Cell(r, t.ColumnIndex("com_sup_mean_m")),
                                                  t.Cell(r, t.ColumnIndex("cop_sup_mean_m"))};
  }
  return out;
}

TEST_F(LcmImportCliTest, LoggedSessionImportsLikeTheLiveRecording) {
  const std::string url = PrivateUrl();
  const std::string log = Path("session.lcm"), live = Path("live.db"), imported = Path("imported.db");
  const pid_t logger = Spawn({"/usr/bin/lcm-logger", "--lcm-url=" + url, "-f", log}, Path("logger.out"));
  const pid_t lab =
      Spawn({kApps + "slb-lab/slb-lab", "--session", "--lcm-url", url, "--duration", "0"}, Path("lab.out"));
  const pid_t ctl =
      Spawn({kApps + "slb-controller/slb-controller", "--session", "--lcm-url", url, "--duration", "0"},
            Path("ctl.out"));
  usleep(500000);
  const auto add =
      RunCommand(kApps + "slb/slb participant add --db " + live + " --id P01 --height 1.74 --mass 73.7");
  ASSERT_EQ(add.exit_code, 0) << add.out;
  // An Enter per trial and one per retry after a fault, as --yes retried once (refused with --lab lcm).
  const auto run = RunCommand(slb::testing::Answering(
      6, kApps + "slb/slb session run --db " + live + " --participant P01 --protocol " +
             SLB_TEST_PROTOCOLS_DIR + "/short_demo.toml --lab lcm --lcm-url '" + url + "'"));
  usleep(300000);
  Stop(lab, SIGTERM);
  Stop(ctl, SIGTERM);
  Stop(logger, SIGINT);  // lcm-logger flushes and closes the log on SIGINT
  ASSERT_EQ(run.exit_code, 0) << run.out;
  ASSERT_TRUE(fs::exists(log)) << "lcm-logger wrote no log";

  const auto imp =
      RunCommand(kApps + "slb/slb import lcm " + log + " --db " + imported + " --participant P01 --key " + kLabKey.file());
  ASSERT_EQ(imp.exit_code, 0) << imp.out;
  // The lab signed every message with its key: under another key every event is left out, so
  // the log holds no trial of P01 that could be imported (and nothing is stored).
  const std::string other_key = Path("other.key");
  comm::WriteNewLabKey(other_key);
  const auto foreign = RunCommand(kApps + "slb/slb import lcm " + log + " --db " + Path("foreign.db") +
                                  " --participant P01 --key " + other_key);
  EXPECT_EQ(foreign.exit_code, 2) << foreign.out;
  EXPECT_NE(foreign.out.find("no trial of participant 'P01'"), std::string::npos) << foreign.out;
  EXPECT_NE(imp.out.find("3 trial(s) of P01"), std::string::npos) << imp.out;
  EXPECT_EQ(imp.out.find("problem:"), std::string::npos) << imp.out;

  store::OpenOptions ro;
  ro.read_only = true;
  store::Database a(live, ro), b(imported, ro);
  const auto live_trials = a.ListTrials(a.ListSessions("P01").at(0).id);
  const auto imported_trials = b.ListTrials(b.ListSessions("P01").at(0).id);
  ASSERT_EQ(live_trials.size(), 3u);
  ASSERT_EQ(imported_trials.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const store::Trial &x = live_trials[i], &y = imported_trials[i];
    SCOPED_TRACE(model::ConditionName(x.spec.condition));
    EXPECT_EQ(y.spec.task, x.spec.task);
    EXPECT_EQ(y.spec.condition, x.spec.condition);
    EXPECT_EQ(y.status, x.status);
    EXPECT_EQ(y.stop_reason, x.stop_reason);
    EXPECT_NEAR(*y.duration_s, *x.duration_s, 0.01);  // belt-on to trial-end, by two clocks of the same bus
    for (const store::Stream s :
         {store::Stream::kMocap, store::Stream::kForcePlate, store::Stream::kTreadmill,
          store::Stream::kButton, store::Stream::kArmStatus, store::Stream::kController}) {
      const double nx = static_cast<double>(store::CountSamples(&a, s, x.id));
      const double ny = static_cast<double>(store::CountSamples(&b, s, y.id));
      EXPECT_NEAR(ny, nx, std::max(30.0, 0.02 * nx)) << "stream " << static_cast<int>(s);
    }
  }
  // Completeness (issue 22): the importer counts each stream as the live runner does (one
  // StreamTally), so the imported trials' rows agree with the live recording's (expected from the
  // durations above, arrived from the same bus, seen by the logger and the runner from their own
  // edges) and every trial of this clean session is whole, as it was live.
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(model::ConditionName(live_trials[i].spec.condition));
    const auto x = store::ReadCompleteness(&a, live_trials[i].id);
    const auto y = store::ReadCompleteness(&b, imported_trials[i].id);
    ASSERT_EQ(x.size(), store::kNumStreams);
    ASSERT_EQ(y.size(), store::kNumStreams);
    EXPECT_EQ(store::NotWholeText(x), "");
    EXPECT_EQ(store::NotWholeText(y), "");
    for (std::size_t k = 0; k < store::kNumStreams; ++k) {
      SCOPED_TRACE(store::StreamTable(x[k].stream));
      ASSERT_EQ(y[k].stream, x[k].stream);
      const double ex = static_cast<double>(x[k].expected), ax = static_cast<double>(x[k].arrived);
      EXPECT_NEAR(static_cast<double>(y[k].expected), ex, std::max(30.0, 0.02 * ex));
      EXPECT_NEAR(static_cast<double>(y[k].arrived), ax, std::max(30.0, 0.02 * ax));
      EXPECT_EQ(y[k].stored, y[k].arrived);
      EXPECT_EQ(y[k].duplicates, 0);
      ASSERT_EQ(y[k].senders.size(), x[k].senders.size());
      // Both name the lab's processes by the sender ids in their signed trailers.
      for (std::size_t j = 0; j < y[k].senders.size(); ++j)
        EXPECT_EQ(y[k].senders[j].sender_id, x[k].senders[j].sender_id);
    }
  }
  EXPECT_EQ(imp.out.find("not whole"), std::string::npos) << imp.out;
  for (const store::Trial& t : imported_trials) {
    const std::string line = "trial " + std::to_string(t.id) + ": completed";
    EXPECT_NE(imp.out.find(line), std::string::npos) << imp.out;
  }

  // Arms: in NoComp and Comp only; the controller's status in Comp only.
  EXPECT_EQ(store::CountSamples(&b, store::Stream::kArmStatus, imported_trials[0].id), 0);
  EXPECT_GT(store::CountSamples(&b, store::Stream::kArmStatus, imported_trials[1].id), 4000);
  EXPECT_GT(store::CountSamples(&b, store::Stream::kController, imported_trials[2].id), 2000);

  // The report's per-trial metrics agree.
  ASSERT_EQ(RunCommand(kApps + "slb/slb export csv --db " + live + " --out " + Path("live_csv")).exit_code,
            0);
  ASSERT_EQ(RunCommand(kApps + "slb/slb export csv --db " + imported + " --out " + Path("imp_csv")).exit_code,
            0);
  const auto mx = MetricsByCondition(Path("live_csv") + "/metrics.csv");
  const auto my = MetricsByCondition(Path("imp_csv") + "/metrics.csv");
  ASSERT_EQ(my.size(), 3u);
  for (const auto& [condition, values] : mx) {
    for (int k = 0; k < 2; ++k) {
      double vx = 0, vy = 0;
      ASSERT_TRUE(analysis::ParseNumber(values[k], &vx)) << condition << " " << values[k];
      ASSERT_TRUE(analysis::ParseNumber(my.at(condition)[k], &vy)) << condition << " " << my.at(condition)[k];
      EXPECT_NEAR(vy, vx, 0.05 * vx + 2e-4) << condition << (k == 0 ? " CoM-SUP" : " CoP-SUP");
    }
  }

  // Posturography on an imported trial's plates.
  const auto sway = RunCommand(kApps + "slb/slb sway --db " + imported + " --trial " +
                               std::to_string(imported_trials[0].id) + " --json");
  ASSERT_EQ(sway.exit_code, 0) << sway.out;
  const nlohmann::json j = nlohmann::json::parse(sway.out);
  EXPECT_GT(j["n"].get<int>(), 250);
  EXPECT_NEAR(j["fs_hz"].get<double>(), 100.0, 1.0);
}

TEST_F(LcmImportCliTest, NotALogExitsTwo) {
  const std::string bad = Path("bad.lcm");
  { std::ofstream(bad) << "not a log"; }
  const auto r =
      RunCommand(kApps + "slb/slb import lcm " + bad + " --db " + Path("x.db") + " --participant P01");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("no LCM log event"), std::string::npos) << r.out;
  const auto u = RunCommand(kApps + "slb/slb import lcm");
  EXPECT_EQ(u.exit_code, 2);
}

}  // namespace
}  // namespace slb::ingest
