// `slb session run` on a pseudo-terminal, as an experimenter meets it (forkpty: the process has a
// real tty, so type-ahead, Ctrl-C from the keyboard (the line discipline sends SIGINT) and
// in-place redraws behave as at a desk). Each test reads the screen and then the database:
//   - keys typed during a trial and the rest are discarded: the next trial waits at its prompt;
//     an Enter during the rest ends the rest (and starts nothing);
//   - the rest is shown as a countdown; the condition banner names the equipment; the live line
//     shows elapsed/limit; the prompt line is not overwritten by the trial's start;
//   - Ctrl-C at the prompt quits with the session closed (session_end event, ended_utc set, exit 0);
//   - Ctrl-C during the countdown starts nothing; during a trial it aborts the trial;
//   - SIGTERM during the rest and SIGHUP during a trial end the run with the session closed
//     (exit 128 + signal); a Ctrl-C or signal never leaves a trial 'running';
//   - the database is free while the session waits at its prompt or rests: another process adds
//     a participant and sets up (and quits) another participant's session (a second session of
//     the same participant is refused, naming the first's pid); while another writer
//     holds it, Enter starts nothing and says who holds it (pid, command), and the refused writer
//     is told the same and how to add a participant.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "store/database.h"
#include "store/file_lock.h"
#include "tests/protocol/fakes.h"
#include "tests/support/pty_terminal.h"
#include "tests/support/subprocess.h"

namespace slb::protocol {
namespace {

const std::string kSlb = SLB_BINARY_DIR "/apps/slb/slb";

// Two trials of 0.4 s at most (the virtual lab in real time), a 1 s countdown and a 2 s rest.
const char* const kProtocol =
    "name = \"pty_demo\"\n"
    "conditions = [\"HOnly\", \"NoComp\"]\n"
    "trials_per_condition = 1\nmax_duration = 0.4\nrest = 2\ncountdown = 1\n"
    "[units]\ntime = \"s\"\nvelocity = \"m/s\"\n[treadmill]\nspeed = 0.04\n"
    "[stop_rules]\nbutton_release = false\nfoot_lift = false\n"
    "[[tasks]]\nname = \"frontal_bow\"\n";

// The terminal at 200 x 50 (tests/support/pty_terminal.h); screen(): everything written.
class Terminal : public slb::testing::PtyTerminal {
 public:
  explicit Terminal(const std::vector<std::string>& argv) : PtyTerminal(argv, 200, 50) {}
  const std::string& screen() const { return output(); }
};

class SessionPtyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    db_path_ = dir_.File("study.db");
    protocol_path_ = dir_.File("pty_demo.toml");
    testing::WriteBytes(protocol_path_, kProtocol);
    store::Database db(db_path_);
    db.AddParticipant(testing::TestParticipant("P01"));
  }
  std::vector<std::string> Command() const {
    // Line mode: these tests read the console's lines (the fixed screen: session_screen_test.cc).
    return {kSlb,  "session",    "run",          "--db",       db_path_, "--participant",
            "P01", "--protocol", protocol_path_, "--line-mode"};
  }
  // The participant's only session, its events and trials.
  struct Stored {
    store::Session session;
    std::vector<store::Event> events;
    std::vector<store::Trial> trials;
  };
  Stored Read() const {
    store::OpenOptions ro;
    ro.read_only = true;
    store::Database db(db_path_, ro);
    Stored s;
    const auto sessions = db.ListSessions("P01");
    EXPECT_EQ(sessions.size(), 1u);
    if (sessions.empty()) return s;
    s.session = sessions.back();
    s.events = db.ListEvents(s.session.id);
    s.trials = db.ListTrials(s.session.id);
    return s;
  }
  static void ExpectClosed(const Stored& s, const std::string& why) {
    EXPECT_TRUE(s.session.ended_utc.has_value()) << "the session was left open";
    ASSERT_FALSE(s.events.empty());
    EXPECT_EQ(s.events.back().kind, "session_end");
    EXPECT_NE(s.events.back().detail.find(why), std::string::npos) << s.events.back().detail;
    for (const auto& t : s.trials) EXPECT_NE(t.status, model::TrialStatus::kRunning) << "trial " << t.id << " left running";
  }

