// Test doubles for the protocol runner: a TrialExecutor that streams a few samples per trial
// and returns scripted outcomes, and a console that replays scripted operator actions (the
// participant, the temporary directory and file helpers are tests/support's).
#pragma once

#include <chrono>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "lab/trial_executor.h"
#include "protocol/operator_console.h"
#include "store/database.h"
#include "store/recorder.h"
#include "tests/support/participant.h"
#include "tests/support/test_files.h"

namespace slb::protocol {
using lab::LiveStatus;
using lab::TrialExecutor;
using lab::TrialOutcome;
using lab::TrialPlan;
}  // namespace slb::protocol

namespace slb::protocol::testing {

using testutil::ReadBytes;
using testutil::TempDir;
using testutil::TestParticipant;
using testutil::WriteBytes;

/// Streams `samples_per_trial` treadmill and button samples (one every `sample_period_us` of
/// wall time when `sleep` is set) and returns the next scripted outcome (timeout for the
/// plan's max duration when the script is empty). Records what it was asked to run.
class FakeExecutor : public TrialExecutor {
 public:
  struct Call {
    TrialPlan plan;
    std::int64_t trial_id;
  };
  explicit FakeExecutor(int samples_per_trial = 20, std::chrono::microseconds sleep = std::chrono::microseconds(0))
      : samples_per_trial_(samples_per_trial), sleep_(sleep) {}

  void Script(std::vector<TrialOutcome> outcomes) { outcomes_.assign(outcomes.begin(), outcomes.end()); }

  TrialOutcome Run(const TrialPlan& plan, const store::Participant& /*participant*/, std::int64_t trial_id,
                   store::Database* database, store::Recorder* recorder,
                   const std::function<void(const LiveStatus&)>& live, const std::atomic<bool>* abort) override {
    calls.push_back({plan, trial_id});
    if (database != nullptr) marker_id = database->MarkerId("C7");
    last_accepted = 0;
    for (int i = 0; i < samples_per_trial_; ++i) {
      if (abort != nullptr && abort->load()) return {model::StopReason::kOperatorAbort, 1e-3 * i, "abort"};
      const std::int64_t utime = 1000LL * i;
      last_accepted += recorder->Push(store::TreadmillSample{trial_id, utime, -plan.treadmill_speed_mps,
                                                            -plan.treadmill_speed_mps}) ? 1 : 0;
      last_accepted += recorder->Push(store::ButtonSample{trial_id, utime, true}) ? 1 : 0;
      if (marker_id > 0) {
        last_accepted += recorder->Push(store::MocapSample{trial_id, utime, i, marker_id, {0.0, 0.0, 1.4}, false}) ? 1 : 0;
      }
      if (live && i % 10 == 0) live(LiveStatus{1e-3 * i, -plan.treadmill_speed_mps, true, 0.01, lab::ControllerState::kActive});
      if (sleep_.count() > 0) std::this_thread::sleep_for(sleep_);
      if (on_sample) on_sample(trial_id, i);
    }
    if (outcomes_.empty()) return {model::StopReason::kTimeout, plan.max_duration_s, ""};
    TrialOutcome next = outcomes_.front();
    outcomes_.pop_front();
    return next;
  }
  std::string backend() const override { return "fake"; }
  /// What the next Preflight calls say, one each ("": the lab answers); then "".
  std::string Preflight(const lab::TrialPlan* /*next*/) override {
    if (preflights.empty()) return "";
    const std::string next = preflights.front();
    preflights.erase(preflights.begin());
    return next;
  }
  std::vector<std::string> preflights;

  std::vector<Call> calls;
  std::int64_t last_accepted{0};
  std::int64_t marker_id{0};  // samples accepted by the recorder in the last trial
  std::function<void(std::int64_t trial_id, int sample)> on_sample;

 private:
  int samples_per_trial_;
  std::chrono::microseconds sleep_;
  std::deque<TrialOutcome> outcomes_;
};

/// Replays `actions`; when they run out, starts every trial (or quits, if `quit_at_end`).
class ScriptedConsole : public OperatorConsole {
 public:
  explicit ScriptedConsole(std::vector<OperatorAction> actions = {}, bool quit_at_end = false)
      : actions_(actions.begin(), actions.end()), quit_at_end_(quit_at_end) {}
  OperatorAction Decide(const OperatorPrompt& prompt) override {
    prompts.push_back(prompt);
    shown.push_back(prompt.plan != nullptr ? prompt.plan->index : -1);
    if (actions_.empty()) return quit_at_end_ ? OperatorAction::kQuit : OperatorAction::kStart;
    const OperatorAction a = actions_.front();
    actions_.pop_front();
    return a;
  }
  void OnTrialFinished(const TrialPlan& /*plan*/, const TrialResult& result) override { results.push_back(result); }
  void OnLive(const LiveStatus& /*status*/) override { ++live_updates; }
  void OnMessage(const std::string& text) override { messages.push_back(text); }

  std::vector<OperatorPrompt> prompts;
  std::vector<int> shown;  // the trial index of each prompt
  std::vector<TrialResult> results;
  std::vector<std::string> messages;
  int live_updates{0};

 private:
  std::deque<OperatorAction> actions_;
  bool quit_at_end_;
};

}  // namespace slb::protocol::testing
