// SessionRunner with a fake executor: the trial order, what each operator action stores
// (start, redo, skip, next, quit), resume after quit and after a crash, faults, and that no
// trial index ever has two completed attempts.
#include "protocol/session_runner.h"

#include <sqlite3.h>

#include <atomic>
#include <chrono>
#include <map>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "common/error.h"
#include "store/sample_io.h"
#include "tests/protocol/fakes.h"

namespace slb::protocol {
namespace {

using testing::FakeExecutor;
using testing::ScriptedConsole;
using A = OperatorAction;
using model::StopReason;
using model::TrialStatus;

const std::string kProtocolsDir = SLB_TEST_PROTOCOLS_DIR;

class RunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    protocol_ = LoadProtocol(kProtocolsDir + "/balance_study.toml");
    db_ = std::make_unique<store::Database>(dir_.File("study.db"));
    db_->AddParticipant(testing::TestParticipant("P01"));
  }

  RunSummary RunWith(ScriptedConsole* console, FakeExecutor* executor) {
    store::Recorder recorder(db_.get());
    RunnerOptions options;
    options.real_time = false;
    SessionRunner runner(db_.get(), &recorder, executor, console, options);
    return runner.Run(protocol_, "P01");
  }

  // Every attempt of every session of P01, oldest first.
  std::vector<store::Trial> AllTrials() {
    std::vector<store::Trial> out;
    for (const auto& s : db_->ListSessions("P01")) {
      for (const auto& t : db_->ListTrials(s.id)) out.push_back(t);
    }
    return out;
  }

  // Completed attempts per index; fails the test if an index has two.
  std::map<int, store::Trial> CompletedByIndex() {
    std::map<int, store::Trial> out;
    for (const auto& t : AllTrials()) {
      if (t.status != model::TrialStatus::kCompleted) continue;
      EXPECT_FALSE(out.count(t.spec.idx)) << "two completed attempts of index " << t.spec.idx;
      out[t.spec.idx] = t;
    }
    return out;
  }

  std::int64_t Rows(store::Stream stream, std::int64_t trial_id) { return store::CountSamples(db_.get(), stream, trial_id); }

  testing::TempDir dir_;
  Protocol protocol_;
  std::unique_ptr<store::Database> db_;
};

TEST_F(RunnerTest, RunsTheWholeProtocolInOrder) {
  ScriptedConsole console;
  FakeExecutor executor(20);
  executor.Script({{model::StopReason::kButtonRelease, 3.25, ""}, {model::StopReason::kFootLift, 4.5, ""}});
  const RunSummary summary = RunWith(&console, &executor);
  EXPECT_EQ(summary.trials_run, 30);
  EXPECT_EQ(summary.completed, 30);
  EXPECT_EQ(summary.remaining, 0);
  EXPECT_FALSE(summary.quit);
  const auto plans = ExpandTrials(protocol_);
  ASSERT_EQ(executor.calls.size(), 30u);
  for (std::size_t i = 0; i < plans.size(); ++i) {
    EXPECT_EQ(executor.calls[i].plan.index, static_cast<int>(i));
    EXPECT_EQ(executor.calls[i].plan.task, plans[i].task);
    EXPECT_EQ(executor.calls[i].plan.condition, plans[i].condition);
  }
  const auto trials = AllTrials();
  ASSERT_EQ(trials.size(), 30u);
  EXPECT_EQ(trials[0].stop_reason, model::StopReason::kButtonRelease);
  EXPECT_DOUBLE_EQ(*trials[0].duration_s, 3.25);
  EXPECT_EQ(trials[1].stop_reason, model::StopReason::kFootLift);
  EXPECT_EQ(trials[2].stop_reason, model::StopReason::kTimeout);
  EXPECT_DOUBLE_EQ(*trials[2].duration_s, 7.5);
  for (const auto& t : trials) {
    EXPECT_EQ(t.status, model::TrialStatus::kCompleted);
    EXPECT_EQ(t.spec.attempt, 1);
    EXPECT_EQ(Rows(store::Stream::kTreadmill, t.id), 20);
    EXPECT_EQ(Rows(store::Stream::kButton, t.id), 20);
    EXPECT_EQ(Rows(store::Stream::kMocap, t.id), 20);
  }
  EXPECT_EQ(CompletedByIndex().size(), 30u);
  // Events: session_start, 30 x (trial_start + stop), session_end.
  const auto events = db_->ListEvents(summary.session_id);
  ASSERT_EQ(events.size(), 62u);
  EXPECT_EQ(events.front().kind, "session_start");
  EXPECT_EQ(events[1].kind, "trial_start");
  EXPECT_EQ(events[2].kind, "button_release");
  EXPECT_EQ(events[4].kind, "foot_lift");
  EXPECT_EQ(events[6].kind, "timeout");
  EXPECT_EQ(events.back().kind, "session_end");
  EXPECT_TRUE(db_->GetSession(summary.session_id).ended_utc.has_value());
  EXPECT_EQ(db_->GetSession(summary.session_id).info.lab_backend, "fake");
  EXPECT_GT(console.live_updates, 0);
}

