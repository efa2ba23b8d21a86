// The built `slb` binary: `session status --json` shape and counts on a database filled by the
// runner, `--help`, and bad input (unknown participant, malformed protocol, a file that is not a
// database, bad options) exits non-zero and leaves the database file byte-for-byte unchanged.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <nlohmann/json.hpp>

#include "protocol/session_runner.h"
#include "store/sample_io.h"
#include "tests/protocol/fakes.h"
#include "tests/support/subprocess.h"

namespace slb::protocol {
namespace {

using testing::FakeExecutor;
using testing::ReadBytes;
using testing::ScriptedConsole;
using A = OperatorAction;

const std::string kSlb = SLB_BINARY_DIR "/apps/slb/slb";
const std::string kProtocolsDir = SLB_TEST_PROTOCOLS_DIR;

using Result = slb::testing::CommandResult;

// Runs `slb <args>` with stderr folded into the output.
Result Slb(const std::string& args) { return slb::testing::RunCommand(kSlb + " " + args); }

class SessionCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    db_path_ = dir_.File("study.db");
    store::Database db(db_path_);
    db.AddParticipant(testing::TestParticipant("P01"));
    db.AddParticipant(testing::TestParticipant("P02"));
    // P01: trial 0 completed (button release, 2.5 s), 1 skipped, 2 faulted, then quit.
    store::Recorder recorder(&db);
    ScriptedConsole console({A::kStart, A::kSkip, A::kStart, A::kQuit});
    FakeExecutor executor(5);
    executor.Script({{model::StopReason::kButtonRelease, 2.5, ""}, {model::StopReason::kFault, 0.25, "arm lost"}});
    RunnerOptions options;
    options.real_time = false;
    SessionRunner runner(&db, &recorder, &executor, &console, options);
    runner.Run(LoadProtocol(kProtocolsDir + "/balance_study.toml"), "P01");
  }

  testing::TempDir dir_;
  std::string db_path_;
};

