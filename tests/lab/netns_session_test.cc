// The lab on two machines (issue 23): two network namespaces made by the test (as root) and joined
// by a veth link, addresses only on that link, nothing routed off the machine, removed after.
// Machine A runs `slb session run --lab lcm` and slb-controller --session; machine B runs
// slb-lab --session with its clock 2.5 s ahead and drifting 50 ppm (--test-clock-offset,
// --test-clock-drift). LCM multicast crosses the link with ttl=1 (--allow-lcm-ttl), every message
// signed with the lab key. A short protocol (HOnly, NoComp, Comp) must run as on one machine
// (tests/lab/lcm_session_test.cc): every trial completed, every stream at its device's rate, the
// lab's samples inside the trial's window on the runner's clock (they would be 2.5 s off
// untranslated), the arms driven in Comp, no runner-silent stop; and the lab's offset recorded with
// each trial within 2 ms of the injected one (2.5 s plus 50 ppm of the elapsed time), its estimate
// within 1 ms of the truth at the 99th percentile of every answer of the session.
// Skipped (said) when not run as root or when the kernel refuses namespaces.
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "store/database.h"
#include "tests/support/sql_query.h"
#include "tests/support/lab_key_env.h"
#include "tests/support/participant.h"
#include "tests/support/subprocess.h"
#include "tests/support/test_files.h"

namespace slb {
namespace {

const slb::testing::LabKeyForTests kLabKey;

using slb::testing::RunCommand;
using slb::testing::Spawn;

const std::string kApps = std::string(SLB_BINARY_DIR) + "/apps/";
const std::string kIp = "/usr/sbin/ip";

double Scalar(sqlite3* db, const std::string& sql) { return slb::testing::QueryDouble(db, sql, std::nan("")); }
std::string Text(sqlite3* db, const std::string& sql) { return slb::testing::QueryText(db, sql); }

class TwoMachines : public ::testing::Test {
 protected:
  void SetUp() override {
    if (geteuid() != 0) GTEST_SKIP() << "needs root to make network namespaces";
    const std::string id = std::to_string(getpid() % 100000);
    a_ = "slbA" + id;
    b_ = "slbB" + id;
    const std::string va = "slbva" + id, vb = "slbvb" + id;
    const std::vector<std::string> setup = {
        kIp + " netns add " + a_,
        kIp + " netns add " + b_,
        kIp + " link add " + va + " netns " + a_ + " type veth peer name " + vb + " netns " + b_,
        kIp + " -n " + a_ + " addr add 10.231.0.1/30 dev " + va,
        kIp + " -n " + b_ + " addr add 10.231.0.2/30 dev " + vb,
        kIp + " -n " + a_ + " link set lo up",
        kIp + " -n " + b_ + " link set lo up",
        kIp + " -n " + a_ + " link set " + va + " up",
        kIp + " -n " + b_ + " link set " + vb + " up",
        kIp + " -n " + a_ + " route add 224.0.0.0/4 dev " + va,  // multicast over the link
        kIp + " -n " + b_ + " route add 224.0.0.0/4 dev " + vb,
    };
    for (const std::string& c : setup) {
      const auto r = RunCommand(c);
      if (r.exit_code != 0) {
        made_ = true;  // TearDown removes what was made
        GTEST_SKIP() << "the kernel refused the namespaces (" << c << "): " << r.out;
      }
      made_ = true;
    }
  }
  void TearDown() override {
    if (!made_) return;
    RunCommand(kIp + " netns del " + a_);  // the veth pair goes with its namespaces
    RunCommand(kIp + " netns del " + b_);
  }
  std::vector<std::string> In(const std::string& ns, std::vector<std::string> argv) const {
    argv.insert(argv.begin(), {kIp, "netns", "exec", ns});
    return argv;
  }
  nlohmann::json StopAndRead(pid_t pid, const std::string& file) {
    kill(pid, SIGTERM);
    EXPECT_TRUE(slb::testing::WaitSucceeded(pid)) << file;
    return slb::testing::ReadSummaryJson(file);
  }