  testing::TempDir dir_;
  std::string db_path_, protocol_path_;
};

TEST_F(SessionPtyTest, TypeAheadIsDiscardedAndTheRestCountsDown) {
  Terminal t(Command());
  ASSERT_TRUE(t.started());
  ASSERT_TRUE(t.WaitFor("=== HOnly: no backpack ===")) << t.screen();
  ASSERT_TRUE(t.WaitFor("Enter = start trial 1")) << t.screen();
  t.Drain(0.2);
  t.Type("\r");
  ASSERT_TRUE(t.WaitFor("running trial 1, attempt 1")) << t.screen();
  t.Type("\r");  // typed ahead during the trial
  ASSERT_TRUE(t.WaitFor("t 0.")) << t.screen();
  EXPECT_TRUE(t.WaitFor("/0.4 s")) << "elapsed/limit on the live line:\n" << t.screen();
  // Stream health from what is recorded: the virtual lab's 100 Hz motion capture and the weight
  // of a 73.7 kg participant on the plates (HOnly: no backpack), 723 N = 73.7 kg x 9.81 m/s^2.
  EXPECT_TRUE(t.WaitFor("mocap 100 Hz, 0 occluded  plates ")) << t.screen();
  const std::size_t plates = t.screen().rfind("plates ");
  ASSERT_NE(plates, std::string::npos);
  const double load_n = std::atof(t.screen().c_str() + plates + 7);
  EXPECT_NEAR(load_n, 73.7 * 9.81, 0.03 * 73.7 * 9.81) << t.screen().substr(plates, 20);
  ASSERT_TRUE(t.WaitFor("rest 2 s")) << t.screen();
  EXPECT_TRUE(t.WaitFor("(Enter or Ctrl-C ends the rest)")) << t.screen();
  // The Enter typed during the trial was discarded when the rest began: it does not end it.
  const std::size_t rest_shown = t.screen().size();
  t.Drain(0.3);
  EXPECT_EQ(t.screen().find("rest ended early", rest_shown), std::string::npos) << t.screen();
  const std::size_t before_prompt = t.screen().size();
  t.Type("\r\r");  // Enter during the rest ends it at once (the second Enter is discarded too)
  ASSERT_TRUE(t.WaitFor("rest ended early", 1.0, before_prompt)) << t.screen();
  ASSERT_TRUE(t.WaitFor("=== NoComp: backpack on, arms held still  (equipment change) ===", 5, before_prompt)) << t.screen();
  ASSERT_TRUE(t.WaitFor("Enter = start trial 2", 5, before_prompt)) << t.screen();
  // The three Enters typed ahead were discarded: nothing starts.
  t.Drain(1.5);
  EXPECT_EQ(t.screen().find("running trial 2", before_prompt), std::string::npos) << t.screen();
  t.Type("q\r");
  EXPECT_EQ(t.Exit(), 0) << t.screen();
  // The prompt line is never continued by the trial's start line.
  EXPECT_EQ(t.screen().find("quit running"), std::string::npos) << t.screen();
  EXPECT_EQ(t.screen().find("> running"), std::string::npos) << t.screen();
  const Stored s = Read();
  ASSERT_EQ(s.trials.size(), 1u);
  EXPECT_EQ(s.trials[0].status, model::TrialStatus::kCompleted);
  ExpectClosed(s, "operator quit");
}

TEST_F(SessionPtyTest, CtrlCAtThePromptQuitsWithTheSessionClosed) {
  Terminal t(Command());
  ASSERT_TRUE(t.WaitFor("Enter = start trial 1")) << t.screen();
  t.Drain(0.2);
  t.Type("\x03");  // Ctrl-C: the line discipline sends SIGINT
  EXPECT_EQ(t.Exit(), 0) << t.screen();
  EXPECT_NE(t.screen().find("interrupted: quit"), std::string::npos) << t.screen();
  const Stored s = Read();
  EXPECT_TRUE(s.trials.empty());
  ExpectClosed(s, "operator quit");
}

