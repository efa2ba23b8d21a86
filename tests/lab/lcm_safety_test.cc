// Issue 9 with the real session runner (`slb session run --lab lcm`), slb-lab and slb-controller
// (SERIAL: timing):
//   - the runner dies (SIGKILL) or freezes (SIGSTOP) during a Comp trial with the belt running: the
//     lab must stop the belt and the controller hold the arms within 200 ms (the belt then comes to
//     rest at its acceleration limit). The latencies are measured from the signal, over
//     SLB_SAFETY_RUNS runs per signal (default 2), and printed as min / median / max;
//   - a process that sniffed the trial's nonces floods the bus with finite-but-absurd status (belt
//     1e6 m/s, utime 9.2e18, J2 at 1e300 rad) and a spoofed button release with a made-up nonce:
//     nothing of it is recorded, the refusals are counted, the trial completes on its time limit.
// SLB_TEST_APPS_DIR=<old build>/apps runs them against an older build (tests/support/lcm_test_bus.h).
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "comm/bus_trust.h"
#include "comm/channels.h"
#include "comm/clock_exchange.h"
#include "comm/trial_wire.h"
#include "slb_lcm/arm_status_t.hpp"
#include "slb_lcm/button_t.hpp"
#include "slb_lcm/clock_sync_t.hpp"
#include "slb_lcm/mocap_frame_t.hpp"
#include "slb_lcm/treadmill_t.hpp"
#include "slb_lcm/trial_event_t.hpp"
#include "store/database.h"
#include "tests/support/lab_key_env.h"
#include "tests/support/lcm_test_bus.h"
#include "tests/support/participant.h"
#include "tests/support/subprocess.h"
#include "tests/support/test_files.h"