  testutil::TempDir dir_;
  std::string a_, b_;
  bool made_{false};
};

TEST_F(TwoMachines, ACompSessionRunsWithTheLabsClockShiftedAndDrifting) {
  const std::string db_path = dir_.File("study.db");
  {
    store::Database db(db_path);
    db.AddParticipant(testutil::TestParticipant("P01"));
  }
  const std::string protocol = dir_.File("two.toml");
  std::ofstream(protocol) << "name = \"two_machines\"\ndescription = \"frontal bow on two machines\"\n"
                             "conditions = [\"HOnly\", \"NoComp\", \"Comp\"]\n"
                             "trials_per_condition = 1\nmax_duration = 2\nrest = 0\ncountdown = 0\n"
                             "[units]\ntime = \"s\"\nvelocity = \"m/s\"\n"
                             "[treadmill]\nspeed = 0.04\ndirection = \"backward\"\n"
                             "[stop_rules]\nbutton_release = true\nfoot_lift = true\n"
                             "[[tasks]]\nname = \"frontal_bow\"\nstance = \"feet side by side\"\n"
                             "description = \"keep the button pressed\"\n";
  const std::string url = "udpm://239.255.76.67:" + std::to_string(16000 + getpid() % 1000) + "?ttl=1";
  const pid_t lab =
      Spawn(In(b_, {kApps + "slb-lab/slb-lab", "--session", "--lcm-url", url, "--allow-lcm-ttl", "--duration",
                    "0", "--test-clock-offset", "2500000", "--test-clock-drift", "50", "--summary-json"}),
            dir_.File("lab.json"));
  const pid_t ctl = Spawn(In(a_, {kApps + "slb-controller/slb-controller", "--session", "--lcm-url", url,
                                  "--allow-lcm-ttl", "--duration", "0", "--summary-json"}),
                          dir_.File("ctl.json"));
  usleep(500000);
  // An Enter per trial and one per retry after a fault (--yes is refused with --lab lcm).
  const auto run = RunCommand(slb::testing::Answering(
      6, kIp + " netns exec " + a_ + " " + kApps + "slb/slb session run --db " + db_path + " --participant P01 --protocol " +
             protocol + " --lab lcm --lcm-url '" + url + "' --allow-lcm-ttl"));
  const nlohmann::json l = StopAndRead(lab, dir_.File("lab.json"));
  const nlohmann::json c = StopAndRead(ctl, dir_.File("ctl.json"));
  std::printf("%s\nlab clock: %s\ncontroller clock: %s\n", run.out.c_str(),
              l.value("clock", nlohmann::json()).dump().c_str(),
              c.value("clock", nlohmann::json()).dump().c_str());
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_EQ(l["trials"].get<long>(), 3);
  EXPECT_EQ(l["runner_silent_stops"].get<long>(), 0);
  EXPECT_EQ(c["runner_silent_holds"].get<long>(), 0);
  EXPECT_EQ(l["auth"]["refused"].get<long>(), 0) << l["auth"];
  // The lab's estimate against the injected truth at every answer while it was live (the
  // alignment of its stamps with the runner's): within 1 ms at the 99th percentile.
  const nlohmann::json error = l["clock"].value("test_error_us", nlohmann::json());
  ASSERT_TRUE(error.is_object()) << l["clock"];
  EXPECT_LT(error["p99"].get<double>(), 1000.0) << error;
  // The controller shares the runner's machine: its offset is within its uncertainty of 0.
  EXPECT_LE(std::abs(c["clock"]["offset_us"].get<double>()), c["clock"]["uncertainty_us"].get<double>());

  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  for (const std::string cond : {"HOnly", "NoComp", "Comp"}) {
    SCOPED_TRACE(cond);
    const std::string trial =
        "(SELECT id FROM trials WHERE condition = '" + cond + "' AND status = 'completed')";
    const double d = Scalar(db, "SELECT duration_s FROM trials WHERE id = " + trial);
    ASSERT_GT(d, 0.5);
    const auto rate = [&](const std::string& table, int devices) {
      return Scalar(db, "SELECT COUNT(*) FROM " + table + " WHERE trial_id = " + trial) / devices / d;
    };
    EXPECT_NEAR(Scalar(db, "SELECT COUNT(DISTINCT frame) FROM mocap_samples WHERE trial_id = " + trial) / d,
                100, 15);
    EXPECT_NEAR(rate("force_plate_samples", 2), 100, 15);
    EXPECT_NEAR(rate("treadmill_samples", 1), 100, 15);
    if (cond != "HOnly") {
      EXPECT_NEAR(rate("arm_status_samples", 2), 1000, 150);
    }
    if (cond == "Comp") {
      EXPECT_NEAR(rate("arm_command_samples", 2), 1000, 150);
      EXPECT_GT(
          Scalar(db, "SELECT COUNT(*) FROM controller_samples WHERE mode = 2 AND trial_id = " + trial) / d,
          800);
    }
    // The lab's stamps on the runner's clock: inside the trial's window as on one machine.
    const double start = Scalar(db, "SELECT start_utime FROM trials WHERE id = " + trial);
    EXPECT_GT(Scalar(db, "SELECT MIN(utime) FROM mocap_samples WHERE trial_id = " + trial) - start, -20000);
    EXPECT_LT(Scalar(db, "SELECT MAX(utime) FROM mocap_samples WHERE trial_id = " + trial) - start,
              d * 1e6 + 20000);
    // The offset recorded with the trial: runner − lab = −2.5 s − 50 ppm of the lab's time since
    // its start (under 30 s: 1.5 ms), within 2 ms of that and within its uncertainty.
    const std::string clock = Text(
        db,
        "SELECT detail FROM events WHERE detail LIKE '%clock offset to the runner%' AND trial_id = " + trial);
    const std::size_t at = clock.find("clock offset to the runner ");
    ASSERT_NE(at, std::string::npos) << clock;
    double offset_us = 0, uncertainty_us = 1e9;
    ASSERT_EQ(std::sscanf(clock.c_str() + at, "clock offset to the runner %lf us +/- %lf us", &offset_us,
                          &uncertainty_us),
              2)
        << clock;
    EXPECT_NEAR(offset_us, -2.5e6 - 750, 2000) << clock;
    EXPECT_LT(uncertainty_us, 5000) << clock;
    // The Comp trial also keeps the controller's clock (controller_ready): on the runner's machine,
    // so an offset within its uncertainty of 0.
    if (cond == "Comp") {
      const std::size_t ct = clock.find("controller clock offset to the runner ");
      ASSERT_NE(ct, std::string::npos) << clock;
      double c_offset_us = 1e9, c_uncertainty_us = 0;
      ASSERT_EQ(std::sscanf(clock.c_str() + ct, "controller clock offset to the runner %lf us +/- %lf us",
                            &c_offset_us, &c_uncertainty_us),
                2)
          << clock;
      EXPECT_LE(std::abs(c_offset_us), c_uncertainty_us) << clock;
      EXPECT_LT(c_uncertainty_us, 5000) << clock;
    }
  }
  sqlite3_close(db);
}

}  // namespace
}  // namespace slb