TEST_F(SessionPtyTest, CtrlCInTheCountdownStartsNothingAndDuringATrialAbortsIt) {
  Terminal t(Command());
  ASSERT_TRUE(t.WaitFor("Enter = start trial 1")) << t.screen();
  t.Drain(0.2);
  t.Type("\r");
  ASSERT_TRUE(t.WaitFor("starting in 1 s")) << t.screen();
  std::size_t at = t.screen().size();
  t.Type("\x03");
  ASSERT_TRUE(t.WaitFor("countdown interrupted: trial 1 not started", 5, at)) << t.screen();
  ASSERT_TRUE(t.WaitFor("Enter = start trial 1", 5, at)) << t.screen();
  t.Drain(0.2);
  // Now run it and abort it while the belt runs.
  at = t.screen().size();
  t.Type("\r");
  ASSERT_TRUE(t.WaitFor("running trial 1, attempt 1", 5, at)) << t.screen();
  t.Type("\x03");
  ASSERT_TRUE(t.WaitFor("-> aborted: operator_abort", 5, at)) << t.screen();
  at = t.screen().size();
  ASSERT_TRUE(t.WaitFor("aborted; Enter runs this trial again", 5, at)) << t.screen();
  ASSERT_TRUE(t.WaitFor("Enter = start trial 1", 5, at)) << t.screen();
  EXPECT_NE(t.screen().find(", attempt 2 ", at), std::string::npos) << t.screen();
  // No redo is offered for an aborted trial (Enter already runs it again).
  EXPECT_EQ(t.screen().find("r = redo", at), std::string::npos) << t.screen();
  t.Drain(0.2);
  t.Type("q\r");
  EXPECT_EQ(t.Exit(), 0) << t.screen();
  const Stored s = Read();
  ASSERT_EQ(s.trials.size(), 1u);  // the countdown started nothing
  EXPECT_EQ(s.trials[0].status, model::TrialStatus::kAborted);
  ExpectClosed(s, "operator quit");
}

TEST_F(SessionPtyTest, SigtermInTheRestAndSighupInATrialCloseTheSession) {
  {
    Terminal t(Command());
    ASSERT_TRUE(t.WaitFor("Enter = start trial 1")) << t.screen();
    t.Drain(0.2);
    t.Type("\r");
    ASSERT_TRUE(t.WaitFor("rest 2 s")) << t.screen();
    ::kill(t.pid(), SIGTERM);
    EXPECT_EQ(t.Exit(), 128 + SIGTERM) << t.screen();
    const Stored s = Read();
    ASSERT_EQ(s.trials.size(), 1u);
    EXPECT_EQ(s.trials[0].status, model::TrialStatus::kCompleted);
    ExpectClosed(s, "ended by SIGTERM");
  }
  // A second run resumes at trial 2; SIGHUP (the terminal closed) while it runs.
  Terminal t(Command());
  // The menu line ends with the redo offer; a pty read may split it, so wait for that end.
  ASSERT_TRUE(t.WaitFor("Enter = start trial 2")) << t.screen();
  EXPECT_TRUE(t.WaitFor(
      "r = redo trial 1 (frontal_bow / HOnly / repetition 1 of 1, done in an earlier run) as attempt 2"))
      << t.screen();
  t.Drain(0.2);
  t.Type("\r");
  ASSERT_TRUE(t.WaitFor("running trial 2, attempt 1")) << t.screen();
  ::kill(t.pid(), SIGHUP);
  EXPECT_EQ(t.Exit(), 128 + SIGHUP) << t.screen();
  store::OpenOptions ro;
  ro.read_only = true;
  store::Database db(db_path_, ro);
  const auto sessions = db.ListSessions("P01");
  ASSERT_EQ(sessions.size(), 2u);
  EXPECT_TRUE(sessions[1].ended_utc.has_value());
  const auto trials = db.ListTrials(sessions[1].id);
  ASSERT_EQ(trials.size(), 1u);
  EXPECT_EQ(trials[0].status, model::TrialStatus::kAborted);
  const auto events = db.ListEvents(sessions[1].id);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().kind, "session_end");
  EXPECT_NE(events.back().detail.find("ended by SIGHUP"), std::string::npos) << events.back().detail;
}

