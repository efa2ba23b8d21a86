// The experimenter's fixed screen (issue 25), as the experimenter meets it: `slb session run --lab
// lcm` with real slb-lab and slb-controller processes, on a pseudo-terminal of 80 x 24 and of
// 160 x 45, keys typed, the output read by a small terminal emulator of the sequences the screen
// may emit (screen_emulator.h). Checked:
//   - it never scrolls: no line feed, no wrap, no scroll region while the screen is shown, and no
//     sequence the emulator does not know;
//   - the banner's text and colour in each state (READY, COUNTDOWN, RUNNING, STOPPING, REST,
//     FAULT); keys typed during a trial never appear; what is typed at the prompt does;
//   - a stream's rate is green while its process runs and turns red when it is stopped (SIGSTOP
//     slb-lab: mocap red), then the fault says what happened, the belt's state and what to do;
//   - slb-controller killed in a Comp trial: the controller's rate red, the fault text with the
//     arms' and the belt's state and the next step; then the preflight before the retry finds the
//     controller missing (controller_idle) and starts no countdown;
//   - the terminal restored at the end (normal screen, echo and line editing back on).
// Also: --yes --lab lcm refused on a terminal; line mode at 70 columns (no alternate screen, no
// line longer than the terminal) and when piped (no \r, no escape); a resize from 160 to 70
// columns leaves the screen for line mode and a resize back returns to it; the terminal restored
// after Ctrl-C at the prompt and SIGTERM during a trial.
#include <signal.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "store/database.h"
#include "tests/protocol/screen_emulator.h"
#include "tests/support/lab_key_env.h"
#include "tests/support/participant.h"
#include "tests/support/pty_terminal.h"
#include "tests/support/subprocess.h"
#include "tests/support/test_files.h"

namespace slb::protocol {
namespace {

const slb::testing::LabKeyForTests kLabKey;  // every process signs and verifies (SLB_LAB_KEY)
const std::string kApps = std::string(SLB_BINARY_DIR) + "/apps/";
const std::string kSlb = kApps + "slb/slb";

using slb::testing::PtyTerminal;
using testing::ScreenEmulator;

// Three trials of 3 s at most (the stop rules off, so each runs to its time limit), a 1 s
// countdown and a 2 s rest.
const char* const kProtocol =
    "name = \"screen_demo\"\n"
    "conditions = [\"HOnly\", \"NoComp\", \"Comp\"]\n"
    "trials_per_condition = 1\nmax_duration = 3\nrest = 2\ncountdown = 1\n"
    "[units]\ntime = \"s\"\nvelocity = \"m/s\"\n[treadmill]\nspeed = 0.04\n"
    "[stop_rules]\nbutton_release = false\nfoot_lift = false\n"
    "[[tasks]]\nname = \"frontal_bow\"\n";

// The banner's background by state (SGR 41-46), as lib/protocol/screen.h defines the screen.
const std::map<std::string, int> kBannerBackground = {{"READY", 42},    {"COUNTDOWN", 43}, {"RUNNING", 44},
                                                      {"STOPPING", 45}, {"REST", 46},      {"FAULT", 41}};
constexpr int kGreen = 32, kRed = 31;

std::string PrivateUrl(int k) {
  const int port = 11000 + static_cast<int>(getpid() % 1000) * 4 + k;
  return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
}

// The state word of the banner (row 1) and its background, when row 1 holds a whole one.
bool Banner(const ScreenEmulator& e, std::string* state, int* bg) {
  const std::string row = e.Row(1);
  if (row.size() < 3 || row[0] != ' ') return false;
  const std::size_t end = row.find(' ', 1);
  if (end == std::string::npos) return false;
  *state = row.substr(1, end - 1);
  if (kBannerBackground.count(*state) == 0) return false;
  *bg = e.At(1, 2).bg;
  return true;
}

// The left part of the screen (the trial list of a wide screen cut off) as one text, its rows
// joined by spaces: the messages are wrapped at spaces, so a sentence reads whole.
std::string LeftText(const ScreenEmulator& e, int cols, int rows) {
  const std::size_t width =
      cols >= 120 ? static_cast<std::size_t>(cols - 1 - 48) : static_cast<std::size_t>(cols);
  std::string text;
  for (int r = 1; r <= rows; ++r) {
    std::string row = e.Row(r).substr(0, width);
    while (!row.empty() && row.back() == ' ') row.pop_back();
    std::size_t start = row.find_first_not_of(' ');
    if (start == std::string::npos) continue;
    text += row.substr(start) + " ";
  }
  return text;
}

// The colour of a stream's row ("mocap", "controller" ...) in the streams' table (rows 7-13).
int StreamColour(const ScreenEmulator& e, const std::string& stream) {
  for (int r = 7; r <= 13; ++r) {
    const std::string row = e.Row(r);
    if (row.rfind("  " + stream + " ", 0) == 0) return e.At(r, 3).fg;
  }
  return -1;
}

class SessionScreenTest : public ::testing::Test {
 protected:
  void SetUp() override {
    db_path_ = dir_.File("study.db");
    protocol_path_ = dir_.File("screen_demo.toml");
    testutil::WriteBytes(protocol_path_, kProtocol);
    store::Database db(db_path_);
    db.AddParticipant(testutil::TestParticipant("P01"));
  }
  std::vector<std::string> Command(const std::vector<std::string>& more) const {
    std::vector<std::string> argv{kSlb,  "session",    "run",         "--db", db_path_, "--participant",
                                  "P01", "--protocol", protocol_path_};
    argv.insert(argv.end(), more.begin(), more.end());
    return argv;
  }
  void Screen(int cols, int rows, int port);