TEST_F(RunnerTest, UnknownParticipantWritesNothing) {
  ScriptedConsole console;
  FakeExecutor executor;
  store::Recorder recorder(db_.get());
  RunnerOptions options;
  options.real_time = false;
  SessionRunner runner(db_.get(), &recorder, &executor, &console, options);
  EXPECT_THROW(runner.Run(protocol_, "P99"), Error);
  EXPECT_TRUE(db_->ListSessions("P99").empty());
  EXPECT_TRUE(db_->ListSessions("P01").empty());
  EXPECT_TRUE(executor.calls.empty());
}

TEST_F(RunnerTest, RedoSupersedesThePreviousAttempt) {
  // Start 0, start 1, redo (back to the prompt, which offers 1), start 1 again, start 2, quit.
  ScriptedConsole console({A::kStart, A::kStart, A::kRedo, A::kStart, A::kStart, A::kQuit});
  FakeExecutor executor;
  const RunSummary summary = RunWith(&console, &executor);
  EXPECT_TRUE(summary.quit);
  EXPECT_EQ(summary.redos, 1);
  ASSERT_EQ(executor.calls.size(), 4u);
  EXPECT_EQ(executor.calls[2].plan.index, 1);
  EXPECT_EQ(executor.calls[3].plan.index, 2);
  // A confirmed redo returns to the prompt, as a skip does: it shows index 1 as attempt 2; once
  // that is done, the prompt is back at index 2.
  EXPECT_EQ(console.shown, (std::vector<int>{0, 1, 2, 1, 2, 3}));
  EXPECT_EQ(console.prompts[2].redo_index, 1);
  EXPECT_EQ(console.prompts[3].attempt, 2);
  const auto trials = AllTrials();
  ASSERT_EQ(trials.size(), 4u);
  // ListTrials orders by idx, attempt.
  EXPECT_EQ(trials[1].spec.idx, 1);
  EXPECT_EQ(trials[1].spec.attempt, 1);
  EXPECT_EQ(trials[1].status, model::TrialStatus::kSuperseded);  // not 'aborted' as in schema v1
  EXPECT_EQ(trials[1].stop_reason, model::StopReason::kTimeout);  // kept
  EXPECT_EQ(Rows(store::Stream::kTreadmill, trials[1].id), 20);   // raw data kept
  EXPECT_EQ(trials[2].spec.idx, 1);
  EXPECT_EQ(trials[2].spec.attempt, 2);
  EXPECT_EQ(trials[2].status, model::TrialStatus::kCompleted);
  EXPECT_EQ(CompletedByIndex().size(), 3u);
  bool superseded_event = false;
  for (const auto& e : db_->ListEvents(summary.session_id)) {
    if (e.kind == "superseded") {
      superseded_event = true;
      EXPECT_EQ(e.trial_id, trials[1].id);
    }
  }
  EXPECT_TRUE(superseded_event);
  // The progress sees three done, index 1's latest attempt is 2.
  const auto progress = ReadProgress(db_.get(), "P01", protocol_);
  EXPECT_EQ(progress.completed, 3);
  EXPECT_EQ(progress.remaining, 27);
  EXPECT_EQ(progress.trials[1].latest->spec.attempt, 2);
}

TEST_F(RunnerTest, RedoBeforeAnyTrialDoesNothing) {
  ScriptedConsole console({A::kRedo, A::kQuit});
  FakeExecutor executor;
  RunWith(&console, &executor);
  EXPECT_TRUE(executor.calls.empty());
  EXPECT_FALSE(console.prompts[0].redo_index.has_value());
  EXPECT_TRUE(AllTrials().empty());
}