TEST_F(SessionCliTest, StatusJsonShape) {
  const Result r = Slb("session status --db " + db_path_ + " --participant P01 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);  // exactly one object
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["participant"], "P01");
  EXPECT_EQ(j["total"], 30);
  EXPECT_EQ(j["completed"], 1);
  EXPECT_EQ(j["skipped"], 1);
  EXPECT_EQ(j["incomplete"], 1);
  EXPECT_EQ(j["remaining"], 28);
  ASSERT_EQ(j["trials"].size(), 30u);
  const auto& t0 = j["trials"][0];
  for (const char* key : {"index", "task", "condition", "repetition", "status", "stop_reason", "duration_s"}) {
    EXPECT_TRUE(t0.contains(key)) << key;
  }
  EXPECT_EQ(t0["index"], 0);
  EXPECT_EQ(t0["trial"], 1);  // the number the prompt and `session status` show
  EXPECT_EQ(t0["task"], "frontal_bow");
  EXPECT_EQ(t0["condition"], "HOnly");
  EXPECT_EQ(t0["repetition"], 1);
  EXPECT_EQ(t0["status"], "completed");
  EXPECT_EQ(t0["stop_reason"], "button_release");
  EXPECT_DOUBLE_EQ(t0["duration_s"].get<double>(), 2.5);
  EXPECT_EQ(j["trials"][1]["status"], "skipped");
  EXPECT_EQ(j["trials"][2]["status"], "incomplete");
  EXPECT_EQ(j["trials"][2]["stop_reason"], "fault");
  EXPECT_EQ(j["trials"][3]["status"], "pending");
  EXPECT_TRUE(j["trials"][3]["stop_reason"].is_null());
  EXPECT_EQ(j["trials"][29]["task"], "lateral_bow");
  EXPECT_EQ(j["trials"][29]["condition"], "Comp");
  EXPECT_EQ(j["trials"][29]["repetition"], 5);

  // A participant without sessions: everything pending under the default protocol.
  const Result fresh = Slb("session status --db " + db_path_ + " --participant P02 --json");
  ASSERT_EQ(fresh.exit_code, 0) << fresh.out;
  const auto k = nlohmann::json::parse(fresh.out);
  EXPECT_EQ(k["remaining"], 30);
  EXPECT_EQ(k["completed"], 0);

  const Result text = Slb("session status --db " + db_path_ + " --participant P01");
  ASSERT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("button_release"), std::string::npos) << text.out;
  // One numbering: the text's first column is the trial as the prompt numbers it, 1..30.
  EXPECT_NE(text.out.find("\ntrial task"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("\n    1 frontal_bow"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("\n   30 lateral_bow"), std::string::npos) << text.out;
}

TEST_F(SessionCliTest, Help) {
  for (const char* args : {"session --help", "session run --help", "session status --help", "simulate-study --help"}) {
    const Result r = Slb(args);
    EXPECT_EQ(r.exit_code, 0) << args;
    EXPECT_NE(r.out.find("usage"), std::string::npos) << args;
  }
}

TEST_F(SessionCliTest, BadInputLeavesTheDatabaseUnchanged) {
  const std::string bad_protocol = dir_.File("bad.toml");
  std::string demo = ReadBytes(kProtocolsDir + "/short_demo.toml");
  demo.replace(demo.find("\"NoComp\""), 8, "\"Sideways\"");
  testing::WriteBytes(bad_protocol, demo);
  const std::string not_db = dir_.File("notes.db");
  testing::WriteBytes(not_db, "these are my notes, not a database\n");
  const std::string before = ReadBytes(db_path_);
  const std::string not_db_before = ReadBytes(not_db);
  struct Case {
    std::string args;
    std::string expect;  // part of the message
  };
  const std::vector<Case> cases = {
      {"session run --db " + db_path_ + " --participant P99 --yes --fast", "no participant 'P99'"},
      {"session run --db " + db_path_ + " --participant P01 --yes --protocol " + bad_protocol,
       "bad.toml:5: conditions: unknown condition"},
      {"session run --db " + db_path_ + " --participant P01 --lab moon", "--lab"},
      // A real lab is never unattended: refused before any lab is asked, naming why.
      {"session run --db " + db_path_ + " --participant P01 --lab lcm --yes",
       "--yes is refused with --lab lcm: the lab's processes drive a real belt and real arms"},
      {"session run --db " + db_path_ + " --participant P01 --seed -3", "--seed"},
      {"session run --db " + db_path_ + " --participant P01 --bogus", "bogus"},
      {"session run --db " + db_path_, "participant"},
      {"session status --db " + db_path_ + " --participant P99 --json", "no participant 'P99'"},
      {"session status --db " + db_path_ + " --participant P01 --protocol " + bad_protocol,
       "bad.toml:5: conditions: unknown condition"},
      {"session run --db " + not_db + " --participant P01 --yes --fast", "notes.db"},
      {"session status --db " + not_db + " --participant P01", "notes.db"},
      {"session run --db " + dir_.File("missing.db") + " --participant P01", "no such database"},
      {"session frobnicate", "unknown sub-command"},
      {"simulate-study --participants 0 --seed 1 --db " + db_path_, "--participants"},
      {"simulate-study --participants 2 --seed 1 --db " + db_path_ + " --protocol " + bad_protocol,
       "bad.toml:5: conditions: unknown condition"},
  };
  for (const auto& c : cases) {
    const Result r = Slb(c.args);
    EXPECT_NE(r.exit_code, 0) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_EQ(ReadBytes(db_path_), before) << c.args;
    EXPECT_EQ(ReadBytes(not_db), not_db_before) << c.args;
  }
  EXPECT_FALSE(std::filesystem::exists(dir_.File("missing.db")));
}


// A simulated study is deterministic for its seed whatever the number of workers, and every
// stream of every trial is stored (no rejected mocap rows: the marker mirror ids match).
TEST(SimulateStudyCliTest, DeterministicAcrossJobs) {
  testing::TempDir dir;
  const Result probe = Slb("simulate-study --participants 1 --seed 1 --db " + dir.File("probe.db") +
                           " --protocol " + kProtocolsDir + "/short_demo.toml");
  if (probe.out.find("not available") != std::string::npos) GTEST_SKIP() << "no virtual lab in this build";
  ASSERT_EQ(probe.exit_code, 0) << probe.out;
  auto summary = [&](const std::string& path) {
    store::OpenOptions ro;
    ro.read_only = true;
    store::Database db(path, ro);
    // Per trial (participants by id, then sessions, then idx and attempt): what was stored.
    std::vector<std::string> rows;
    auto text = [](double v) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.17g", v);
      return std::string(buf);
    };
    for (const store::Participant& p : db.ListParticipants()) {
      for (const store::Session& session : db.ListSessions(p.id)) {
        for (const store::Trial& t : db.ListTrials(session.id)) {
          const std::int64_t mocap = store::CountSamples(&db, store::Stream::kMocap, t.id);
          const std::int64_t plates = store::CountSamples(&db, store::Stream::kForcePlate, t.id);
          double fz = 0.0;
          for (const store::ForcePlateSample& f : store::ReadForcePlate(&db, t.id)) fz += f.force_n[2];
          const std::string row =
              p.id + "|" + std::to_string(t.spec.idx) + "|" + std::string(model::TrialStatusName(t.status)) + "|" +
              (t.stop_reason ? std::string(model::StopReasonName(*t.stop_reason)) : "NULL") + "|" +
              (t.duration_s ? text(*t.duration_s) : "NULL") + "|" + std::to_string(mocap) + "|" +
              std::to_string(plates) + "|" + text(fz) + "|" +
              std::to_string(store::CountSamples(&db, store::Stream::kController, t.id)) + "|";
          rows.push_back(row);
          EXPECT_GT(mocap, 0) << row;
          EXPECT_GT(plates, 0) << row;
        }
      }
    }
    return rows;
  };
  const std::string one = dir.File("one.db"), two = dir.File("two.db");
  const Result a = Slb("simulate-study --participants 3 --seed 11 --jobs 1 --db " + one + " --protocol " +
                       kProtocolsDir + "/short_demo.toml");
  const Result b = Slb("simulate-study --participants 3 --seed 11 --jobs 2 --db " + two + " --protocol " +
                       kProtocolsDir + "/short_demo.toml");
  ASSERT_EQ(a.exit_code, 0) << a.out;
  ASSERT_EQ(b.exit_code, 0) << b.out;
  const auto rows = summary(one);
  ASSERT_EQ(rows.size(), 9u);
  EXPECT_EQ(rows, summary(two));
  EXPECT_EQ(rows[0].rfind("sim1|0|completed|", 0), std::string::npos);  // ids are zero-padded
  EXPECT_EQ(rows[0].rfind("sim01|0|completed|", 0), 0u) << rows[0];
  // Another seed draws other participants.
  const Result c = Slb("simulate-study --participants 3 --seed 12 --db " + dir.File("three.db") + " --protocol " +
                       kProtocolsDir + "/short_demo.toml");
  ASSERT_EQ(c.exit_code, 0) << c.out;
  EXPECT_NE(summary(dir.File("three.db")), rows);
  // Running again resumes: nothing left to run, nothing added.
  const Result again = Slb("simulate-study --participants 3 --seed 11 --db " + one + " --protocol " +
                           kProtocolsDir + "/short_demo.toml");
  ASSERT_EQ(again.exit_code, 0) << again.out;
  EXPECT_NE(again.out.find("0 trial(s) run"), std::string::npos) << again.out;
  EXPECT_EQ(summary(one), rows);
}