  testutil::TempDir dir_;
  std::string db_path_, protocol_path_;
};

// One whole session on the screen of cols x rows over LCM with the real processes. The screen is
// read as the terminal receives it, a frame possibly half drawn: every check of it waits.
void SessionScreenTest::Screen(int cols, int rows, int port) {
  const std::string url = PrivateUrl(port);
  pid_t lab = slb::testing::Spawn(
      {kApps + "slb-lab/slb-lab", "--session", "--lcm-url", url, "--duration", "0"}, dir_.File("lab.log"));
  pid_t ctl = slb::testing::Spawn(
      {kApps + "slb-controller/slb-controller", "--session", "--lcm-url", url, "--duration", "0"},
      dir_.File("ctl.log"));
  struct Reap {
    pid_t* pid;
    ~Reap() {
      if (*pid > 0) {
        ::kill(*pid, SIGCONT);
        ::kill(*pid, SIGKILL);
        ::waitpid(*pid, nullptr, 0);
      }
    }
  } reap_lab{&lab}, reap_ctl{&ctl};
  usleep(300000);

  PtyTerminal t(Command({"--lab", "lcm", "--lcm-url", url}), cols, rows);
  ASSERT_TRUE(t.started());
  ScreenEmulator e(cols, rows);
  std::map<std::string, std::set<int>> seen;  // banner states and their backgrounds
  int countdowns = 0;                         // COUNTDOWN banners begun
  std::string last_state;
  bool typed_in_trial_shown = false;
  t.OnOutput([&](const std::string& chunk) {
    e.Feed(chunk);
    std::string state;
    int bg = 0;
    if (Banner(e, &state, &bg)) {
      seen[state].insert(bg);
      if (state == "COUNTDOWN" && last_state != "COUNTDOWN") ++countdowns;
      last_state = state;
    }
    if (e.alternate() && e.Text().find("zqx") != std::string::npos) typed_in_trial_shown = true;
  });
  auto state_is = [&](const std::string& s) {
    std::string state;
    int bg = 0;
    return Banner(e, &state, &bg) && state == s;
  };
  auto says = [&](const std::string& text) {
    return LeftText(e, cols, rows).find(text) != std::string::npos;
  };

  // READY at trial 1, the prompt on its row; what is typed there is shown there.
  ASSERT_TRUE(t.WaitUntil([&] { return state_is("READY") && says("Enter = start trial 1"); }, 15))
      << e.Text() << t.output();
  EXPECT_TRUE(t.WaitUntil([&] { return e.Row(1).find("trial 1 of 3") != std::string::npos; }, 3)) << e.Text();
  EXPECT_TRUE(t.WaitUntil([&] { return says("HOnly: no backpack"); }, 3)) << e.Text();
  t.Drain(0.3);
  ASSERT_TRUE(t.Type("s"));
  EXPECT_TRUE(t.WaitUntil([&] { return e.Row(rows).rfind("> s", 0) == 0; }, 3)) << e.Text();
  ASSERT_TRUE(t.Type("\x7f"));  // Backspace: nothing left to skip
  EXPECT_TRUE(t.WaitUntil([&] { return e.Row(rows).rfind("> s", 0) != 0; }, 3)) << e.Text();

  // Trial 1 (HOnly): countdown, the belt running with every stream green, keys typed never shown.
  ASSERT_TRUE(t.Type("\r"));
  ASSERT_TRUE(t.WaitUntil([&] { return state_is("RUNNING") && StreamColour(e, "mocap") == kGreen; }, 10))
      << e.Text();
  EXPECT_TRUE(t.WaitUntil([&] { return StreamColour(e, "plates") == kGreen; }, 3)) << e.Text();
  ASSERT_TRUE(t.Type("zqx"));
  ASSERT_TRUE(t.WaitUntil([&] { return state_is("REST"); }, 10)) << e.Text();
  // The limit is checked at every bus poll (2 ms): 3.000 s, or a few ms more on a loaded machine.
  EXPECT_TRUE(t.WaitUntil([&] { return says("-> completed: timeout after 3.0"); }, 3)) << e.Text();
  ASSERT_TRUE(t.Type("\r"));  // Enter ends the rest (the keys typed in the trial were discarded)

  // Trial 2 (NoComp): slb-lab stopped (SIGSTOP) while the belt runs: mocap turns red, then the
  // fault says so, the belt's state and what to do next.
  ASSERT_TRUE(t.WaitUntil([&] { return state_is("READY") && says("Enter = start trial 2"); }, 10))
      << e.Text();
  EXPECT_TRUE(t.WaitUntil([&] { return says("NoComp: backpack on, arms held still"); }, 3)) << e.Text();
  t.Drain(0.3);
  ASSERT_TRUE(t.Type("\r"));
  ASSERT_TRUE(t.WaitUntil([&] { return state_is("RUNNING") && StreamColour(e, "mocap") == kGreen; }, 10))
      << e.Text();
  EXPECT_TRUE(t.WaitUntil([&] { return StreamColour(e, "arm status") == kGreen; }, 3)) << e.Text();
  ::kill(lab, SIGSTOP);
  EXPECT_TRUE(t.WaitUntil([&] { return StreamColour(e, "mocap") == kRed; }, 5)) << e.Text();
  ASSERT_TRUE(t.WaitUntil([&] { return state_is("FAULT") && says("Enter = start trial 2"); }, 10))
      << e.Text();
  EXPECT_TRUE(t.WaitUntil([&] { return says("slb-lab stopped publishing"); }, 3)) << e.Text();
  EXPECT_TRUE(t.WaitUntil([&] { return says("Belt:"); }, 3)) << e.Text();
  EXPECT_TRUE(t.WaitUntil([&] { return says("Next: start or restart `slb-lab --session`"); }, 3)) << e.Text();
  ::kill(lab, SIGCONT);
  t.Drain(2.0);               // the lab winds its trial down and is idle again
  ASSERT_TRUE(t.Type("\r"));  // retry
  ASSERT_TRUE(t.WaitUntil([&] { return state_is("REST"); }, 15)) << e.Text();
  ASSERT_TRUE(t.Type("\r"));

  // Trial 3 (Comp): the controller drives the arms; killed mid-trial: its rate red, the fault
  // with the arms' and the belt's state; the retry's preflight finds no controller.
  ASSERT_TRUE(t.WaitUntil([&] { return state_is("READY") && says("Enter = start trial 3"); }, 10))
      << e.Text();
  t.Drain(0.3);
  ASSERT_TRUE(t.Type("\r"));
  ASSERT_TRUE(t.WaitUntil([&] { return state_is("RUNNING") && StreamColour(e, "controller") == kGreen; }, 10))
      << e.Text();
  EXPECT_TRUE(t.WaitUntil([&] { return says("2 x active, driven"); }, 3)) << e.Text();
  ::kill(ctl, SIGKILL);
  ::waitpid(ctl, nullptr, 0);
  ctl = -1;
  EXPECT_TRUE(t.WaitUntil([&] { return StreamColour(e, "controller") == kRed; }, 5)) << e.Text();
  ASSERT_TRUE(t.WaitUntil([&] { return state_is("FAULT") && says("Enter = start trial 3"); }, 10))
      << e.Text();
  EXPECT_TRUE(t.WaitUntil([&] { return says("slb-controller stopped publishing its status"); }, 3))
      << e.Text();
  EXPECT_TRUE(t.WaitUntil(
      [&] { return says("Arms: no commands from slb-controller, so their drivers brake and hold"); }, 3))
      << e.Text();
  EXPECT_TRUE(t.WaitUntil([&] { return says("Belt: stopped, confirmed by its status"); }, 3)) << e.Text();
  EXPECT_TRUE(t.WaitUntil([&] { return says("Next: start or restart `slb-controller --session`"); }, 3))
      << e.Text();
  const int countdowns_before = countdowns;
  t.Drain(0.3);
  ASSERT_TRUE(t.Type("\r"));
  EXPECT_TRUE(t.WaitUntil([&] { return says("trial 3 not started: no controller answered"); }, 10))
      << e.Text();
  EXPECT_TRUE(t.WaitUntil([&] { return says("start `slb-controller --session`"); }, 3)) << e.Text();
  EXPECT_EQ(countdowns, countdowns_before) << "a countdown started without the controller";
  ASSERT_TRUE(t.WaitUntil([&] { return says("Enter = start trial 3"); }, 5)) << e.Text();
  t.Drain(0.3);
  ASSERT_TRUE(t.Type("q\r"));
  EXPECT_EQ(t.Exit(), 0) << t.output();

  // Never scrolled, every sequence known, every state in its colour, nothing typed in a trial shown.
  EXPECT_EQ(e.scrolls(), 0);
  EXPECT_EQ(e.wraps(), 0);
  EXPECT_EQ(e.line_feeds(), 0);
  EXPECT_EQ(e.scroll_regions(), 0);
  EXPECT_TRUE(e.unknown().empty()) << e.unknown().front();
  EXPECT_FALSE(typed_in_trial_shown);
  for (const auto& [state, bg] : kBannerBackground) {
    ASSERT_EQ(seen.count(state), 1u) << state << " never shown";
    EXPECT_EQ(seen[state], std::set<int>{bg}) << state;
  }
  // The terminal restored: the normal screen, echo and line editing on.
  EXPECT_FALSE(e.alternate());
  EXPECT_EQ(e.times_entered(), 1);
  EXPECT_EQ(e.times_left(), 1);
  const termios modes = t.Modes();
  EXPECT_TRUE(modes.c_lflag & ECHO);
  EXPECT_TRUE(modes.c_lflag & ICANON);
  // The log of the run stays on the normal screen after it.
  const std::string after = t.output().substr(t.output().rfind("\033[?1049l"));
  EXPECT_NE(after.find("slb-controller stopped publishing its status"), std::string::npos) << after;

  // What was stored: trial 1 completed, trial 2 faulted then completed, trial 3 faulted.
  store::OpenOptions ro;
  ro.read_only = true;
  store::Database db(db_path_, ro);
  const auto sessions = db.ListSessions("P01");
  ASSERT_EQ(sessions.size(), 1u);
  std::vector<std::pair<int, model::TrialStatus>> trials;
  for (const auto& tr : db.ListTrials(sessions[0].id)) trials.emplace_back(tr.spec.idx, tr.status);
  const std::vector<std::pair<int, model::TrialStatus>> expected = {{0, model::TrialStatus::kCompleted},
                                                                    {1, model::TrialStatus::kIncomplete},
                                                                    {1, model::TrialStatus::kCompleted},
                                                                    {2, model::TrialStatus::kIncomplete}};
  EXPECT_EQ(trials, expected);
}

TEST_F(SessionScreenTest, At80x24) { Screen(80, 24, 0); }

TEST_F(SessionScreenTest, At160x45) { Screen(160, 45, 1); }

TEST_F(SessionScreenTest, YesIsRefusedWithTheLcmLabOnATerminal) {
  PtyTerminal t(Command({"--lab", "lcm", "--yes"}), 160, 45);
  ASSERT_TRUE(t.started());
  EXPECT_EQ(t.Exit(), 2) << t.output();
  EXPECT_NE(t.output().find("--yes is refused with --lab lcm"), std::string::npos) << t.output();
  EXPECT_EQ(t.output().find("\033[?1049h"), std::string::npos) << "the screen was shown";
}

// Line mode below 80 columns: no alternate screen, and no line (a redrawn status line included)
// longer than the terminal, so nothing wraps. The virtual lab in real time.
TEST_F(SessionScreenTest, LineModeAt70Columns) {
  PtyTerminal t(Command({"--lab", "sim"}), 70, 24);
  ASSERT_TRUE(t.WaitFor("Enter = start trial 1")) << t.output();
  t.Drain(0.2);
  ASSERT_TRUE(t.Type("\r"));
  ASSERT_TRUE(t.WaitFor("rest 2 s")) << t.output();
  ASSERT_TRUE(t.Type("\r"));
  ASSERT_TRUE(t.WaitFor("Enter = start trial 2")) << t.output();
  t.Drain(0.2);
  ASSERT_TRUE(t.Type("q\r"));
  EXPECT_EQ(t.Exit(), 0) << t.output();
  EXPECT_EQ(t.output().find("\033[?1049h"), std::string::npos);
  EXPECT_NE(t.output().find("t 1."), std::string::npos) << "the live line" << t.output();
  // Every line redrawn in place (\r): no redraw wider than the terminal (a longer one would wrap and
  // scroll at every redraw). Lines printed once may wrap, as any terminal's lines do.
  std::size_t start = 0;
  const std::string& out = t.output();
  int redraws = 0;
  while (start < out.size()) {
    std::size_t end = out.find('\n', start);
    if (end == std::string::npos) end = out.size();
    std::string line = out.substr(start, end - start);
    start = end + 1;
    if (line.find("\r\033[K") == std::string::npos) continue;
    std::string shown;
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (line[i] == '\r') {
        shown.clear();
        ++redraws;
      } else if (line[i] == '\033' && i + 2 < line.size() && line[i + 1] == '[' && line[i + 2] == 'K') {
        i += 2;  // erase to the end of the line
      } else {
        shown += line[i];
        EXPECT_LE(shown.size(), 69u) << "a line wider than the terminal: " << line;
        if (shown.size() > 69) break;
      }
    }
  }
  EXPECT_GT(redraws, 10) << "the live line, the countdown and the rest are redrawn in place";
}

// Line mode on a terminal (--line-mode at 100 columns): keys typed during the countdown and the
// trial are not echoed into the live line (the terminal's echo is off from the countdown to the
// next prompt, and on again for the prompt's answer), they answer no prompt (the type-ahead
// discard), and the echo is on after the run whether it quit at a prompt or ended by SIGTERM in a
// trial. The pty's echo is the kernel's line discipline: with ECHO on, the keys would be in the output.
TEST_F(SessionScreenTest, LineModeOnATerminalDoesNotEchoKeysTypedDuringATrial) {
  for (const bool sigterm : {false, true}) {
    SCOPED_TRACE(sigterm ? "SIGTERM in a trial" : "quit at the prompt");
    PtyTerminal t(Command({"--lab", "sim", "--line-mode"}), 100, 30);
    ASSERT_TRUE(t.WaitFor("Enter = start trial")) << t.output();  // 1, then 2 (the second run resumes)
    t.Drain(0.2);
    EXPECT_TRUE(t.Modes().c_lflag & ECHO) << "echo at the prompt";
    ASSERT_TRUE(t.Type("\r"));
    ASSERT_TRUE(t.WaitFor("starting in")) << t.output();
    ASSERT_TRUE(t.Type("QJQJ"));  // during the countdown
    ASSERT_TRUE(t.WaitFor("running trial")) << t.output();
    ASSERT_TRUE(t.WaitFor("t 1.")) << t.output();
    EXPECT_FALSE(t.Modes().c_lflag & ECHO) << "echo in the trial";
    EXPECT_TRUE(t.Modes().c_lflag & ICANON) << "line editing kept";
    ASSERT_TRUE(t.Type("ZKZK s\r"));  // during the trial: would skip trial 2 if it were read
    t.Drain(0.3);
    if (sigterm) {
      ::kill(t.pid(), SIGTERM);
      EXPECT_EQ(t.Exit(), 128 + SIGTERM) << t.output();
    } else {
      ASSERT_TRUE(t.WaitFor("Enter = start trial 2", 15)) << t.output();  // the rest not ended by the Enter
      t.Drain(0.2);
      EXPECT_TRUE(t.Modes().c_lflag & ECHO) << "echo at the next prompt";
      ASSERT_TRUE(t.Type("q\r"));
      EXPECT_EQ(t.Exit(), 0) << t.output();
      EXPECT_EQ(t.output().find("  skipped frontal_bow"), std::string::npos)
          << "a key typed in the trial answered" << t.output();
    }
    EXPECT_EQ(t.output().find("\033[?1049h"), std::string::npos) << "line mode, not the screen";
    EXPECT_EQ(t.output().find("QJQJ"), std::string::npos) << "echoed in the countdown: " << t.output();
    EXPECT_EQ(t.output().find("ZKZK"), std::string::npos) << "echoed in the trial: " << t.output();
    const termios modes = t.Modes();
    EXPECT_TRUE(modes.c_lflag & ECHO) << "echo restored at exit";
    EXPECT_TRUE(modes.c_lflag & ICANON);
  }
}

TEST_F(SessionScreenTest, LineModeWhenPiped) {
  const slb::testing::CommandResult r =
      slb::testing::RunCommand("printf '\\nq\\n' | " + kSlb + " session run --db " + db_path_ +
                               " --participant P01 --protocol " + protocol_path_ + " --lab sim --fast");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("-> completed"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find('\r'), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find('\033'), std::string::npos) << r.out;
}

// A resize to 70 columns leaves the screen for line mode (the prompt said again), a resize back
// to 100 columns shows the screen again.
TEST_F(SessionScreenTest, AResizeSwitchesBetweenTheScreenAndLineMode) {
  PtyTerminal t(Command({"--lab", "sim"}), 160, 45);
  ScreenEmulator e(160, 45);
  t.OnOutput([&](const std::string& chunk) { e.Feed(chunk); });
  ASSERT_TRUE(t.WaitUntil([&] { return e.alternate() && e.Find("Enter = start trial 1") > 0; }))
      << t.output();
  const std::size_t at = t.output().size();
  t.Resize(70, 24);
  ASSERT_TRUE(t.WaitUntil([&] { return !e.alternate(); }, 5)) << t.output();
  EXPECT_TRUE(t.WaitFor("Enter = start trial 1", 5, at)) << t.output();
  e.Resize(100, 30);
  t.Resize(100, 30);
  ASSERT_TRUE(t.WaitUntil([&] { return e.alternate() && e.Find("Enter = start trial 1") > 0; }, 5))
      << t.output();
  EXPECT_EQ(e.times_entered(), 2);
  ASSERT_TRUE(t.Type("q\r"));
  EXPECT_EQ(t.Exit(), 0) << t.output();
  EXPECT_FALSE(e.alternate());
}

// The terminal restored however the run ends: Ctrl-C at the prompt (quit), SIGTERM during a trial
// (the trial aborted, exit 128 + 15).
TEST_F(SessionScreenTest, TheTerminalIsRestoredAfterCtrlCAndSigterm) {
  for (const bool sigterm : {false, true}) {
    SCOPED_TRACE(sigterm ? "SIGTERM in a trial" : "Ctrl-C at the prompt");
    PtyTerminal t(Command({"--lab", "sim"}), 100, 30);
    ScreenEmulator e(100, 30);
    t.OnOutput([&](const std::string& chunk) { e.Feed(chunk); });
    ASSERT_TRUE(t.WaitUntil([&] { return e.alternate() && e.Find("Enter = start trial") > 0; }))
        << t.output();
    t.Drain(0.2);
    if (sigterm) {
      ASSERT_TRUE(t.Type("\r"));
      ASSERT_TRUE(t.WaitUntil([&] { return e.Row(1).rfind(" RUNNING ", 0) == 0; })) << e.Text();
      ::kill(t.pid(), SIGTERM);
      EXPECT_EQ(t.Exit(), 128 + SIGTERM) << t.output();
    } else {
      ASSERT_TRUE(t.Type("\x03"));
      EXPECT_EQ(t.Exit(), 0) << t.output();
    }
    EXPECT_FALSE(e.alternate());
    EXPECT_EQ(e.times_left(), 1);
    const termios modes = t.Modes();
    EXPECT_TRUE(modes.c_lflag & ECHO);
    EXPECT_TRUE(modes.c_lflag & ICANON);
    EXPECT_NE(t.output().find("\033[?25h", t.output().rfind("\033[?1049l") - 16), std::string::npos)
        << "the cursor shown again";
  }
}

}  // namespace
}  // namespace slb::protocol