TEST_F(RunnerTest, SkipStoresASkippedTrialAndQuitResumes) {
  ScriptedConsole console({A::kStart, A::kSkip, A::kStart, A::kQuit});
  FakeExecutor executor;
  const RunSummary first = RunWith(&console, &executor);
  EXPECT_TRUE(first.quit);
  EXPECT_EQ(first.skipped, 1);
  EXPECT_EQ(first.remaining, 27);
  auto trials = AllTrials();
  ASSERT_EQ(trials.size(), 3u);
  EXPECT_EQ(trials[1].status, model::TrialStatus::kSkipped);
  EXPECT_EQ(Rows(store::Stream::kTreadmill, trials[1].id), 0);
  ASSERT_EQ(executor.calls.size(), 2u);
  EXPECT_EQ(executor.calls[1].plan.index, 2);

  // Resume: a new session row, starting at index 3; redo offers index 2.
  ScriptedConsole again({A::kStart, A::kQuit});
  FakeExecutor executor2;
  const RunSummary second = RunWith(&again, &executor2);
  EXPECT_NE(second.session_id, first.session_id);
  ASSERT_EQ(again.shown.size(), 2u);
  EXPECT_EQ(again.shown[0], 3);
  EXPECT_EQ(again.prompts[0].redo_index, 2);
  EXPECT_EQ(again.prompts[0].done, 3);
  ASSERT_EQ(executor2.calls.size(), 1u);
  EXPECT_EQ(executor2.calls[0].plan.index, 3);

  // Finish: 26 more, none of 0..3 again.
  ScriptedConsole rest;
  FakeExecutor executor3;
  const RunSummary third = RunWith(&rest, &executor3);
  EXPECT_EQ(third.trials_run, 26);
  EXPECT_EQ(third.remaining, 0);
  EXPECT_EQ(executor3.calls.front().plan.index, 4);
  const auto completed = CompletedByIndex();
  EXPECT_EQ(completed.size(), 29u);
  EXPECT_FALSE(completed.count(1));
  const auto progress = ReadProgress(db_.get(), "P01", protocol_);
  EXPECT_EQ(progress.completed, 29);
  EXPECT_EQ(progress.skipped, 1);
  EXPECT_EQ(progress.remaining, 0);
  EXPECT_EQ(progress.session_ids.size(), 3u);

  // A fourth run has nothing to do and starts no trial.
  ScriptedConsole none;
  FakeExecutor executor4;
  const RunSummary fourth = RunWith(&none, &executor4);
  EXPECT_EQ(fourth.trials_run, 0);
  EXPECT_TRUE(none.prompts.empty());
}

TEST_F(RunnerTest, RedoOfASkippedTrialRunsIt) {
  ScriptedConsole console({A::kSkip, A::kRedo, A::kStart, A::kQuit});
  FakeExecutor executor;
  RunWith(&console, &executor);
  EXPECT_EQ(console.shown, (std::vector<int>{0, 1, 0, 1}));
  const auto trials = AllTrials();
  ASSERT_EQ(trials.size(), 2u);
  EXPECT_EQ(trials[0].status, model::TrialStatus::kSuperseded);  // the superseded skip
  EXPECT_EQ(trials[1].spec.attempt, 2);
  EXPECT_EQ(trials[1].status, model::TrialStatus::kCompleted);
  const auto progress = ReadProgress(db_.get(), "P01", protocol_);
  EXPECT_EQ(progress.completed, 1);
  EXPECT_EQ(progress.skipped, 0);
}