TEST_F(SessionPtyTest, TheDatabaseIsFreeAtThePromptAndDuringTheRest) {
  Terminal t(Command());
  ASSERT_TRUE(t.WaitFor("Enter = start trial 1")) << t.screen();
  // At the prompt: a participant added, another participant's session set up and quit.
  const std::string slb = kSlb + " ";
  auto add = [&](const std::string& id) {
    return slb::testing::RunCommand(slb + "participant add --db " + db_path_ + " --id " + id +
                                    " --height 1.7 --mass 70");
  };
  const slb::testing::CommandResult p02 = add("P02");
  EXPECT_EQ(p02.exit_code, 0) << p02.out;
  // ... but not a second session of the same participant (it would offer the same trials).
  const slb::testing::CommandResult same =
      slb::testing::RunCommand("printf 'q\\n' | " + slb + "session run --db " + db_path_ +
                               " --participant P01 --protocol " + protocol_path_ + " --fast");
  EXPECT_EQ(same.exit_code, 2) << same.out;
  EXPECT_NE(same.out.find("participant 'P01' already has a session running on this database (pid " +
                          std::to_string(t.pid()) + " ("),
            std::string::npos)
      << same.out;
  const slb::testing::CommandResult other =
      slb::testing::RunCommand("printf 'q\\n' | " + slb + "session run --db " + db_path_ +
                               " --participant P02 --protocol " + protocol_path_ + " --fast");
  EXPECT_EQ(other.exit_code, 0) << other.out;
  // During the rest.
  t.Type("\r");
  ASSERT_TRUE(t.WaitFor("rest 2 s")) << t.screen();
  const slb::testing::CommandResult p03 = add("P03");
  EXPECT_EQ(p03.exit_code, 0) << p03.out;
  ASSERT_TRUE(t.WaitFor("Enter = start trial 2", 5)) << t.screen();
  t.Drain(0.2);
  // Another writer holds it (this test process): the refused writer is told who and what to do;
  // Enter at the session's prompt starts nothing and says the same.
  {
    const store::FileLock held = store::FileLock::Acquire(db_path_, store::LockPathFor(db_path_));
    const slb::testing::CommandResult refused = add("P04");
    EXPECT_EQ(refused.exit_code, 2) << refused.out;
    EXPECT_NE(refused.out.find("locked by another writer"), std::string::npos) << refused.out;
    EXPECT_NE(refused.out.find("pid " + std::to_string(::getpid()) + " ("), std::string::npos) << refused.out;
    EXPECT_NE(refused.out.find("session_pty_test"), std::string::npos)
        << "the holder's command" << refused.out;
    EXPECT_NE(refused.out.find("`slb participant add`"), std::string::npos) << refused.out;
    const std::size_t at = t.screen().size();
    t.Type("\r");
    ASSERT_TRUE(t.WaitFor("nothing done: ", 10, at)) << t.screen();
    EXPECT_TRUE(t.WaitFor("pid " + std::to_string(::getpid()), 2, at)) << t.screen();
    EXPECT_EQ(t.screen().find("running trial 2", at), std::string::npos) << t.screen();
  }
  // Free again: Enter runs trial 2.
  ASSERT_TRUE(t.WaitFor("Enter = start trial 2", 5, t.screen().rfind("nothing done: "))) << t.screen();
  t.Drain(0.2);
  t.Type("\r");
  ASSERT_TRUE(t.WaitFor("running trial 2, attempt 1")) << t.screen();
  ASSERT_TRUE(t.WaitFor("Enter = finish >")) << t.screen();
  t.Drain(0.2);
  t.Type("\r");
  EXPECT_EQ(t.Exit(), 0) << t.screen();
  store::OpenOptions ro;
  ro.read_only = true;
  store::Database db(db_path_, ro);
  EXPECT_EQ(db.ListParticipants().size(), 3u);  // P01, P02, P03
  const auto sessions = db.ListSessions("P01");
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_TRUE(sessions[0].ended_utc.has_value());
  EXPECT_EQ(db.ListTrials(sessions[0].id).size(), 2u);
  ASSERT_EQ(db.ListSessions("P02").size(), 1u);
  EXPECT_TRUE(db.ListSessions("P02")[0].ended_utc.has_value());
}

}  // namespace
}  // namespace slb::protocol
