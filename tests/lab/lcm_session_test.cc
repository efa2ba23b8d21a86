// `slb session run --lab lcm` end to end with the real processes: slb-lab --session and
// slb-controller --session on a private LCM URL, the session runner recording every stream into a
// real SQLite file. A short protocol (frontal bow, HOnly / NoComp / Comp, 2 s each) must complete
// with each stream at its device's rate, the controller driving the arms in Comp only; with no lab
// on the URL the trial is a fault that says so and nothing is recorded for it.
#include <arpa/inet.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "comm/bus.h"
#include "comm/channels.h"
#include "comm/lab_key.h"
#include "comm/safe_subscribe.h"
#include "common/clock.h"
#include "slb_lcm/mocap_frame_t.hpp"
#include "store/database.h"
#include "tests/support/sql_query.h"
#include "tests/support/lab_key_env.h"
#include "tests/support/participant.h"
#include "tests/support/subprocess.h"
#include "tests/support/test_files.h"

namespace slb::lab {
namespace {

// Every process this test starts signs and verifies with a fresh lab key (SLB_LAB_KEY).
const slb::testing::LabKeyForTests kLabKey;


const std::string kApps = std::string(SLB_BINARY_DIR) + "/apps/";

std::string PrivateUrl() {
  const int port = 9000 + static_cast<int>(getpid() % 1000) * 2;
  return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
}

nlohmann::json StopAndRead(pid_t pid, const std::string& file) {
  kill(pid, SIGTERM);
  EXPECT_TRUE(slb::testing::WaitSucceeded(pid)) << file;
  return slb::testing::ReadSummaryJson(file);
}

using slb::testing::CommandResult;
using slb::testing::Spawn;

CommandResult Slb(const std::string& args) { return slb::testing::RunCommand(kApps + "slb/slb " + args); }

double Scalar(sqlite3* db, const std::string& sql) { return slb::testing::QueryDouble(db, sql, -1); }
std::string Text(sqlite3* db, const std::string& sql) { return slb::testing::QueryText(db, sql); }

void WriteProtocol(const std::string& path, const std::string& conditions) {
  std::ofstream f(path);
  f << "name = \"lcm_test\"\n"
       "description = \"frontal bow over LCM, 2 s per trial\"\n"
       "conditions = [" << conditions << "]\n"
       "trials_per_condition = 1\nmax_duration = 2\nrest = 0\ncountdown = 0\n"
       "[units]\ntime = \"s\"\nvelocity = \"m/s\"\n"
       "[treadmill]\nspeed = 0.04\ndirection = \"backward\"\n"
       "[stop_rules]\nbutton_release = true\nfoot_lift = true\n"
       "[[tasks]]\nname = \"frontal_bow\"\nstance = \"feet side by side\"\ndescription = \"keep the button pressed\"\n";
}

// Starts `argv` with stderr into `err_file` (and stdout into `out_file`).
pid_t SpawnWithStderr(const std::vector<std::string>& argv, const std::string& out_file,
                      const std::string& err_file) {
  std::string command = "exec";
  for (const std::string& a : argv) command += " '" + a + "'";
  return Spawn({"/bin/sh", "-c", command + " 2>'" + err_file + "'"}, out_file);
}

class LcmSession : public ::testing::Test {
 protected:
  void SetUp() override {
    db_path_ = dir_.File("study.db");
    store::Database db(db_path_);
    db.AddParticipant(testutil::TestParticipant("P01"));
  }
  // slb-lab --session on `url`, its stderr in `err` (its stdout in lab.out).
  pid_t StartLab(const std::string& url, const std::string& err) {
    return SpawnWithStderr({kApps + "slb-lab/slb-lab", "--session", "--lcm-url", url}, dir_.File("lab.out"), err);
  }
  // `slb session run --lab lcm` of P01 on `url` with `protocol`, answered with one Enter (the
  // trial; then the end of its input quits), its output in runner.out.
  pid_t StartRunner(const std::string& url, const std::string& protocol) {
    testutil::WriteBytes(dir_.File("enter.txt"), "\n");
    return Spawn({kApps + "slb/slb", "session", "run", "--db", db_path_, "--participant", "P01", "--protocol",
                  protocol, "--lab", "lcm", "--lcm-url", url},
                 dir_.File("runner.out"), dir_.File("enter.txt"));
  }
  testutil::TempDir dir_;
  std::string db_path_;
};

TEST_F(LcmSession, RunsTheProtocolOverLcmAndRecordsEveryStream) {
  const std::string url = PrivateUrl();
  const std::string protocol = dir_.File("lcm_test.toml");
  WriteProtocol(protocol, "\"HOnly\", \"NoComp\", \"Comp\"");
  const pid_t lab = Spawn({kApps + "slb-lab/slb-lab", "--session", "--lcm-url", url, "--duration", "0",
                           "--summary-json"},
                          dir_.File("lab.json"));
  const pid_t ctl = Spawn({kApps + "slb-controller/slb-controller", "--session", "--lcm-url", url, "--duration", "0",
                           "--summary-json"},
                          dir_.File("ctl.json"));
  usleep(300000);
  // Three trials, an Enter each and one more each for a retry after a fault, as --yes retried once
  // (--yes is refused with --lab lcm); Enter at the end finishes.
  const CommandResult run = slb::testing::RunCommand(slb::testing::Answering(
      6, kApps + "slb/slb session run --db " + db_path_ + " --participant P01 --protocol " + protocol +
             " --lab lcm --lcm-url '" + url + "'"));
  const nlohmann::json l = StopAndRead(lab, dir_.File("lab.json"));
  const nlohmann::json c = StopAndRead(ctl, dir_.File("ctl.json"));
  std::printf("%s\nlab: %s\ncontroller: %s\n", run.out.c_str(), l.dump().c_str(), c.dump().c_str());
  ASSERT_EQ(run.exit_code, 0) << run.out;
  EXPECT_EQ(l["trials"].get<long>(), 3);
  EXPECT_EQ(c["trials"].get<long>(), 1);  // the controller runs in Comp only
  EXPECT_EQ(c["hold_reasons"]["qp_failed"].get<long>(), 0);
  // Both asked the runner for its time throughout (10 Hz) and know their offset to it.
  EXPECT_EQ(l["clock"]["known"], true) << l["clock"];
  EXPECT_EQ(c["clock"]["known"], true) << c["clock"];

  const CommandResult status = Slb("session status --db " + db_path_ + " --participant P01 --protocol " + protocol + " --json");
  const nlohmann::json s = nlohmann::json::parse(status.out, nullptr, false);
  ASSERT_FALSE(s.is_discarded()) << status.out;
  EXPECT_EQ(s["completed"].get<int>(), 3);
  EXPECT_EQ(s["remaining"].get<int>(), 0);

  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db_path_.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  EXPECT_EQ(Text(db, "SELECT lab_backend FROM sessions"), "lcm");
  EXPECT_EQ(Text(db, "PRAGMA integrity_check"), "ok");
  for (const std::string cond : {"HOnly", "NoComp", "Comp"}) {
    SCOPED_TRACE(cond);
    const std::string trial = "(SELECT id FROM trials WHERE condition = '" + cond + "' AND status = 'completed')";
    const double d = Scalar(db, "SELECT duration_s FROM trials WHERE id = " + trial);
    ASSERT_GT(d, 0.5);
    ASSERT_LE(d, 2.1);
    // Rows per second of trial per device (`devices` plates or arms).
    auto rate = [&](const std::string& table, int devices) {
      return Scalar(db, "SELECT COUNT(*) FROM " + table + " WHERE trial_id = " + trial) / devices / d;
    };
    // Per second of trial: 100 mocap frames (one row per marker), 2 plates x 100 Hz, 1 kHz per arm.
    const double markers = Scalar(db, "SELECT COUNT(DISTINCT marker_id) FROM mocap_samples WHERE trial_id = " + trial);
    EXPECT_GT(markers, 5);
    EXPECT_NEAR(Scalar(db, "SELECT COUNT(DISTINCT frame) FROM mocap_samples WHERE trial_id = " + trial) / d, 100, 15);
    EXPECT_NEAR(rate("force_plate_samples", 2), 100, 15);
    EXPECT_NEAR(rate("button_samples", 1), 100, 15);
    EXPECT_NEAR(rate("treadmill_samples", 1), 100, 15);
    const double arm_hz = rate("arm_status_samples", 2);
    const double command_hz = rate("arm_command_samples", 2);
    const double controller_hz = rate("controller_samples", 1);
    if (cond == "HOnly") {
      EXPECT_EQ(arm_hz, 0);  // no backpack, no arms
    } else {
      EXPECT_NEAR(arm_hz, 1000, 150);
    }
    if (cond == "Comp") {
      EXPECT_NEAR(command_hz, 1000, 150);
      EXPECT_NEAR(controller_hz, 1000, 150);
      EXPECT_GT(Scalar(db, "SELECT COUNT(*) FROM controller_samples WHERE mode = 2 AND trial_id = " + trial) / d, 800);
    } else {
      EXPECT_EQ(command_hz, 0);
      EXPECT_EQ(controller_hz, 0);
    }
    // Issue 22: every stream counted at the source, whole, its stored count the table's own (raw SQL),
    // its expected count the duration at the nominal rate (100 Hz; 2 plates; 1 kHz x 2 arms).
    EXPECT_EQ(Scalar(db, "SELECT COUNT(*) FROM stream_completeness WHERE trial_id = " + trial), 7);
    EXPECT_EQ(Text(db,
                   "SELECT group_concat(stream || ': ' || missing, '; ') FROM stream_completeness WHERE "
                   "missing <> '' "
                   "AND trial_id = " +
                       trial),
              "");
    for (const std::string table : {"force_plate_samples", "treadmill_samples", "button_samples",
                                    "arm_status_samples", "arm_command_samples", "controller_samples"}) {
      EXPECT_EQ(Scalar(db, "SELECT stored FROM stream_completeness WHERE stream = '" + table +
                               "' AND trial_id = " + trial),
                Scalar(db, "SELECT COUNT(*) FROM " + table + " WHERE trial_id = " + trial))
          << table;
    }
    EXPECT_EQ(
        Scalar(db, "SELECT stored FROM stream_completeness WHERE stream = 'mocap_samples' AND trial_id = " +
                       trial),
        Scalar(db, "SELECT COUNT(DISTINCT utime) FROM mocap_samples WHERE trial_id = " + trial));
    EXPECT_EQ(
        Scalar(
            db,
            "SELECT expected FROM stream_completeness WHERE stream = 'force_plate_samples' AND trial_id = " +
                trial),
        std::floor(d * 100) * 2);
    EXPECT_EQ(
        Scalar(
            db,
            "SELECT expected FROM stream_completeness WHERE stream = 'arm_command_samples' AND trial_id = " +
                trial),
        cond == "Comp" ? std::floor(d * 1000) * 2 : 0.0);
    // One sender per stream heard, the lab's or the controller's (the key's sender ids).
    EXPECT_EQ(Scalar(db, "SELECT MAX(senders) FROM stream_completeness WHERE trial_id = " + trial), 1);
    // Samples are on the session clock from the trial's start_utime (the belt command) and the belt
    // moves backward.
    const double start = Scalar(db, "SELECT start_utime FROM trials WHERE id = " + trial);
    EXPECT_GT(Scalar(db, "SELECT MIN(utime) FROM mocap_samples WHERE trial_id = " + trial) - start, -20000);
    EXPECT_LT(Scalar(db, "SELECT MAX(utime) FROM mocap_samples WHERE trial_id = " + trial) - start, d * 1e6 + 20000);
    EXPECT_LT(Scalar(db, "SELECT MIN(measured_mps) FROM treadmill_samples WHERE trial_id = " + trial), -0.03);
    // The plates carry the participant's (and backpack's) weight, pressing down on them.
    EXPECT_LT(Scalar(db, "SELECT AVG(fz) FROM force_plate_samples WHERE trial_id = " + trial), -150);
    // The lab's clock to the runner's, recorded with the trial: one machine, one clock, so the
    // offset the exchange measured is within its uncertainty of 0, and that within the bound a
    // live process must meet (comm::kMaxClockUncertaintyUs; on the loaded build machine the
    // user-space queues before t2 and t4 make it up to about 1 ms).
    const std::string clock =
        Text(db, "SELECT detail FROM events WHERE detail LIKE '%clock offset to the runner%' AND trial_id = " + trial);
    const std::size_t at = clock.find("clock offset to the runner ");
    ASSERT_NE(at, std::string::npos) << clock;
    double offset_us = 1e9, uncertainty_us = 1e9;
    ASSERT_EQ(std::sscanf(clock.c_str() + at, "clock offset to the runner %lf us +/- %lf us", &offset_us, &uncertainty_us), 2)
        << clock;
    EXPECT_LT(uncertainty_us, 5000.0) << clock;
    EXPECT_LE(std::abs(offset_us), uncertainty_us) << clock;
  }
  sqlite3_close(db);
}

// Waits up to `seconds` for `text` in `file`.
bool WaitForText(const std::string& file, const std::string& text, double seconds) {
  for (int i = 0; i < static_cast<int>(seconds * 50); ++i) {
    if (testutil::ReadBytes(file).find(text) != std::string::npos) return true;
    usleep(20000);
  }
  return false;
}

// Exit status of `pid` within `seconds` (128 + signal when killed), -1 on timeout.
int ExitWithin(pid_t pid, double seconds) {
  for (int i = 0; i < static_cast<int>(seconds * 50); ++i) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid)
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    usleep(20000);
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return -1;
}

// Issue 25 items 2 and 3: the processes with --session and no --duration serve until stopped and
// print a line per trial; slb-controller stopped by SIGTERM in a Comp trial holds, says so and
// exits 128 + 15; the runner's fault then says what happened, the belt's and the arms' state from
// their own status, and to restart slb-controller; slb-lab stopped between trials exits 0.
TEST_F(LcmSession, AControllerStoppedMidTrialHoldsAndTheRunnerSaysTheBeltTheArmsAndWhatToDo) {
  const std::string url = PrivateUrl();
  const std::string protocol = dir_.File("lcm_comp.toml");
  WriteProtocol(protocol, "\"Comp\"");
  const std::string lab_err = dir_.File("lab.err"), ctl_err = dir_.File("ctl.err");
  const pid_t lab = StartLab(url, lab_err);
  const pid_t ctl = SpawnWithStderr({kApps + "slb-controller/slb-controller", "--session", "--lcm-url", url},
                                    dir_.File("ctl.out"), ctl_err);
  usleep(300000);
  const pid_t runner = StartRunner(url, protocol);  // one Enter: the trial; then the end of input quits
  ASSERT_TRUE(
      WaitForText(ctl_err,
                  "slb-controller: trial 1 (frontal_bow Comp, participant P01): the controller drives "
                  "the arms",
                  10))
      << testutil::ReadBytes(ctl_err);
  usleep(800000);  // the belt runs (the trial's limit is 2 s)
  kill(ctl, SIGTERM);
  EXPECT_EQ(ExitWithin(ctl, 5), 128 + SIGTERM) << "a controller stopped mid-trial does not end cleanly";
  const std::string ctl_said = testutil::ReadBytes(ctl_err);
  EXPECT_NE(
      ctl_said.find("slb-controller: stopped by signal 15 during trial 1: the arms hold (the lab's drivers "
                    "brake on the stale commands); exiting"),
      std::string::npos)
      << ctl_said;
  EXPECT_NE(ctl_said.find("until SIGINT/SIGTERM/SIGHUP"), std::string::npos)
      << "--session runs until stopped: " << ctl_said;

  EXPECT_EQ(ExitWithin(runner, 15), 0) << "the end of input quit after the fault";
  const std::string out = testutil::ReadBytes(dir_.File("runner.out"));
  EXPECT_NE(out.find("slb-controller stopped publishing its status (nothing for 0.5 s on " + url + "), "),
            std::string::npos)
      << out;
  EXPECT_NE(
      out.find(
          " into the trial. Belt: stopped, confirmed by its status. Arms: no commands from slb-controller, "
          "so their drivers brake and hold; last arm status: active, active ("),
      std::string::npos)
      << out;
  EXPECT_NE(out.find("Next: start or restart `slb-controller --session`, then Enter to retry"),
            std::string::npos)
      << out;
  EXPECT_EQ(out.find("rest "), std::string::npos) << "no rest offered when nothing is left to run: " << out;

  const std::string lab_said = testutil::ReadBytes(lab_err);
  EXPECT_NE(lab_said.find("until SIGINT/SIGTERM/SIGHUP"), std::string::npos)
      << "--session runs until stopped";
  EXPECT_NE(lab_said.find("slb-lab: trial 1 (frontal_bow Comp, participant P01): on the belt"),
            std::string::npos)
      << lab_said;
  EXPECT_TRUE(WaitForText(lab_err, "slb-lab: trial 1 ended (the runner's trial_end): the belt stopped", 5))
      << testutil::ReadBytes(lab_err);
  kill(lab, SIGTERM);
  EXPECT_EQ(ExitWithin(lab, 5), 0) << "stopped between trials: a clean end";
}

// slb-lab stopped by SIGTERM during a trial winds the belt down, says so and exits 128 + 15; the
// runner's fault names slb-lab and says to restart it.
TEST_F(LcmSession, ALabStoppedMidTrialStopsTheBeltSaysSoAndExitsNonZero) {
  const std::string url = PrivateUrl();
  const std::string protocol = dir_.File("lcm_nocomp.toml");
  WriteProtocol(protocol, "\"NoComp\"");
  const std::string lab_err = dir_.File("lab.err");
  const pid_t lab = StartLab(url, lab_err);
  usleep(300000);
  const pid_t runner = StartRunner(url, protocol);
  ASSERT_TRUE(WaitForText(lab_err, "slb-lab: trial 1 (frontal_bow NoComp, participant P01): on the belt", 10))
      << testutil::ReadBytes(lab_err);
  usleep(600000);
  kill(lab, SIGTERM);
  EXPECT_EQ(ExitWithin(lab, 6), 128 + SIGTERM);
  const std::string lab_said = testutil::ReadBytes(lab_err);
  EXPECT_NE(lab_said.find("slb-lab: trial 1 stopped by signal 15: the belt stopped, the arms hold; exiting"),
            std::string::npos)
      << lab_said;
  EXPECT_EQ(ExitWithin(runner, 15), 0);
  const std::string out = testutil::ReadBytes(dir_.File("runner.out"));
  EXPECT_NE(out.find("Next: start or restart `slb-lab --session`, then Enter to retry"), std::string::npos)
      << out;
}

// Issue 22 finding 5: a runner frozen (SIGSTOP) during a trial and woken after its time limit stored
// `completed`/timeout 5.32 s with 3.3 s of data. Now its streams are counted against the trial's
// duration at their rates: it is never `completed` (not whole, or a fault), and what it lacks is
// said on its line and stored with it. The oracle: the frames the table holds against the trial's
// duration at 100 Hz.
TEST_F(LcmSession, ARunnerFrozenPastTheTimeLimitIsNeverACompletedTrial) {
  const std::string url = PrivateUrl();
  const std::string protocol = dir_.File("lcm_frozen.toml");
  WriteProtocol(protocol, "\"HOnly\"");
  const std::string lab_err = dir_.File("lab.err");
  const pid_t lab = StartLab(url, lab_err);
  usleep(300000);
  const pid_t runner = StartRunner(url, protocol);
  ASSERT_TRUE(WaitForText(lab_err, "slb-lab: trial 1 (frontal_bow HOnly, participant P01): on the belt", 10))
      << testutil::ReadBytes(lab_err);
  usleep(500000);
  kill(runner, SIGSTOP);
  sleep(3);  // past the 2 s time limit
  kill(runner, SIGCONT);
  EXPECT_GE(ExitWithin(runner, 20), 0);
  kill(lab, SIGTERM);
  ExitWithin(lab, 6);
  const std::string out = testutil::ReadBytes(dir_.File("runner.out"));
  std::printf("%s\n", out.c_str());
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db_path_.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  EXPECT_EQ(Scalar(db, "SELECT COUNT(*) FROM trials"), 1);
  EXPECT_EQ(Text(db, "SELECT status FROM trials"), "incomplete") << out;
  const double d = Scalar(db, "SELECT duration_s FROM trials");
  const double frames = Scalar(db, "SELECT COUNT(DISTINCT utime) FROM mocap_samples");
  std::printf("duration %.3f s, %.0f frames stored\n", d, frames);
  EXPECT_LT(frames, 0.95 * std::floor(d * 100))
      << "the frozen trial's data are whole after all: no finding to test";
  const std::string reason = Text(db, "SELECT stop_reason FROM trials");
  if (reason == "timeout") {  // stopped by its time limit on waking: not whole, saying why
    const std::string missing =
        Text(db, "SELECT missing FROM stream_completeness WHERE stream = 'mocap_samples'");
    EXPECT_NE(missing, "");
    EXPECT_EQ(Scalar(db, "SELECT stored FROM stream_completeness WHERE stream = 'mocap_samples'"), frames);
    EXPECT_EQ(Scalar(db, "SELECT expected FROM stream_completeness WHERE stream = 'mocap_samples'"),
              std::floor(d * 100));
    EXPECT_NE(out.find("-> incomplete: timeout"), std::string::npos) << out;
    EXPECT_NE(out.find("not whole: mocap_samples: "), std::string::npos) << out;
    EXPECT_EQ(
        Scalar(db, "SELECT COUNT(*) FROM events WHERE kind = 'timeout' AND detail LIKE '%not whole: %'"), 1);
  } else {
    EXPECT_EQ(reason, "fault") << out;  // the lab's silence fault, heard first
  }
  sqlite3_close(db);
  // `slb session status` says so.
  const CommandResult status =
      Slb("session status --db " + db_path_ + " --participant P01 --protocol " + protocol);
  if (reason == "timeout") {
    EXPECT_NE(status.out.find("not whole: trial 1: mocap_samples: "), std::string::npos) << status.out;
  }
}

// Issue 22 finding 5: a flood of 64 kB datagrams (20k/s, 5 s) lost 11-33 % of a trial's rows and the
// trial was stored `completed`. Here a raw socket floods the trial's group with 64 kB datagrams as
// fast as it can for 1.5 s of a 2 s HOnly trial (short junk datagrams among them). The oracle is the
// database's own rows: the frames
// and plate rows stored against the trial's duration at 100 Hz (2 plates), and the longest interval
// between stored frames. A trial that lost rows by that count is never `completed`; what it lost is
// named with it. The test also requires the flood to have lost something (else it tests nothing):
// the runner listens with a receive buffer of 128 kB (the URL's recv_buf_size; the lab keeps LCM's
// 2 MB), which the flood fills between two reads, and each long datagram is followed by 16 short ones
// (with 2 MB and long ones only this machine's runner kept up: 29 176 datagrams in 1.5 s, nothing
// lost; with 128 kB it lost only junk, the short valid messages fitting where a long one did not).
TEST_F(LcmSession, AFloodThatLosesRowsNeverLeavesACompletedTrial) {
  const std::string url = PrivateUrl();
  const std::string protocol = dir_.File("lcm_flood.toml");
  WriteProtocol(protocol, "\"HOnly\"");
  const std::string lab_err = dir_.File("lab.err");
  const pid_t lab = StartLab(url, lab_err);
  usleep(300000);
  testutil::WriteBytes(dir_.File("enter.txt"), "\n");
  const pid_t runner =
      Spawn({kApps + "slb/slb", "session", "run", "--db", db_path_, "--participant", "P01", "--protocol",
             protocol, "--lab", "lcm", "--lcm-url", url + "&recv_buf_size=131072"},
            dir_.File("runner.out"), dir_.File("enter.txt"));
  ASSERT_TRUE(WaitForText(lab_err, "slb-lab: trial 1 (frontal_bow HOnly, participant P01): on the belt", 10))
      << testutil::ReadBytes(lab_err);
  const comm::UdpmAddress a = comm::ParseUdpmUrl(url);
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  unsigned char ttl = 0;
  setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, 1);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(a.port));
  inet_pton(AF_INET, a.group.c_str(), &to.sin_addr);
  std::vector<std::uint8_t> junk(65000, 0x5A);  // no LCM magic: refused, after filling the buffers
  long sent = 0, small = 0;
  const std::int64_t start = BusClockUs();
  usleep(200000);
  while (BusClockUs() - start < 1700000) {
    if (sendto(fd, junk.data(), junk.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) >= 0)
      ++sent;
    for (int k = 0; k < 16; ++k) {  // and short ones, which fill what room the long ones leave
      if (sendto(fd, junk.data(), 300, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) >= 0) ++small;
    }
  }
  close(fd);
  EXPECT_GE(ExitWithin(runner, 20), 0);
  kill(lab, SIGTERM);
  ExitWithin(lab, 6);
  const std::string out = testutil::ReadBytes(dir_.File("runner.out"));
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db_path_.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  const double d = Scalar(db, "SELECT duration_s FROM trials ORDER BY id LIMIT 1");
  const double frames = Scalar(db, "SELECT COUNT(DISTINCT utime) FROM mocap_samples");
  const double plates = Scalar(db, "SELECT COUNT(*) FROM force_plate_samples");
  const double longest_ms =
      Scalar(db,
             "SELECT MAX(u - p) / 1000.0 FROM (SELECT utime AS u, LAG(utime) OVER (ORDER BY utime) AS p FROM "
             "(SELECT DISTINCT utime FROM mocap_samples))");
  std::printf(
      "flood: %ld datagrams of 65000 bytes and %ld of 300 in 1.5 s; trial %.3f s: %.0f of %.0f frames, %.0f "
      "of %.0f plate rows, longest interval %.0f ms\n%s\n",
      sent, small, d, frames, std::floor(d * 100), plates, 2 * std::floor(d * 100), longest_ms, out.c_str());
  const bool lost =
      frames < 0.95 * std::floor(d * 100) || plates < 0.95 * 2 * std::floor(d * 100) || longest_ms > 250;
  EXPECT_TRUE(lost) << "the flood lost nothing on this machine: no finding to test";
  // What the runner counted as stored is what the tables hold, counted apart.
  EXPECT_EQ(Scalar(db, "SELECT stored FROM stream_completeness WHERE stream = 'mocap_samples'"), frames);
  EXPECT_EQ(Scalar(db, "SELECT stored FROM stream_completeness WHERE stream = 'force_plate_samples'"),
            plates);
  if (lost) {
    EXPECT_EQ(Scalar(db, "SELECT COUNT(*) FROM trials WHERE status = 'completed'"), 0) << out;
    if (Text(db, "SELECT stop_reason FROM trials ORDER BY id LIMIT 1") != "fault") {
      EXPECT_NE(Text(db, "SELECT group_concat(missing) FROM stream_completeness"), "") << out;
      EXPECT_NE(out.find("not whole: "), std::string::npos) << out;
    }
  }
  sqlite3_close(db);
}