TEST_F(RunnerTest, ResumeAfterACrashRerunsTheInterruptedTrial) {
  // A previous process ran index 0 to completion and died during index 1.
  {
    store::SessionInfo info{"P01", protocol_.name, protocol_.source_text, "test", "fake", std::nullopt};
    const std::int64_t session = db_->CreateSession(info);
    const auto plans = ExpandTrials(protocol_);
    const std::int64_t t0 = db_->StartTrial({session, 0, plans[0].task, plans[0].condition, 1, 1, 0});
    db_->FinishTrial(t0, model::TrialStatus::kCompleted, model::StopReason::kTimeout, 7.5);
    db_->StartTrial({session, 1, plans[1].task, plans[1].condition, 2, 1, 8000000});  // left running
  }
  db_.reset();  // the "crashed" process closes
  db_ = std::make_unique<store::Database>(dir_.File("study.db"));
  ScriptedConsole console({A::kStart, A::kQuit});
  FakeExecutor executor;
  const RunSummary summary = RunWith(&console, &executor);
  EXPECT_EQ(summary.recovered, 1);
  ASSERT_EQ(executor.calls.size(), 1u);
  EXPECT_EQ(executor.calls[0].plan.index, 1);
  const auto trials = AllTrials();
  ASSERT_EQ(trials.size(), 3u);
  EXPECT_EQ(trials[1].status, model::TrialStatus::kIncomplete);
  EXPECT_EQ(trials[1].spec.attempt, 1);
  EXPECT_EQ(trials[2].spec.idx, 1);
  EXPECT_EQ(trials[2].spec.attempt, 2);  // attempts count across sessions
  EXPECT_EQ(trials[2].status, model::TrialStatus::kCompleted);
  EXPECT_EQ(CompletedByIndex().size(), 2u);
}

TEST_F(RunnerTest, FaultIsIncompleteAndAutoOperatorRetriesOnceThenMovesOn) {
  AutoOperator console;
  FakeExecutor executor;
  // Index 0: fault, then fine on retry. Index 1: fault twice -> left for later.
  executor.Script({{model::StopReason::kFault, 0.5, "arm 1 lost"},
                   {model::StopReason::kTimeout, 7.5, ""},
                   {model::StopReason::kFault, 0.1, "mocap lost"},
                   {model::StopReason::kFault, 0.2, "mocap lost"}});
  store::Recorder recorder(db_.get());
  RunnerOptions options;
  options.real_time = false;
  SessionRunner runner(db_.get(), &recorder, &executor, &console, options);
  const RunSummary summary = runner.Run(protocol_, "P01");
  EXPECT_EQ(summary.faults, 3);
  EXPECT_EQ(summary.trials_run, 32);
  EXPECT_EQ(summary.remaining, 1);
  std::vector<int> order;
  for (const auto& c : executor.calls) order.push_back(c.plan.index);
  EXPECT_EQ(std::vector<int>(order.begin(), order.begin() + 5), (std::vector<int>{0, 0, 1, 1, 2}));
  const auto trials = AllTrials();
  EXPECT_EQ(trials[0].status, model::TrialStatus::kIncomplete);
  EXPECT_EQ(trials[0].stop_reason, model::StopReason::kFault);
  EXPECT_DOUBLE_EQ(*trials[0].duration_s, 0.5);
  int fault_events = 0;
  for (const auto& e : db_->ListEvents(summary.session_id)) {
    if (e.kind == "fault") {
      ++fault_events;
      EXPECT_TRUE(e.trial_id.has_value());
    }
  }
  EXPECT_EQ(fault_events, 3);
  const auto progress = ReadProgress(db_.get(), "P01", protocol_);
  EXPECT_EQ(progress.incomplete, 1);
  EXPECT_FALSE(progress.trials[1].done);
  EXPECT_EQ(progress.trials[1].max_attempt, 2);
  // The next run goes back to index 1 (attempt 3) and nothing else.
  AutoOperator console2;
  FakeExecutor executor2;
  store::Recorder recorder2(db_.get());
  SessionRunner runner2(db_.get(), &recorder2, &executor2, &console2, options);
  const RunSummary again = runner2.Run(protocol_, "P01");
  ASSERT_EQ(executor2.calls.size(), 1u);
  EXPECT_EQ(executor2.calls[0].plan.index, 1);
  EXPECT_EQ(again.remaining, 0);
  EXPECT_EQ(CompletedByIndex().size(), 30u);
}