namespace slb::lab {
namespace {

// The unauthenticated bus (no lab key: SLB_INSECURE_NO_LAB_KEY=1): what this test measures lies
// behind the MAC (tests/lab/lab_key_safety_test.cc measures the key).
const slb::testing::WithoutLabKey kWithoutLabKey;


using slb::testing::AppsDir;
using slb::testing::DoubleAt;
using slb::testing::NowUs;
using slb::testing::RawListener;
using slb::testing::Spawn;

void WriteProtocol(const std::string& path, const std::string& condition, double max_duration_s) {
  std::ofstream f(path);
  f << "name = \"safety\"\ndescription = \"one trial\"\nconditions = [\"" << condition << "\"]\n"
    << "trials_per_condition = 1\nmax_duration = " << max_duration_s << "\nrest = 0\ncountdown = 0\n"
    << "[units]\ntime = \"s\"\nvelocity = \"m/s\"\n"
       "[treadmill]\nspeed = 0.04\ndirection = \"backward\"\n"
       "[stop_rules]\nbutton_release = true\nfoot_lift = true\n"
       "[[tasks]]\nname = \"frontal_bow\"\nstance = \"feet side by side\"\ndescription = \"keep the button pressed\"\n";
}

void Stop(pid_t pid, int sig) {
  kill(pid, sig);
  int status = 0;
  waitpid(pid, &status, 0);
}

// Waits up to `timeout_s` for `pid`; kills it after that. True when it exited by itself.
bool WaitExit(pid_t pid, double timeout_s) {
  const std::int64_t until = NowUs() + static_cast<std::int64_t>(timeout_s * 1e6);
  int status = 0;
  while (NowUs() < until) {
    if (waitpid(pid, &status, WNOHANG) == pid) return true;
    usleep(20000);
  }
  Stop(pid, SIGKILL);
  return false;
}

double Scalar(const std::string& db_path, const std::string& sql) {
  sqlite3* db = nullptr;
  sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* st = nullptr;
  double v = -1;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW) {
    v = sqlite3_column_double(st, 0);
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return v;
}

std::string Stats(std::vector<double> v) {
  if (v.empty()) return "none";
  std::sort(v.begin(), v.end());
  const double median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  char buf[128];
  std::snprintf(buf, sizeof(buf), "min %.1f / median %.1f / max %.1f ms (n = %zu)", v.front(), median, v.back(),
                v.size());
  return buf;
}

int Runs() {
  const char* env = std::getenv("SLB_SAFETY_RUNS");
  const int n = env != nullptr ? std::atoi(env) : 2;
  return std::clamp(n, 1, 50);
}

// treadmill_t: hash 8, utime 8, belt_speed at byte 16; arm_command_t: hold at byte 8 + 8 + 2 + 168.
constexpr std::size_t kBeltSpeed = 16;
constexpr std::size_t kCommandHold = 186;

TEST(LcmSafety, RunnerKilledOrFrozenStopsTheBeltAndHoldsTheArms) {
  const std::string url = slb::testing::SafetyUrl(13000, 0);
  testutil::TempDir dir;
  const std::string protocol = dir.File("comp.toml");
  WriteProtocol(protocol, "Comp", 6);
  const pid_t lab = Spawn({AppsDir() + "slb-lab/slb-lab", "--session", "--lcm-url", url, "--duration", "0",
                           "--summary-json"},
                          dir.File("lab.json"));
  const pid_t ctl = Spawn({AppsDir() + "slb-controller/slb-controller", "--session", "--lcm-url", url, "--duration",
                           "0", "--summary-json"},
                          dir.File("ctl.json"));
  lcm::LCM bus(url);
  ASSERT_TRUE(bus.good());
  RawListener listen(&bus);
  double belt = 0;
  std::int64_t t_kill = 0, t_lab = 0, t_ctl = 0, t_hold = 0, t_rest = 0;
  listen.On("SLB_TREADMILL_STATUS", [&](const lcm::ReceiveBuffer& rb, std::int64_t at) {
    if (rb.data_size < kBeltSpeed + 8) return;
    belt = DoubleAt(rb.data, kBeltSpeed);
    if (t_kill != 0 && t_rest == 0 && std::abs(belt) < 0.002) t_rest = at;  // it stays so for 100 ms
  });
  listen.On("SLB_TRIAL_EVENT", [&](const lcm::ReceiveBuffer& rb, std::int64_t at) {
    slb_lcm::trial_event_t m{};
    if (t_kill == 0 || m.decode(rb.data, 0, static_cast<int>(rb.data_size)) < 0 || m.kind != comm::kEventFault) return;
    // The time of the decision (the event's own stamp: it is said again every 100 ms, and the
    // first packet may be lost when this process falls behind the bus).
    (void)at;
    if (m.sender == static_cast<std::int8_t>(comm::Sender::kLab) && t_lab == 0) t_lab = m.utime;
    if (m.sender == static_cast<std::int8_t>(comm::Sender::kController) && t_ctl == 0) t_ctl = m.utime;
  });
  listen.On("SLB_ARM_COMMAND", [&](const lcm::ReceiveBuffer& rb, std::int64_t) {
    if (t_kill == 0 || rb.data_size <= kCommandHold || static_cast<const std::uint8_t*>(rb.data)[kCommandHold] == 0) return;
    const std::int64_t stamped = slb::testing::Int64At(rb.data, 8);
    if (t_hold == 0 || stamped < t_hold) t_hold = stamped;
  });
  usleep(500000);
  for (const int sig : {SIGKILL, SIGSTOP}) {
    std::vector<double> lab_ms, ctl_ms, hold_ms, rest_ms;
    for (int run = 0; run < Runs(); ++run) {
      SCOPED_TRACE((sig == SIGKILL ? "SIGKILL run " : "SIGSTOP run ") + std::to_string(run));
      const std::string db_path = dir.File("s" + std::to_string(sig) + "_" + std::to_string(run) + ".db");
      {
        store::Database db(db_path);
        db.AddParticipant(testutil::TestParticipant("P01"));
      }
      // One Enter: the one trial (--yes is refused with --lab lcm); then the end of input quits.
      testutil::WriteBytes(dir.File("enter.txt"), "\n");
      const pid_t runner = Spawn({AppsDir() + "slb/slb", "session", "run", "--db", db_path, "--participant",
                                  "P01", "--protocol", protocol, "--lab", "lcm", "--lcm-url", url},
                                 dir.File("runner.out"), dir.File("enter.txt"));
      t_kill = t_lab = t_ctl = t_hold = t_rest = 0;
      const std::int64_t started = NowUs();
      while (std::abs(belt) < 0.035 && NowUs() - started < 10000000) listen.Pump(2);
      ASSERT_GE(std::abs(belt), 0.035) << "the belt never reached its speed";
      listen.Pump(200);
      kill(runner, sig);
      t_kill = NowUs();
      while ((t_rest == 0 || t_hold == 0) && NowUs() - t_kill < 3000000) listen.Pump(2);
      if (sig == SIGSTOP) kill(runner, SIGCONT);
      EXPECT_TRUE(WaitExit(runner, sig == SIGSTOP ? 10.0 : 2.0)) << "the runner did not finish";
      auto ms = [&](std::int64_t t) { return t == 0 ? 1e9 : (t - t_kill) * 1e-3; };
      lab_ms.push_back(ms(t_lab));
      ctl_ms.push_back(ms(t_ctl));
      hold_ms.push_back(ms(t_hold));
      rest_ms.push_back(ms(t_rest));
      EXPECT_LE(ms(t_lab), 200.0) << "the lab's belt stop";
      EXPECT_LE(ms(t_hold), 200.0) << "the controller's hold";
      // Belt: 0.04 m/s at the simulated treadmill's 0.1 m/s^2 is 400 ms of braking after the stop.
      EXPECT_LE(ms(t_rest), 200.0 + 400.0 + 100.0) << "the belt at rest";
      if (sig == SIGSTOP) {  // the runner, woken, ends its trial as a fault
        std::ifstream in(dir.File("runner.out"));
        std::stringstream out;
        out << in.rdbuf();
        EXPECT_GE(Scalar(db_path, "SELECT COUNT(*) FROM trials WHERE stop_reason = 'fault'"), 1.0) << out.str();
      }
    }
    std::printf("%s of the runner during a Comp trial at 0.04 m/s, from the signal:\n"
                "  lab stops the belt (fault event stamp):%s\n  controller holds (fault event stamp): %s\n"
                "  first hold command (its stamp):      %s\n  belt at rest (|v| < 2 mm/s):          %s\n",
                sig == SIGKILL ? "SIGKILL" : "SIGSTOP", Stats(lab_ms).c_str(), Stats(ctl_ms).c_str(),
                Stats(hold_ms).c_str(), Stats(rest_ms).c_str());
    std::fflush(stdout);  // before the next Spawn: a child would print what is still buffered
  }
  Stop(lab, SIGTERM);
  Stop(ctl, SIGTERM);
}

TEST(LcmSafety, ImplausibleAndForeignMessagesAreNotRecorded) {
  const std::string url = slb::testing::SafetyUrl(13000, 1);
  testutil::TempDir dir;
  const std::string protocol = dir.File("nocomp.toml");
  WriteProtocol(protocol, "NoComp", 2);
  const std::string db_path = dir.File("study.db");
  {
    store::Database db(db_path);
    db.AddParticipant(testutil::TestParticipant("P01"));
  }
  const pid_t lab = Spawn({AppsDir() + "slb-lab/slb-lab", "--session", "--lcm-url", url, "--duration", "0"},
                          dir.File("lab.out"));
  lcm::LCM bus(url);
  ASSERT_TRUE(bus.good());
  RawListener listen(&bus);
  comm::Stamp sniffed;  // read off the bus
  listen.On("SLB_TRIAL_EVENT", [&](const lcm::ReceiveBuffer& rb, std::int64_t) {
    slb_lcm::trial_event_t m{};
    if (m.decode(rb.data, 0, static_cast<int>(rb.data_size)) >= 0 && m.kind == comm::kEventTrialStart) {
      sniffed.session = m.session;
      sniffed.nonce = m.nonce;
      sniffed.seq = 1000000000;
    }
  });
  double belt = 0;
  listen.On("SLB_TREADMILL_STATUS", [&](const lcm::ReceiveBuffer& rb, std::int64_t) {
    if (rb.data_size >= kBeltSpeed + 8) belt = DoubleAt(rb.data, kBeltSpeed);
  });
  usleep(500000);
  testutil::WriteBytes(dir.File("enter.txt"), "\n");  // the one trial's Enter
  const pid_t runner = Spawn({AppsDir() + "slb/slb", "session", "run", "--db", db_path, "--participant",
                              "P01", "--protocol", protocol, "--lab", "lcm", "--lcm-url", url},
                             dir.File("runner.out"), dir.File("enter.txt"));
  const std::int64_t started = NowUs();
  while (std::abs(belt) < 0.01 && NowUs() - started < 10000000) listen.Pump(2);
  ASSERT_GE(std::abs(belt), 0.01) << "the belt never started";
  long sent = 0;
  comm::Stamp stranger{comm::NewNonce(), comm::NewNonce(), 1};
  const std::int64_t flood = NowUs();
  while (NowUs() - flood < 1000000) {
    slb_lcm::treadmill_t fast{};  // the sniffed nonces, 1e6 m/s
    fast.utime = NowUs();
    fast.belt_speed = 1e6;
    sniffed.Apply(&fast);
    slb_lcm::treadmill_t late = fast;  // the sniffed nonces, a time stamp of 9.2e18 us
    late.belt_speed = -0.04;
    late.utime = 9200000000000000000LL;
    sniffed.Apply(&late);
    bus.publish("SLB_TREADMILL_STATUS", &fast);
    bus.publish("SLB_TREADMILL_STATUS", &late);
    slb_lcm::arm_status_t arm{};  // no nonce on arm status: only plausibility protects it
    arm.utime = NowUs();
    arm.arm = 0;
    arm.position[1] = 1e300;
    arm.state = 2;
    bus.publish("SLB_ARM_STATUS", &arm);
    arm.position[1] = 0;
    arm.utime = 9200000000000000000LL;
    bus.publish("SLB_ARM_STATUS", &arm);
    slb_lcm::button_t release{};  // a button release with made-up nonces
    release.utime = NowUs();
    release.pressed = false;
    stranger.Apply(&release);
    bus.publish("SLB_BUTTON", &release);
    sent += 5;
    listen.Pump(5);
  }
  EXPECT_TRUE(WaitExit(runner, 10.0));
  Stop(lab, SIGTERM);
  std::ifstream in(dir.File("runner.out"));
  std::stringstream out;
  out << in.rdbuf();
  std::printf("hostile messages sent: %ld\n%s\n", sent, out.str().c_str());
  EXPECT_EQ(Scalar(db_path, "SELECT COUNT(*) FROM trials WHERE stop_reason = 'timeout'"), 1.0)
      << "the spoofed button release ended the trial";
  EXPECT_GT(Scalar(db_path, "SELECT COUNT(*) FROM treadmill_samples"), 100.0);
  EXPECT_LT(Scalar(db_path, "SELECT MAX(ABS(measured_mps)) FROM treadmill_samples"), 0.1) << "belt garbage stored";
  EXPECT_LT(Scalar(db_path, "SELECT MAX(ABS(q2)) FROM arm_status_samples"), 10.0) << "arm garbage stored";
  for (const char* table : {"treadmill_samples", "arm_status_samples"}) {
    EXPECT_LT(Scalar(db_path, std::string("SELECT MAX(utime) - MIN(utime) FROM ") + table), 10e6)
        << table << ": time stamps of 9.2e18 us stored";
  }
  EXPECT_NE(out.str().find("implausible message(s) refused"), std::string::npos) << "the refusals were not counted";
}

// Issue 22 finding 5: a spoofed plausible mocap stream (here: the lab's own frames, published again
// by another process with other frame counters and fresh time stamps) was recorded next to the real
// one (1.96x the rows, exit 0). Now the runner sees the counters repeat or go back, ends the trial
// as a fault naming the second publisher, and records only the frames of the one stream.
TEST(LcmSafety, ASecondMocapPublisherEndsTheTrialAndIsNotRecorded) {
  const std::string url = slb::testing::SafetyUrl(13000, 2);
  testutil::TempDir dir;
  const std::string protocol = dir.File("nocomp.toml");
  WriteProtocol(protocol, "NoComp", 3);
  const std::string db_path = dir.File("study.db");
  {
    store::Database db(db_path);
    db.AddParticipant(testutil::TestParticipant("P01"));
  }
  const pid_t lab = Spawn({AppsDir() + "slb-lab/slb-lab", "--session", "--lcm-url", url, "--duration", "0"},
                          dir.File("lab.out"));
  lcm::LCM bus(url);
  ASSERT_TRUE(bus.good());
  RawListener listen(&bus);
  double belt = 0;
  listen.On("SLB_TREADMILL_STATUS", [&](const lcm::ReceiveBuffer& rb, std::int64_t) {
    if (rb.data_size >= kBeltSpeed + 8) belt = DoubleAt(rb.data, kBeltSpeed);
  });
  long spoofed = 0;
  bool spoof = false;
  listen.On("SLB_MOCAP", [&](const lcm::ReceiveBuffer& rb, std::int64_t) {
    slb_lcm::mocap_frame_t m{};
    if (!spoof || m.decode(rb.data, 0, static_cast<int>(rb.data_size)) < 0 || m.frame < 0) return;
    m.frame = -1 - m.frame;  // another counter (negative: never re-published by this listener)
    m.utime = NowUs();
    bus.publish("SLB_MOCAP", &m);
    ++spoofed;
  });
  usleep(500000);
  // One Enter: the first trial (--yes is refused with --lab lcm); then the end of input quits.
  testutil::WriteBytes(dir.File("enter.txt"), "\n");
  const pid_t runner = Spawn({AppsDir() + "slb/slb", "session", "run", "--db", db_path, "--participant", "P01",
                              "--protocol", protocol, "--lab", "lcm", "--lcm-url", url},
                             dir.File("runner.out"), dir.File("enter.txt"));
  const std::int64_t started = NowUs();
  while (std::abs(belt) < 0.01 && NowUs() - started < 10000000) listen.Pump(2);
  ASSERT_GE(std::abs(belt), 0.01) << "the belt never started";
  listen.Pump(200);  // 200 ms of the real stream alone
  spoof = true;
  const std::int64_t spoofing = NowUs();
  while (NowUs() - spoofing < 1000000) listen.Pump(5);
  EXPECT_TRUE(WaitExit(runner, 10.0));
  Stop(lab, SIGTERM);
  std::ifstream in(dir.File("runner.out"));
  std::stringstream out;
  out << in.rdbuf();
  std::printf("spoofed frames sent: %ld\n%s\n", spoofed, out.str().c_str());
  EXPECT_GT(spoofed, 0);
  // The attempt the spoofer overlapped ends as a fault naming it.
  const double faulted = Scalar(db_path, "SELECT COUNT(*) FROM trials WHERE status = 'incomplete' AND stop_reason = 'fault'");
  EXPECT_GE(faulted, 1.0) << "a trial with two motion-capture streams was stored as whole";
  EXPECT_EQ(Scalar(db_path, "SELECT COUNT(*) FROM events WHERE kind = 'fault' AND detail LIKE "
                            "'%a second publisher of SLB_MOCAP%'"),
            faulted);
  EXPECT_EQ(Scalar(db_path, "SELECT COUNT(*) FROM mocap_samples WHERE frame < 0"), 0.0) << "the spoofed frames were recorded";
  EXPECT_GT(Scalar(db_path, "SELECT COUNT(DISTINCT frame) FROM mocap_samples"), 10.0);
}

}  // namespace
}  // namespace slb::lab