// The fault event of the one trial of the database at `path`.
std::string FaultDetail(sqlite3* db) {
  return Text(db, "SELECT detail FROM events WHERE kind = 'fault' AND trial_id IS NOT NULL");
}

// Issue 22 finding 5: two `slb-lab --session` on one bus, both holding the key, stored every stream
// twice as one `completed` trial. Now the second sender of any stream ends the trial as a fault
// naming the stream and both senders (the key's sender ids, the datagrams' sources), and only the
// first sender's messages are recorded.
TEST_F(LcmSession, ASecondLabOnTheBusEndsTheTrialNamingBothSenders) {
  const std::string url = PrivateUrl();
  const std::string protocol = dir_.File("lcm_two_labs.toml");
  WriteProtocol(protocol, "\"NoComp\"");
  const std::string lab_err = dir_.File("lab.err");
  const pid_t lab = StartLab(url, lab_err);
  const pid_t second = SpawnWithStderr({kApps + "slb-lab/slb-lab", "--session", "--lcm-url", url},
                                       dir_.File("lab2.out"), dir_.File("lab2.err"));
  usleep(300000);
  const pid_t runner = StartRunner(url, protocol);
  EXPECT_GE(ExitWithin(runner, 30), 0);
  kill(lab, SIGTERM);
  kill(second, SIGTERM);
  ExitWithin(lab, 6);
  ExitWithin(second, 6);
  const std::string out = testutil::ReadBytes(dir_.File("runner.out"));
  std::printf("%s\n", out.c_str());
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db_path_.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  EXPECT_EQ(Scalar(db, "SELECT COUNT(*) FROM trials WHERE status = 'completed'"), 0) << out;
  EXPECT_EQ(Text(db, "SELECT stop_reason FROM trials ORDER BY id LIMIT 1"), "fault") << out;
  const std::string fault = FaultDetail(db);
  const std::regex both(
      "a second publisher of SLB_[A-Z_]+: sender ([0-9a-f]{16}) at [0-9.]+:[0-9]+ after "
      "sender ([0-9a-f]{16}) at [0-9.]+:[0-9]+");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(fault, m, both)) << fault;
  EXPECT_NE(m[1].str(), m[2].str());
  // Only the first sender's messages are in the tables: a stream heard from two senders stored
  // what its first sent, and every stream stored what it accepted.
  EXPECT_GE(Scalar(db, "SELECT MAX(senders) FROM stream_completeness"), 2);
  EXPECT_EQ(Scalar(db, "SELECT COUNT(*) FROM stream_completeness WHERE stored <> arrived"), 0);
  EXPECT_EQ(Scalar(db,
                   "SELECT COUNT(*) FROM stream_completeness c WHERE senders > 1 AND arrived >= "
                   "(SELECT SUM(messages) FROM stream_senders s WHERE s.trial_id = c.trial_id AND s.stream = "
                   "c.stream)"),
            0);
  sqlite3_close(db);
}