TEST_F(RunnerTest, OperatorAbortStoresAbortedAndClearsTheFlag) {
  std::atomic<bool> abort{false};
  ScriptedConsole console({A::kStart, A::kStart, A::kQuit});
  FakeExecutor executor(50);
  executor.on_sample = [&](std::int64_t, int sample) {
    if (executor.calls.size() == 1 && sample == 10) abort = true;
  };
  store::Recorder recorder(db_.get());
  RunnerOptions options;
  options.real_time = false;
  options.abort = &abort;
  SessionRunner runner(db_.get(), &recorder, &executor, &console, options);
  const RunSummary summary = runner.Run(protocol_, "P01");
  EXPECT_EQ(summary.aborted, 1);
  EXPECT_FALSE(abort.load());
  EXPECT_TRUE(console.prompts[1].after_abort);
  const auto trials = AllTrials();
  ASSERT_EQ(trials.size(), 2u);
  EXPECT_EQ(trials[0].status, model::TrialStatus::kAborted);
  EXPECT_EQ(trials[0].stop_reason, model::StopReason::kOperatorAbort);
  EXPECT_EQ(trials[1].spec.idx, 0);  // run again
  EXPECT_EQ(trials[1].status, model::TrialStatus::kCompleted);
  // AutoOperator quits after an abort.
  OperatorPrompt p;
  p.after_abort = true;
  AutoOperator automatic;
  EXPECT_EQ(automatic.Decide(p), A::kQuit);
}