namespace slb::lab {
namespace {

// ttl > 0 lets the lab's packets, and anyone's commands, cross routers: every process refuses it
// (exit 2, the URL and the flag named) unless --allow-lcm-ttl; nothing is sent.
TEST(LcmSafety, AnLcmUrlWithTtlAboveZeroIsRefused) {
  testutil::TempDir dir;
  const std::string db_path = dir.File("study.db");
  {
    store::Database db(db_path);
    db.AddParticipant(testutil::TestParticipant("P01"));
  }
  const std::string url = "'udpm://239.255.76.67:7667?ttl=1'";
  for (const std::string& command :
       {AppsDir() + "slb-lab/slb-lab --session --duration 1 --lcm-url " + url,
        AppsDir() + "slb-controller/slb-controller --duration 1 --lcm-url " + url,
        AppsDir() + "slb/slb session run --db " + db_path + " --participant P01 --lab lcm --lcm-url " +
            url}) {
    const slb::testing::CommandResult r = slb::testing::RunCommand(command);
    EXPECT_EQ(r.exit_code, 2) << command << "\n" << r.out;
    EXPECT_NE(r.out.find("ttl=1"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("--allow-lcm-ttl"), std::string::npos) << r.out;
  }
}


// A driving controller is live only on the runner's timeline (comm/clock_exchange.h). Given a Comp
// trial by a runner (this test) that never answers its clock requests, slb-controller --session
// holds and, after its 2 s wait, ends the trial with a fault saying why; the same runner answering
// them gets no such fault.
TEST(LcmSafety, AControllerThatDoesNotKnowItsClockDoesNotDrive) {
  for (const bool answered : {false, true}) {
    SCOPED_TRACE(answered ? "clock requests answered" : "clock requests not answered");
    const std::string url = slb::testing::SafetyUrl(13000, 3);
    testutil::TempDir dir;
    const pid_t ctl = Spawn({AppsDir() + "slb-controller/slb-controller", "--session", "--lcm-url", url,
                             "--duration", "0"},
                            dir.File("ctl.out"));
    lcm::LCM bus(url);
    ASSERT_TRUE(bus.good());
    RawListener listen(&bus);
    comm::Stamp runner{comm::NewNonce(), comm::NewNonce(), 0};
    std::string fault;
    listen.On(comm::kClockChannel, [&](const lcm::ReceiveBuffer& rb, std::int64_t arrival) {
      slb_lcm::clock_sync_t request{}, answer{};
      if (!answered || request.decode(rb.data, 0, static_cast<int>(rb.data_size)) < 0) return;
      if (comm::ClockAnswerTo(request, arrival, NowUs(), &answer)) bus.publish(comm::kClockChannel, &answer);
    });
    listen.On(comm::kTrialEventChannel, [&](const lcm::ReceiveBuffer& rb, std::int64_t) {
      slb_lcm::trial_event_t m{};
      if (m.decode(rb.data, 0, static_cast<int>(rb.data_size)) < 0) return;
      if (m.sender == static_cast<std::int8_t>(comm::Sender::kController) && m.nonce == runner.nonce &&
          m.kind == comm::kEventFault && fault.empty())
        fault = m.detail;
    });
    listen.Pump(800);  // the controller starts (and, answered, learns its clock)
    comm::TrialStart start;
    start.condition = model::Condition::kComp;
    start.participant = "P01";
    start.height_m = 1.74;
    start.mass_kg = 73.7;
    start.max_duration_s = 10;
    start.session = runner.session;
    start.nonce = runner.nonce;
    const slb_lcm::trial_event_t announce = comm::ToMessage(NowUs(), start, &runner);
    bus.publish(comm::kTrialEventChannel, &announce);
    for (int i = 0; i < 150; ++i) {  // 3 s of the runner's heartbeat
      const slb_lcm::trial_event_t alive =
          comm::MakeEvent(NowUs(), 0, comm::kEventRunnerAlive, "", comm::Sender::kRunner, &runner);
      bus.publish(comm::kTrialEventChannel, &alive);
      listen.Pump(20);
    }
    Stop(ctl, SIGTERM);
    const std::string said = testutil::ReadBytes(dir.File("ctl.out"));
    if (!answered) {
      EXPECT_NE(fault.find("not live, its stamps cannot be put on the runner's timeline"), std::string::npos)
          << "fault: '" << fault << "'\n" << said;
    } else {
      EXPECT_EQ(fault.find("not live"), std::string::npos) << fault;
    }
  }
}

}  // namespace
}  // namespace slb::lab
