// The whole lab topology on real sockets (issue 10): slb-lab --session --arms kortex serves each
// simulated arm over Kortex, slb-controller --session --arm-backend kortex drives them with
// KortexGen3Driver, and `slb session run --lab lcm` records a one-trial Comp protocol (a frontal
// bow, 2 s). The same protocol, participant and seed run again with the arms over LCM (--arms sim,
// --arm-backend sim); the recorded arm motion of the two sessions must agree within kToleranceRad.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "store/database.h"
#include "store/sample_io.h"
#include "tests/support/lab_key_env.h"
#include "tests/support/participant.h"
#include "tests/support/subprocess.h"
#include "tests/support/test_files.h"

namespace slb::lab {
namespace {

// Every process this test starts signs and verifies with a fresh lab key (SLB_LAB_KEY).
const slb::testing::LabKeyForTests kLabKey;


namespace fs = std::filesystem;
const std::string kApps = std::string(SLB_BINARY_DIR) + "/apps/";

// The arm motion of the two backends, J1-J4, on each trial's own clock (time since start_utime),
// compared two ways. Measured 2026-12-15 on the 2-core development VM at load average 10-19
// (8 Kortex sessions, 8 pairs of sim sessions; lib/drivers/README.md):
//   - How each session's arms followed their own commands (recorded arm_status against recorded
//     arm_command): this is what the transport decides. Behind the simulated drivers over LCM the
//     arms tracked within 1.4e-3..1.4e-2 rad rms (J1, the worst joint; max up to 2.2e-2 rad); over
//     Kortex within 1.4e-3..3.5e-3 rad rms, max <= 9.2e-3 rad. Over Kortex the controller reads
//     the answer to the previous Refresh (one cycle older) and the wire has no acceleration (the
//     virtual arm's feed-forward is the commanded velocity's change, gen3/kortex_endpoint.h).
//     kTrackingRmsRad = 0.01 rad and kTrackingMaxRad = 0.03 rad: about three times the Kortex
//     worst, near the sim backend's own worst. A sign, unit or wrap error on the Kortex path
//     (feedback or command) breaks the tracking by far more.
//   - The trajectories of the two sessions. Both are closed loops through the participant over LCM
//     and wall-clock 1 kHz loops in three processes on a loaded machine, so they part run to run:
//     the sim backend against itself (DISABLED_SimAgainstSim) by up to 0.275 rad max, 0.165 rad
//     rms (J4, travel 0.23-0.47 rad); Kortex against sim by up to 0.22 rad max, 0.112 rad rms.
//     A tolerance cannot be tighter than that scatter: kTrajectoryRmsRad = 0.25 rad rms per joint
//     only says it is the same trial (the arms' own difference, tick by tick and without the
//     scatter, is bounded in one process: 2.4e-3 rad, kortex_lab_step_test.cc).
constexpr double kTrackingRmsRad = 0.01;
constexpr double kTrackingMaxRad = 0.03;
constexpr double kTrajectoryRmsRad = 0.25;

std::string PrivateUrl(int salt) {
  const int port = 9000 + static_cast<int>(getpid() % 1000) * 2 + salt;
  return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
}

void WriteProtocol(const std::string& path) {
  std::ofstream f(path);
  f << "name = \"kortex_lcm\"\n"
       "description = \"one frontal bow in Comp, 2 s\"\n"
       "conditions = [\"Comp\"]\n"
       "trials_per_condition = 1\nmax_duration = 2\nrest = 0\ncountdown = 0\n"
       "[units]\ntime = \"s\"\nvelocity = \"m/s\"\n"
       "[treadmill]\nspeed = 0.04\ndirection = \"backward\"\n"
       "[stop_rules]\nbutton_release = true\nfoot_lift = true\n"
       "[[tasks]]\nname = \"frontal_bow\"\nstance = \"feet side by side\"\ndescription = \"keep the button "
       "pressed\"\n";
}

// The virtual arms' lab config on loopback addresses of this test's own (127.0.<n>.2 and .3), with
// its credentials file (mode 600). A generous feedback budget: a late answer on the loaded test
// machine is counted, not a fault (the fault paths have their own tests).
std::string WriteLabConfig(const testutil::TempDir& dir, std::vector<std::string>* addresses) {
  const std::string net = "127.0." + std::to_string(20 + getpid() % 200) + ".";
  *addresses = {net + "2", net + "3"};
  std::ofstream(dir.File("cred.toml")) << "username = \"admin\"\npassword = \"kortex-test\"\n";
  fs::permissions(dir.File("cred.toml"), fs::perms::owner_read | fs::perms::owner_write);
  std::ofstream(dir.File("lab.toml"))
      << "credentials = \"cred.toml\"\n[kortex]\ntcp_port = 10000\nudp_port = 10001\n"
         "connection_inactivity_timeout_ms = 2000\n[driver]\nfeedback_budget_ms = 50\n"
         "[[arm]]\nmount = \"left\"\naddress = \""
      << (*addresses)[0] << "\"\n[[arm]]\nmount = \"right\"\naddress = \"" << (*addresses)[1] << "\"\n";
  return dir.File("lab.toml");
}

// Waits until something listens on address:10000 (the lab's endpoint), at most 20 s.
bool WaitForListener(const std::string& address) {
  for (int i = 0; i < 200; ++i) {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_port = htons(10000);
    inet_pton(AF_INET, address.c_str(), &sa.sin_addr);
    const bool up = connect(fd, reinterpret_cast<const sockaddr*>(&sa), sizeof sa) == 0;
    close(fd);
    if (up) return true;
    usleep(100000);
  }
  return false;
}

nlohmann::json StopAndRead(pid_t pid, const std::string& file) {
  kill(pid, SIGTERM);
  EXPECT_TRUE(slb::testing::WaitSucceeded(pid)) << file;
  return slb::testing::ReadSummaryJson(file);
}

struct Session {
  int exit_code{-1};
  std::string out;
  nlohmann::json lab, controller;
  std::vector<store::ArmJointSample> arms;        // the Comp trial's arm_status rows
  std::vector<store::ArmCommandSample> commands;  // and its arm_command rows
  std::string trial_status;
  std::int64_t start_utime{0};  // the trial's start on the session clock (the rows' clock)
};

Session RunSession(const testutil::TempDir& dir, const std::string& name, bool kortex, int salt) {
  const std::string db_path = dir.File(name + ".db");
  {
    store::Database db(db_path);
    db.AddParticipant(testutil::TestParticipant("P01"));
  }
  const std::string url = PrivateUrl(salt);
  const std::string protocol = dir.File("protocol.toml");
  WriteProtocol(protocol);
  std::vector<std::string> lab_argv = {
      kApps + "slb-lab/slb-lab", "--session", "--lcm-url", url, "--duration", "0", "--summary-json"};
  std::vector<std::string> ctl_argv = {kApps + "slb-controller/slb-controller",
                                       "--session",
                                       "--lcm-url",
                                       url,
                                       "--duration",
                                       "0",
                                       "--summary-json"};
  std::vector<std::string> addresses;
  if (kortex) {
    const std::string config = WriteLabConfig(dir, &addresses);
    lab_argv.insert(lab_argv.end(), {"--arms", "kortex", "--lab-config", config});
    ctl_argv.insert(ctl_argv.end(), {"--arm-backend", "kortex", "--lab-config", config});
  }
  Session s;
  const pid_t lab = testing::Spawn(lab_argv, dir.File(name + "_lab.json"));
  if (kortex) {  // the endpoints listen before the controller connects
    for (const std::string& a : addresses) EXPECT_TRUE(WaitForListener(a)) << a;
  } else {
    usleep(300000);
  }
  const pid_t ctl = testing::Spawn(ctl_argv, dir.File(name + "_ctl.json"));
  usleep(1500000);  // the controller set up (and, over Kortex, its arms activated) before the trial
  const testing::CommandResult run = testing::RunCommand(
      testing::Answering(2, kApps + "slb/slb session run --db " + db_path + " --participant P01 --protocol " +
                                protocol + " --lab lcm --lcm-url '" + url + "' --seed 7"));
  s.exit_code = run.exit_code;
  s.out = run.out;
  s.controller = StopAndRead(ctl, dir.File(name + "_ctl.json"));
  s.lab = StopAndRead(lab, dir.File(name + "_lab.json"));
  store::Database db(db_path, store::OpenOptions{.read_only = true});
  for (const store::Session& session : db.ListSessions("P01")) {
    for (const store::Trial& t : db.ListTrials(session.id)) {
      s.trial_status = model::TrialStatusName(t.status);
      if (t.status != model::TrialStatus::kCompleted) continue;
      s.arms = store::ReadArmJoints(&db, t.id);
      s.commands = store::ReadArmCommand(&db, t.id);
      s.start_utime = t.spec.start_utime.value_or(0);
    }
  }
  return s;
}

// Arm a's J1-J4 as (time since the trial's start, s; q).
struct Track {
  std::vector<double> t_s;
  std::vector<std::array<double, 4>> q;
};

Track ArmTrack(const Session& s, int arm) {
  Track track;
  const std::int64_t t0 = s.start_utime;
  for (const store::ArmJointSample& r : s.arms) {
    if (r.arm != arm) continue;
    track.t_s.push_back((r.utime - t0) * 1e-6);
    track.q.push_back({r.q_rad[0], r.q_rad[1], r.q_rad[2], r.q_rad[3]});
  }
  return track;
}

// Arm a's commanded J1-J4 on the same clock.
Track CommandTrack(const Session& s, int arm) {
  Track track;
  for (const store::ArmCommandSample& r : s.commands) {
    if (r.arm != arm) continue;
    track.t_s.push_back((r.utime - s.start_utime) * 1e-6);
    track.q.push_back({r.q_rad[0], r.q_rad[1], r.q_rad[2], r.q_rad[3]});
  }
  return track;
}

// `b` linearly interpolated at time t (inside its span).
std::array<double, 4> At(const Track& b, double t) {
  const auto it = std::lower_bound(b.t_s.begin(), b.t_s.end(), t);
  const std::size_t i =
      static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(it - b.t_s.begin(), 1, b.t_s.size() - 1));
  const double w = std::clamp((t - b.t_s[i - 1]) / std::max(1e-9, b.t_s[i] - b.t_s[i - 1]), 0.0, 1.0);
  std::array<double, 4> q;
  for (int j = 0; j < 4; ++j) q[j] = (1 - w) * b.q[i - 1][j] + w * b.q[i][j];
  return q;
}

// |b - a| over the span both recorded, per arm and joint (J1-J4); travel: a's largest excursion.
struct Difference {
  std::array<std::array<double, 4>, 2> max{}, rms{}, travel{};
};

void Compare(const Track& a, const Track& b, int arm, Difference* d_out) {
  Difference& d = *d_out;
  {
    EXPECT_GT(a.t_s.size(), 1500u) << "arm " << arm;  // ~1 kHz over the 2 s trial
    EXPECT_GT(b.t_s.size(), 1500u) << "arm " << arm;
    if (a.t_s.size() < 2 || b.t_s.size() < 2) return;
    const double from = std::max(a.t_s.front(), b.t_s.front()), to = std::min(a.t_s.back(), b.t_s.back());
    std::array<double, 4> sum{};
    long n = 0;
    for (std::size_t i = 0; i < a.t_s.size() && a.t_s[i] <= to; ++i) {
      if (a.t_s[i] < from) continue;
      const std::array<double, 4> qb = At(b, a.t_s[i]);
      for (int j = 0; j < 4; ++j) {
        const double e = std::abs(qb[j] - a.q[i][j]);
        d.max[arm][j] = std::max(d.max[arm][j], e);
        sum[j] += e * e;
        d.travel[arm][j] = std::max(d.travel[arm][j], std::abs(a.q[i][j] - a.q[0][j]));
      }
      ++n;
    }
    for (int j = 0; j < 4; ++j) d.rms[arm][j] = std::sqrt(sum[j] / std::max(1L, n));
  }
}

// Recorded motion of b against a's.
Difference Compare(const Session& sa, const Session& sb) {
  Difference d;
  for (int arm = 0; arm < 2; ++arm) Compare(ArmTrack(sa, arm), ArmTrack(sb, arm), arm, &d);
  return d;
}

// How a session's arms tracked their own commands: measured against commanded.
Difference Tracking(const Session& s) {
  Difference d;
  for (int arm = 0; arm < 2; ++arm) Compare(CommandTrack(s, arm), ArmTrack(s, arm), arm, &d);
  return d;
}

// Not a test: the run-to-run scatter the trajectory tolerance is set from (run it with
// --gtest_also_run_disabled_tests).
TEST(KortexLcmSession, DISABLED_SimAgainstSim) {
  const testutil::TempDir dir;
  const Session a = RunSession(dir, "sim1", false, 0);
  const Session b = RunSession(dir, "sim2", false, 1);
  const Difference d = Compare(a, b), ta = Tracking(a), tb = Tracking(b);
  for (int arm = 0; arm < 2; ++arm) {
    for (int j = 0; j < 4; ++j) {
      std::printf(
          "sim vs sim, arm %d J%d: travel %.4f rad, max %.2e rad, rms %.2e rad; tracking rms %.2e / %.2e "
          "rad\n",
          arm, j + 1, d.travel[arm][j], d.max[arm][j], d.rms[arm][j], ta.rms[arm][j], tb.rms[arm][j]);
    }
  }
}

TEST(KortexLcmSession, CompTrialOverKortexMovesTheArmsAsOverLcm) {
  const testutil::TempDir dir;
  const Session sim = RunSession(dir, "sim", /*kortex=*/false, 0);
  const Session kortex = RunSession(dir, "kortex", /*kortex=*/true, 1);
  std::printf("sim: %s\nlab %s\ncontroller %s\n", sim.out.c_str(), sim.lab.dump().c_str(),
              sim.controller.dump().c_str());
  std::printf("kortex: %s\nlab %s\ncontroller %s\n", kortex.out.c_str(), kortex.lab.dump().c_str(),
              kortex.controller.dump().c_str());
  ASSERT_EQ(sim.exit_code, 0) << sim.out;
  ASSERT_EQ(kortex.exit_code, 0) << kortex.out;
  ASSERT_EQ(kortex.trial_status, "completed");
  ASSERT_EQ(sim.trial_status, "completed");

  // The Kortex session really ran over Kortex: the controller drove both arms through its drivers
  // (no faults, nothing lost beyond a loaded machine's late answers), the lab served them.
  ASSERT_TRUE(kortex.controller.contains("kortex")) << kortex.controller.dump();
  EXPECT_EQ(kortex.controller["arm_backend"], "kortex");
  EXPECT_EQ(kortex.controller["trials"].get<long>(), 1);
  EXPECT_EQ(kortex.controller["hold_reasons"]["qp_failed"].get<long>(), 0);
  for (const auto& arm : kortex.controller["kortex"]["arms"]) {
    SCOPED_TRACE(arm.dump());
    EXPECT_GT(arm["refresh_per_s"].get<double>(), 800.0);
    EXPECT_LT(arm["lost"].get<double>(), 0.02 * arm["frames_sent"].get<double>());
    // Without a fault every lost answer was a cycle of some gap, bridged by the last command
    // (issue 21; bridged also counts the "not yet" answers of the servoing transition).
    EXPECT_LE(arm["gaps"].get<double>(), arm["lost"].get<double>());
    EXPECT_GE(arm["bridged"].get<double>(), arm["lost"].get<double>());
    EXPECT_GE(arm["longest_gap_ms"].get<double>(), 0.0);
  }
  EXPECT_EQ(kortex.controller["kortex"]["fault"], "");
  EXPECT_EQ(sim.controller["arm_backend"], "sim");

  // The recorded motion, arm by arm, over the span both recorded.
  const Difference d = Compare(sim, kortex), ts = Tracking(sim), tk = Tracking(kortex);
  for (int a = 0; a < 2; ++a) {
    for (int j = 0; j < 4; ++j) {
      std::printf(
          "arm %d J%d: travel %.4f rad; kortex vs sim max %.2e rad, rms %.2e rad; tracking rms sim %.2e, "
          "kortex %.2e rad (max %.2e, %.2e rad)\n",
          a, j + 1, d.travel[a][j], d.max[a][j], d.rms[a][j], ts.rms[a][j], tk.rms[a][j], ts.max[a][j],
          tk.max[a][j]);
      EXPECT_LE(tk.rms[a][j], kTrackingRmsRad) << "arm " << a << " J" << j + 1;
      EXPECT_LE(tk.max[a][j], kTrackingMaxRad) << "arm " << a << " J" << j + 1;
      EXPECT_LE(d.rms[a][j], kTrajectoryRmsRad) << "arm " << a << " J" << j + 1;
    }
    EXPECT_GT(d.travel[a][0], 0.1) << "arm " << a;   // the arms move: the comparison means something
    EXPECT_GT(tk.travel[a][0], 0.1) << "arm " << a;  // and were commanded to
  }
}

}  // namespace
}  // namespace slb::lab