TEST_F(RunnerTest, ChangedProtocolUnderTheSameNameIsRefused) {
  ScriptedConsole console({A::kStart, A::kStart, A::kQuit});
  FakeExecutor executor;
  RunWith(&console, &executor);
  protocol_.conditions = {model::Condition::kComp, model::Condition::kNoComp, model::Condition::kHOnly};  // the stored index 0 was HOnly
  ScriptedConsole again;
  FakeExecutor executor2;
  try {
    RunWith(&again, &executor2);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the protocol changed"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(executor2.calls.empty());
  EXPECT_EQ(db_->ListSessions("P01").size(), 1u);
}

TEST_F(RunnerTest, CountdownAndRestInRealTime) {
  Protocol p = ParseProtocol(
      "name = \"rt\"\nconditions = [\"Comp\"]\ntrials_per_condition = 2\nmax_duration = 1\nrest = 0.05\n"
      "countdown = 0.1\n[units]\ntime = \"s\"\nvelocity = \"m/s\"\n[treadmill]\nspeed = 0.04\n"
      "[stop_rules]\nbutton_release = true\nfoot_lift = true\n[[tasks]]\nname = \"frontal_bow\"\n",
      "rt.toml");
  struct Counting : ScriptedConsole {
    void OnCountdown(const TrialPlan&, int left) override { shown_left.push_back(left); }
    std::vector<int> shown_left;
  } console;
  FakeExecutor executor(2);
  store::Recorder recorder(db_.get());
  SessionRunner runner(db_.get(), &recorder, &executor, &console, RunnerOptions{});
  const auto t0 = std::chrono::steady_clock::now();
  runner.Run(p, "P01");
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(console.shown_left, (std::vector<int>{1, 1}));
  EXPECT_GE(elapsed, 2 * 0.1 + 0.05);  // two countdowns and one rest (none after the last trial)
}


TEST_F(RunnerTest, DroppedSamplesAreReportedOnTheTrial) {
  ScriptedConsole console({A::kStart, A::kQuit});
  FakeExecutor executor(2000);
  store::RecorderOptions tiny;
  tiny.queue_capacity = 4;
  store::Recorder recorder(db_.get(), tiny);
  RunnerOptions options;
  options.real_time = false;
  SessionRunner runner(db_.get(), &recorder, &executor, &console, options);
  const RunSummary summary = runner.Run(protocol_, "P01");
  const auto stats = recorder.GetStats();
  std::int64_t dropped = 0;
  for (auto n : stats.dropped) dropped += n;
  ASSERT_GT(dropped, 0);  // 6000 pushes into 4 slots without waiting
  const auto trials = AllTrials();
  ASSERT_EQ(trials.size(), 1u);
  EXPECT_EQ(Rows(store::Stream::kTreadmill, trials[0].id) + Rows(store::Stream::kButton, trials[0].id) +
                Rows(store::Stream::kMocap, trials[0].id),
            executor.last_accepted);
  bool reported = false;
  for (const auto& e : db_->ListEvents(summary.session_id)) {
    if (e.kind != "samples_dropped") continue;
    reported = true;
    EXPECT_EQ(e.trial_id, trials[0].id);
    EXPECT_NE(e.detail.find("recorder queue full: "), std::string::npos) << e.detail;
  }
  EXPECT_TRUE(reported);
}


TEST_F(RunnerTest, TheLastTrialCanBeRedone) {
  protocol_ = LoadProtocol(kProtocolsDir + "/short_demo.toml");
  ScriptedConsole console({A::kStart, A::kStart, A::kStart, A::kRedo});  // then Enter, "finish"
  FakeExecutor executor;
  const RunSummary summary = RunWith(&console, &executor);
  // The redo at the end returns to the prompt with the last trial, as the one at a prompt does.
  EXPECT_EQ(console.shown, (std::vector<int>{0, 1, 2, -1, 2, -1}));
  ASSERT_EQ(executor.calls.size(), 4u);
  EXPECT_EQ(executor.calls[3].plan.index, 2);
  EXPECT_EQ(summary.redos, 1);
  EXPECT_EQ(summary.remaining, 0);
  EXPECT_FALSE(summary.quit);
  const auto trials = AllTrials();
  ASSERT_EQ(trials.size(), 4u);
  EXPECT_EQ(trials[2].status, model::TrialStatus::kSuperseded);
  EXPECT_EQ(trials[3].spec.attempt, 2);
  EXPECT_EQ(trials[3].status, model::TrialStatus::kCompleted);
  EXPECT_EQ(CompletedByIndex().size(), 3u);
  // --yes never redoes: the end prompt finishes.
  OperatorPrompt end;
  end.redo_index = 2;
  AutoOperator automatic;
  EXPECT_NE(automatic.Decide(end), A::kRedo);
}

// Issue 9 item 8: another tool holding a write transaction for 3 s as a trial ends (the sqlite3
// shell in BEGIN) made the recorder fail its batch (after 2 s) and the runner stop with the
// session open (FinishTrial gave up after 5 s). Now the recorder and the runner's own writes wait
// for it: the trial completes with every sample, the session is closed, nothing is dropped.
TEST_F(RunnerTest, AnotherToolHoldingTheDatabaseDelaysTheTrialEndButLosesNothing) {
  ScriptedConsole console({A::kStart, A::kQuit});
  FakeExecutor executor(200);
  std::thread holder;
  std::atomic<bool> held{false};
  const std::string path = dir_.File("study.db");
  executor.on_sample = [&](std::int64_t, int sample) {
    if (sample != 100) return;
    holder = std::thread([&] {
      sqlite3* other = nullptr;
      sqlite3_open_v2(path.c_str(), &other, SQLITE_OPEN_READWRITE, nullptr);
      sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
      held = true;
      std::this_thread::sleep_for(std::chrono::seconds(3));  // longer than v1's 2 s batch timeout
      sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr);
      sqlite3_close(other);
    });
    while (!held) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  };
  const auto start = std::chrono::steady_clock::now();
  const RunSummary summary = RunWith(&console, &executor);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  holder.join();
  EXPECT_GT(seconds, 2.5);  // it waited for the other tool
  EXPECT_EQ(summary.completed, 1);
  EXPECT_TRUE(summary.quit);
  EXPECT_TRUE(db_->GetSession(summary.session_id).ended_utc.has_value());  // closed, not left open
  const auto trials = AllTrials();
  ASSERT_EQ(trials.size(), 1u);
  EXPECT_EQ(trials[0].status, model::TrialStatus::kCompleted);
  EXPECT_EQ(Rows(store::Stream::kTreadmill, trials[0].id) + Rows(store::Stream::kButton, trials[0].id) +
                Rows(store::Stream::kMocap, trials[0].id),
            executor.last_accepted);
  EXPECT_EQ(executor.last_accepted, 3 * 200);
  for (const auto& e : db_->ListEvents(summary.session_id)) EXPECT_NE(e.kind, "samples_dropped") << e.detail;
}

}  // namespace
}  // namespace slb::protocol