// Issue 22 finding 5 with the key: a process holding the lab key republishes the lab's own frames
// (plausible, fresh time stamps, the same frame counters): the trial ends as a fault naming the
// second publisher of SLB_MOCAP, and none of its frames is recorded.
TEST_F(LcmSession, ASpoofedMocapStreamFromAProcessHoldingTheKeyEndsTheTrial) {
  const std::string url = PrivateUrl();
  const std::string protocol = dir_.File("lcm_spoof.toml");
  WriteProtocol(protocol, "\"HOnly\"");
  const std::string lab_err = dir_.File("lab.err");
  const pid_t lab = StartLab(url, lab_err);
  comm::LabKeyChoice choice;
  comm::Bus spoofer(url, comm::ResolveLabKey(choice));
  ASSERT_NE(spoofer.auth(), nullptr) << "the spoofer holds the key";
  comm::Subscriptions subs(&spoofer, "spoofer");
  bool spoof = false;
  long spoofed = 0;
  subs.Add<slb_lcm::mocap_frame_t>(comm::kMocapChannel, [&](const slb_lcm::mocap_frame_t& frame) {
    if (!spoof || spoofer.origin().sender_id == spoofer.auth()->sender_id()) return;  // not its own echo
    slb_lcm::mocap_frame_t again = frame;
    again.utime = BusClockUs();
    spoofer.Publish(comm::kMocapChannel, again);
    ++spoofed;
  });
  usleep(300000);
  const pid_t runner = StartRunner(url, protocol);
  ASSERT_TRUE(WaitForText(lab_err, "slb-lab: trial 1 (frontal_bow HOnly, participant P01): on the belt", 10))
      << testutil::ReadBytes(lab_err);
  const std::int64_t start = BusClockUs();
  while (BusClockUs() - start < 300000) spoofer.Handle(5);  // the real stream alone
  spoof = true;
  while (BusClockUs() - start < 1500000) spoofer.Handle(5);
  EXPECT_GE(ExitWithin(runner, 20), 0);
  kill(lab, SIGTERM);
  ExitWithin(lab, 6);
  const std::string out = testutil::ReadBytes(dir_.File("runner.out"));
  std::printf("spoofed %ld frames\n%s\n", spoofed, out.c_str());
  EXPECT_GT(spoofed, 0);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db_path_.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  EXPECT_EQ(Scalar(db, "SELECT COUNT(*) FROM trials WHERE status = 'completed'"), 0) << out;
  const std::string fault = FaultDetail(db);
  EXPECT_NE(fault.find("a second publisher of SLB_MOCAP: sender "), std::string::npos) << fault;
  EXPECT_EQ(Scalar(db, "SELECT senders FROM stream_completeness WHERE stream = 'mocap_samples'"), 2);
  // Each frame counter once: the republished frames were not recorded.
  EXPECT_EQ(Scalar(db, "SELECT COUNT(DISTINCT frame) FROM mocap_samples"),
            Scalar(db, "SELECT COUNT(DISTINCT utime) FROM mocap_samples"));
  EXPECT_EQ(Scalar(db, "SELECT stored FROM stream_completeness WHERE stream = 'mocap_samples'"),
            Scalar(db, "SELECT COUNT(DISTINCT utime) FROM mocap_samples"));
  sqlite3_close(db);
}