// Issue 22 finding 8: `slb session run ... | head` died of SIGPIPE (exit 141) with the session open.
// Now a closed stdout is a failed write: the run goes on, every trial is stored and the session is
// closed, and the exit code is the run's own.
TEST_F(SessionCliTest, AClosedStdoutDoesNotKillTheSession) {
  const std::string cmd = "bash -c '" + kSlb + " session run --db " + db_path_ +
                          " --participant P02 --yes --fast --protocol " + kProtocolsDir +
                          "/short_demo.toml 2>/dev/null | head -c 1 >/dev/null; exit ${PIPESTATUS[0]}'";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  store::OpenOptions ro;
  ro.read_only = true;
  store::Database db(db_path_, ro);
  const std::vector<store::Session> sessions = db.ListSessions("P02");
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_TRUE(sessions[0].ended_utc.has_value()) << "the session was left open";
  int completed = 0;
  for (const store::Trial& t : db.ListTrials(sessions[0].id)) completed += t.status == model::TrialStatus::kCompleted;
  EXPECT_EQ(completed, 3);
}

// Issue 22 finding 8: SIGBUS when a memory-mapped file of the database went away mid-session
// (exit 135, no message). SQLite maps the WAL index (`-shm`); cut to 0 bytes under the running
// session, its next transaction touches pages past the file's end. Now: a message naming the
// cause, exit 3 (an environment failure), and the database still opens whole.
TEST_F(SessionCliTest, ADatabaseFileCutUnderTheSessionIsAClearExitNotACrash) {
  const std::string db = dir_.File("bus.db"), out = dir_.File("bus.out");
  {
    store::Database d(db);
    d.AddParticipant(testing::TestParticipant("P03"));
  }
  const pid_t pid = slb::testing::Spawn(
      {"/bin/sh", "-c",
       "exec " + kSlb + " session run --db " + db + " --participant P03 --yes --protocol " + kProtocolsDir +
           "/short_demo.toml 2>&1"},
      out);
  // Until the first trial records (its rows in the WAL), then the -shm is cut.
  bool recording = false;
  for (int i = 0; i < 300 && !recording; ++i) {
    usleep(50000);
    sqlite3* raw = nullptr;
    if (sqlite3_open_v2(db.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
      sqlite3_stmt* st = nullptr;
      if (sqlite3_prepare_v2(raw, "SELECT COUNT(*) FROM mocap_samples", -1, &st, nullptr) == SQLITE_OK &&
          sqlite3_step(st) == SQLITE_ROW)
        recording = sqlite3_column_int64(st, 0) > 0;
      sqlite3_finalize(st);
    }
    sqlite3_close(raw);
  }
  ASSERT_TRUE(recording) << slb::testutil::ReadBytes(out);
  ASSERT_EQ(::truncate((db + "-shm").c_str(), 0), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  const std::string said = slb::testutil::ReadBytes(out);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0) << "\n" << said;
  EXPECT_EQ(WEXITSTATUS(status), 3) << said;
  EXPECT_NE(said.find("SIGBUS"), std::string::npos) << said;
  // Reopened, SQLite rebuilds the index from the WAL: the database is whole.
  const Result check = Slb("store verify --db " + db + " --full");
  EXPECT_EQ(check.exit_code, 0) << check.out;
}

// Issue 22: `slb session status` vouches for no damaged trial: rows deleted behind its back make it
// exit 2, naming the trial and the stream.
TEST_F(SessionCliTest, StatusNamesADamagedTrial) {
  Result r = Slb("session status --db " + db_path_ + " --participant P01");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  int64_t completed = 0;
  {
    store::OpenOptions ro;
    ro.read_only = true;
    store::Database db(db_path_, ro);
    for (const store::Trial& t : db.ListTrials(db.ListSessions("P01").front().id)) {
      if (t.status == model::TrialStatus::kCompleted) completed = t.id;
    }
  }
  ASSERT_GT(completed, 0);
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(db_path_.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, ("DELETE FROM treadmill_samples WHERE rowid IN (SELECT rowid FROM treadmill_samples "
                               "WHERE trial_id = " + std::to_string(completed) + " LIMIT 1)").c_str(),
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
  r = Slb("session status --db " + db_path_ + " --participant P01");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("trial " + std::to_string(completed) + ", stream treadmill_samples"), std::string::npos) << r.out;
  r = Slb("session status --db " + db_path_ + " --participant P01 --json");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("\"damaged\": 1"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace slb::protocol