namespace slb::protocol {
namespace {

// The redo offer names the last DONE trial, never the shown (aborted) one, with the attempt a
// redo would get; after a resume it says the trial was done in an earlier run.
TEST_F(RunnerTest, RedoOfferNamesTheLastDoneTrialAndItsAttempt) {
  {
    ScriptedConsole console({A::kStart, A::kStart, A::kQuit});
    FakeExecutor executor(2);
    executor.Script({{model::StopReason::kTimeout, 7.5, ""}, {model::StopReason::kOperatorAbort, 1.0, ""}});
    RunWith(&console, &executor);
    ASSERT_EQ(console.prompts.size(), 3u);
    EXPECT_FALSE(console.prompts[0].redo_index.has_value());
    EXPECT_EQ(console.prompts[1].redo_index, 0);
    // After the abort of trial 2 (index 1), the prompt shows index 1 again (attempt 2) and the
    // redo still offers index 0, as attempt 2, done in this run.
    // (A prompt's plan pointers are valid only during Decide: `shown` kept the index.)
    const OperatorPrompt& after_abort = console.prompts[2];
    EXPECT_EQ(console.shown[2], 1);
    EXPECT_EQ(after_abort.attempt, 2);
    EXPECT_TRUE(after_abort.after_abort);
    EXPECT_EQ(after_abort.redo_index, 0);
    EXPECT_NE(after_abort.redo_plan, nullptr);
    EXPECT_EQ(after_abort.redo_attempt, 2);
    EXPECT_FALSE(after_abort.redo_from_earlier_run);
  }
  ScriptedConsole console({A::kQuit});
  FakeExecutor executor(2);
  RunWith(&console, &executor);
  ASSERT_EQ(console.prompts.size(), 1u);
  EXPECT_EQ(console.shown[0], 1);
  EXPECT_EQ(console.prompts[0].attempt, 2);
  EXPECT_EQ(console.prompts[0].redo_index, 0);
  EXPECT_TRUE(console.prompts[0].redo_from_earlier_run);
}

// A confirmed skip or redo may carry a note: it is stored as event `note` on the trial.
class NotingConsole : public ScriptedConsole {
 public:
  using ScriptedConsole::ScriptedConsole;
  std::string TakeNote() override { return notes_ < 2 ? "note " + std::to_string(++notes_) : ""; }