TEST_F(LcmSession, NoLabOnTheUrlIsRefusedBeforeTheFirstPrompt) {
  // The preflight (LcmTrialExecutor::Preflight) listens for the idle lab before anything is asked
  // or written: no lab, a clear error, exit 2, the database byte for byte as it was.
  const std::string protocol = dir_.File("lcm_one.toml");
  WriteProtocol(protocol, "\"HOnly\"");
  const std::string before = testutil::ReadBytes(db_path_);
  const CommandResult run = Slb("session run --db " + db_path_ + " --participant P01 --protocol " + protocol +
                         " --lab lcm --lcm-url '" + PrivateUrl() + "'");
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_NE(run.out.find("--lab lcm: no lab answered within 3 s"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("slb-lab --session"), std::string::npos) << run.out;
  EXPECT_EQ(run.out.find("Enter = start"), std::string::npos) << "a prompt was shown: " << run.out;
  EXPECT_EQ(testutil::ReadBytes(db_path_), before);
}

TEST_F(LcmSession, FastIsRefusedForTheLcmLab) {
  const CommandResult run = Slb("session run --db " + db_path_ + " --participant P01 --lab lcm --fast");
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_NE(run.out.find("--fast"), std::string::npos) << run.out;
}

}  // namespace
}  // namespace slb::lab
