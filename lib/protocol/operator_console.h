// What the experimenter decides and sees during a session. The runner asks an OperatorConsole
// before every trial (start / redo last / skip / next / quit) and tells it what happens; the CLI
// implements it on the terminal, tests script it, and AutoOperator is the --yes policy.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "lab/trial_executor.h"
#include "protocol/progress.h"

namespace slb::protocol {

enum class OperatorAction {
  kStart,  // run the shown trial (after a fault: retry it)
  kRedo,   // run the previous trial again as a new attempt (the earlier one is superseded)
  kSkip,   // store the shown trial as skipped and go on
  kNext,   // leave the shown trial undone for a later run and go on (offered after a fault)
  kQuit,   // end the session cleanly; `slb session run` resumes it
};

/// The question before a trial. After the last trial of a run that handled any trial, the
/// console is asked once more with `plan` null: kRedo repeats `redo_index`, anything else ends.
struct OperatorPrompt {
  const lab::TrialPlan* plan{nullptr};  // the trial that kStart runs; null: every trial is done
  int total{0};                    // trials in the protocol
  int done{0};                     // trials done (completed or skipped) so far
  int attempt{1};                  // the attempt number kStart would get
  /// The trial kRedo would repeat: the last done (completed or skipped) trial handled in this run,
  /// else (at a resume, or when that one is undone again) the last done trial before `plan`; none
  /// before the first trial. Never the shown trial itself (Enter already runs it again).
  std::optional<int> redo_index;
  const lab::TrialPlan* redo_plan{nullptr};  // that trial
  int redo_attempt{0};                       // the attempt kRedo would give it
  bool redo_from_earlier_run{false};         // that trial was done in an earlier run (a resume)
  int faults_in_a_row{0};          // consecutive faulted attempts of `plan` in this run
  std::string last_fault;          // the detail of the last fault of `plan`
  bool after_abort{false};         // the previous trial was aborted by the operator
  /// Every trial index of the protocol and where it stands (the screen's trial list); may be null.
  const std::vector<IndexProgress>* trials{nullptr};
};

/// How a trial ended, as stored.
struct TrialResult {
  std::int64_t trial_id{0};
  int attempt{1};
  lab::TrialOutcome outcome;
  model::TrialStatus status{model::TrialStatus::kCompleted};  // completed, incomplete (fault), aborted (operator)
};

class OperatorConsole {
 public:
  virtual ~OperatorConsole() = default;
  virtual OperatorAction Decide(const OperatorPrompt& prompt) = 0;
  /// The note the operator gave with the last confirmed kSkip or kRedo (stored as event `note`);
  /// empty: none. Asked once after each such decision.
  virtual std::string TakeNote() { return {}; }
  /// A countdown tick before the belt starts (only when the runner runs in real time).
  virtual void OnCountdown(const lab::TrialPlan& /*plan*/, int /*seconds_left*/) {}
  /// A tick of the rest after a trial, once a second (only in real time); `next` is the trial
  /// the prompt will offer, null when none. seconds_left = 0: the rest is over.
  virtual void OnRest(const lab::TrialPlan* /*next*/, int /*seconds_left*/) {}
  /// Asked every 50 ms of a rest: true ends it now (the terminal: Enter pressed during the rest).
  virtual bool RestEndRequested() { return false; }
  virtual void OnTrialStarted(const lab::TrialPlan& /*plan*/, std::int64_t /*trial_id*/, int /*attempt*/) {}
  /// About 10 Hz during a trial, from the executor's thread.
  virtual void OnLive(const lab::LiveStatus& /*status*/) {}
  virtual void OnTrialFinished(const lab::TrialPlan& /*plan*/, const TrialResult& /*result*/) {}
  virtual void OnSkipped(const lab::TrialPlan& /*plan*/) {}
  /// The preflight before `plan`'s countdown found the lab (or, in Comp, the controller) missing:
  /// nothing was started; `missing` says what and what to start. The prompt follows.
  virtual void OnNotStarted(const lab::TrialPlan& plan, const std::string& missing) {
    OnMessage("trial " + std::to_string(plan.index + 1) + " not started: " + missing);
  }
  virtual void OnMessage(const std::string& /*text*/) {}
};

/// The --yes policy: start every trial; after a fault retry it once, after a second fault in a
/// row leave it for a later run (kNext); after an operator abort (Ctrl-C) quit.
class AutoOperator : public OperatorConsole {
 public:
  OperatorAction Decide(const OperatorPrompt& prompt) override {
    if (prompt.plan == nullptr || prompt.after_abort) return OperatorAction::kQuit;
    if (prompt.faults_in_a_row >= 2) return OperatorAction::kNext;
    return OperatorAction::kStart;
  }
};

}  // namespace slb::protocol