 private:
  int notes_{0};
};

TEST_F(RunnerTest, NotesOfSkipAndRedoAreStoredAsEvents) {
  NotingConsole console({A::kSkip, A::kRedo, A::kQuit});
  FakeExecutor executor(2);
  const RunSummary s = RunWith(&console, &executor);
  EXPECT_EQ(s.skipped, 1);
  EXPECT_EQ(s.redos, 1);
  std::vector<store::Event> notes;
  for (const auto& e : db_->ListEvents(s.session_id)) {
    if (e.kind == "note") notes.push_back(e);
  }
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_EQ(notes[0].detail, "skip of trial 1: note 1");
  EXPECT_EQ(notes[1].detail, "redo of trial 1: note 2");
  const auto trials = db_->ListTrials(s.session_id);
  ASSERT_GE(trials.size(), 1u);
  EXPECT_EQ(notes[0].trial_id, trials[0].id);  // on the skipped attempt
  EXPECT_EQ(notes[1].trial_id, trials[0].id);  // the redo's note is on the attempt it supersedes
}

// Issue 25: a redo confirmed and then left (quit) supersedes the done attempt and runs nothing:
// the index is undone, and the next run offers it first.
TEST_F(RunnerTest, ARedoLeftAtThePromptLeavesTheTrialForTheNextRun) {
  {
    ScriptedConsole console({A::kStart, A::kStart, A::kRedo, A::kQuit});
    FakeExecutor executor(2);
    RunWith(&console, &executor);
    EXPECT_EQ(executor.calls.size(), 2u);
    EXPECT_EQ(console.shown, (std::vector<int>{0, 1, 2, 1}));
  }
  ScriptedConsole console({A::kQuit});
  FakeExecutor executor(2);
  RunWith(&console, &executor);
  EXPECT_EQ(console.shown, (std::vector<int>{1}));
  EXPECT_EQ(console.prompts[0].attempt, 2);
}

// The rest as the console sees it, in real time.
class RestingConsole : public ScriptedConsole {
 public:
  using ScriptedConsole::ScriptedConsole;
  void OnRest(const TrialPlan* /*next*/, int left) override {
    if (left > 0) ++rest_ticks;
  }
  bool RestEndRequested() override { return end_rest; }
  int rest_ticks{0};
  bool end_rest{false};
};

// Issue 25: no rest after a trial in which the belt never ran (a fault before the belt started);
// a trial that ran rests; the console can end a rest at once (Enter on the terminal).
TEST_F(RunnerTest, NoRestWhenTheBeltNeverRanAndTheConsoleCanEndARest) {
  protocol_ = LoadProtocol(kProtocolsDir + "/short_demo.toml");
  protocol_.countdown_s = 0;
  protocol_.rest_s = 30;
  auto run = [&](RestingConsole* console, FakeExecutor* executor) {
    store::Recorder recorder(db_.get());
    RunnerOptions options;
    options.real_time = true;
    SessionRunner runner(db_.get(), &recorder, executor, console, options);
    const auto start = std::chrono::steady_clock::now();
    runner.Run(protocol_, "P01");
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  {
    RestingConsole console({A::kStart, A::kQuit});
    FakeExecutor executor(2);
    lab::TrialOutcome never_ran{StopReason::kFault, 0.0, "no lab answered the trial start"};
    never_ran.belt_ran = false;
    executor.Script({never_ran});
    const double seconds = run(&console, &executor);
    EXPECT_EQ(console.rest_ticks, 0);
    EXPECT_LT(seconds, 5.0);  // not the 30 s rest
  }
  {
    RestingConsole console({A::kStart, A::kQuit});
    console.end_rest = true;  // Enter at the first tick of the rest
    FakeExecutor executor(2);
    const double seconds = run(&console, &executor);
    EXPECT_EQ(console.rest_ticks, 1);
    EXPECT_LT(seconds, 5.0);
    ASSERT_EQ(console.shown.size(), 2u);  // back at the prompt, for the next trial
    EXPECT_EQ(console.shown[1], 1);
  }
}

// Issue 25 item 5: the preflight runs before each trial's countdown, not only before the first
// prompt: a lab that stopped answering is said before anything starts, with what to start, and
// nothing is stored; the prompt offers the same trial again.
TEST_F(RunnerTest, ALabThatDoesNotAnswerBeforeTheCountdownStartsNothing) {
  ScriptedConsole console({A::kStart, A::kStart, A::kQuit});
  FakeExecutor executor(2);
  executor.preflights = {"no lab answered within 3 s on memq:// (start `slb-lab --session`)"};
  RunWith(&console, &executor);
  EXPECT_EQ(console.shown, (std::vector<int>{0, 0, 1}));
  ASSERT_EQ(executor.calls.size(), 1u);
  EXPECT_EQ(AllTrials().size(), 1u) << "nothing stored for the trial that was not started";
  bool said = false;
  for (const std::string& m : console.messages) {
    said =
        said || m == "trial 1 not started: no lab answered within 3 s on memq:// (start `slb-lab --session`)";
  }
  EXPECT_TRUE(said);
}

// A terminating signal (RunnerOptions::terminate) while a trial runs: the trial is aborted, the
// run ends and the session is closed with the reason.
TEST_F(RunnerTest, TerminateDuringATrialClosesTheSession) {
  std::atomic<bool> abort{false}, terminate{false};
  ScriptedConsole console;  // would start every trial
  FakeExecutor executor(50);
  executor.on_sample = [&](std::int64_t, int sample) {
    if (sample == 5) {
      terminate.store(true);
      abort.store(true);
    }
  };
  store::Recorder recorder(db_.get());
  RunnerOptions options;
  options.real_time = false;
  options.abort = &abort;
  options.terminate = &terminate;
  SessionRunner runner(db_.get(), &recorder, &executor, &console, options);
  const RunSummary s = runner.Run(protocol_, "P01");
  EXPECT_TRUE(s.terminated);
  EXPECT_EQ(s.trials_run, 1);
  EXPECT_EQ(s.aborted, 1);
  EXPECT_EQ(console.prompts.size(), 1u);  // no prompt after the signal
  const auto sessions = db_->ListSessions("P01");
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_TRUE(sessions[0].ended_utc.has_value());
  const auto events = db_->ListEvents(s.session_id);
  EXPECT_EQ(events.back().kind, "session_end");
  EXPECT_NE(events.back().detail.find("ended by"), std::string::npos) << events.back().detail;
  EXPECT_EQ(db_->ListTrials(s.session_id)[0].status, model::TrialStatus::kAborted);
}

}  // namespace
}  // namespace slb::protocol
