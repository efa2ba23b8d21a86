// SessionRunner: runs a protocol for one participant, one trial at a time, as a state machine
//
//   resume -> [prompt] -> prepare -> countdown -> run (executor) -> store -> rest -> [prompt] ...
//
// Interrupts (RunnerOptions::abort, set by Ctrl-C and the other stop signals): during the
// countdown the trial is not started (back to the prompt); during a trial it is aborted (the
// executor stops the belt); during the rest the rest ends early (as Enter does on a terminal:
// OperatorConsole::RestEndRequested); at a prompt the console quits. No rest follows a trial in
// which the belt never ran (TrialOutcome::belt_ran: a fault or abort before the belt started).
// RunnerOptions::terminate (SIGTERM, SIGHUP) ends the whole run at the next of these points: the
// running trial is stored as aborted and the session is closed (event session_end). The session
// is closed on every way out of Run, an exception included (event session_end "error: ...").
// Order: the protocol's trial order for the participant (protocol.h TrialOrder) is written with
// the session_start event ("order random (seed ...)").
// resume:   Database::RecoverInterruptedTrials (a trial left 'running' by a dead process becomes
//           'incomplete'), then one new session row for this run; progress (progress.h) is
//           computed over all sessions of the participant with this protocol name, and the run
//           starts at the first trial index that is not done.
// prompt:   the OperatorConsole decides: start / redo last / skip / next (after a fault) / quit.
// run:      StartTrial (attempt = 1 + the highest attempt of the index in any session), event
//           `trial_start`, executor.Run, recorder->Flush, then FinishTrial:
//             timeout / button_release / foot_lift -> completed, with stop reason and duration;
//             operator_abort -> aborted;  fault -> incomplete (stop reason fault) + event `fault`;
//           and an event named after the stop reason (`timeout`, `button_release`, ...), plus
//           `samples_dropped` (per stream) when the recorder's queue overflowed during the trial.
// redo:     the previous trial's done attempt (completed or skipped) is superseded first: its
//           status becomes `superseded` (stop reason, duration and data kept) and an event
//           `superseded` names it, in one transaction (Database::SupersedeTrial); then, as after
//           a skip, back to the prompt, which offers that trial (Enter runs it as attempt + 1).
//           A crash or a quit before it is run again leaves the index undone (never two
//           completed attempts).
//           After the last trial the console is asked once more (plan null) so the last trial
//           can be redone too.
// skip:     AddSkippedTrial + event `skip`.
// quit/end: event `session_end`, EndSession. The next run resumes.
// Events carry the session clock (µs since this run started); StartTrial gets it as start_utime.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>

#include "protocol/operator_console.h"
#include "protocol/progress.h"
#include "protocol/protocol.h"
#include "lab/trial_executor.h"
#include "store/database.h"
#include "store/recorder.h"

namespace slb::protocol {

struct RunnerOptions {
  bool real_time{true};            // false: no countdown and rest pauses (fast mode, tests)
  std::string software_version{"slbalance 0.1.0"};
  std::optional<std::int64_t> seed;  // stored with the session (virtual lab)
  /// Set (e.g. by SIGINT) to abort the running trial, the countdown or the rest; the runner clears
  /// it once handled.
  std::atomic<bool>* abort{nullptr};
  /// Set (SIGTERM, SIGHUP) to end the run: the trial is aborted, the session closed.
  const std::atomic<bool>* terminate{nullptr};
  /// When several runners share one Database (slb simulate-study --jobs), every call on it is
  /// made under this mutex. Each runner has its own Recorder and executor.
  std::mutex* db_mutex{nullptr};
  /// The Database handed to the executor for its lookups (marker ids) on the runner's thread;
  /// null: `db` itself. With a shared `db` the lookups must not touch it from several threads, so
  /// simulate-study gives each worker a private in-memory mirror of the markers table
  /// (marker_mirror.h), whose ids equal the shared database's.
  store::Database* executor_database{nullptr};
  /// Mark trials left 'running' as incomplete at the start. Only safe when no other runner of
  /// this process records into the database; simulate-study recovers once before its workers.
  bool recover_interrupted{true};
  /// Let the database's writer lock go at every prompt and rest (`slb session run`): another
  /// writer (`slb participant add`, another session's setup) can use the file meanwhile. It is
  /// taken back before anything is written: when another writer keeps it for more than 5 s, the
  /// answer is not acted on and the holder is named (pid, command); a quit waits for it.
  bool release_lock_between_trials{false};
};

struct RunSummary {
  std::int64_t session_id{0};
  int trials_run{0};     // attempts started in this run
  int completed{0};      // of those, completed
  int faults{0};         // of those, ended by a fault (stored incomplete)
  int aborted{0};        // of those, aborted by the operator
  int skipped{0};        // trials stored as skipped in this run
  int redos{0};
  int recovered{0};      // trials found 'running' and marked incomplete at the start
  bool quit{false};      // the operator quit (or a terminating signal ended the run)
  bool terminated{false};  // a terminating signal (RunnerOptions::terminate) ended the run
  int stop_signal{0};      // that signal's number when known (common/realtime.h LastStopSignal)
  int remaining{0};      // trial indices not done at the end
};

class SessionRunner {
 public:
  /// `db`, `recorder`, `executor` and `console` must outlive the runner; `recorder` records
  /// into `db`'s file.
  SessionRunner(store::Database* db, store::Recorder* recorder, lab::TrialExecutor* executor,
                OperatorConsole* console, RunnerOptions options = {});

  /// Runs (or resumes) `protocol` for `participant_id`. Throws slb::Error for an unknown
  /// participant (before anything is written) or a protocol that does not fit the stored trials.
  RunSummary Run(const Protocol& protocol, const std::string& participant_id);

 private:
  std::unique_lock<std::mutex> LockDb() const;
  std::int64_t NowUs() const;
  /// Moves the session clock on to `session_us` if it is behind (fast mode skipped that time).
  void AdvanceTo(std::int64_t session_us);
  /// Waits `seconds` in real time (calling `tick` with the whole seconds left as they change, then
  /// `end_early`, every 50 ms); in fast mode only moves the session clock on. False when
  /// interrupted (abort or terminate) or ended early.
  bool Pause(double seconds, const std::function<void(int)>& tick = {},
             const std::function<bool()>& end_early = {});
  bool Interrupted() const;
  bool Terminating() const;
  // The loop of one run, the diagram above as states; each state is a function that does its
  // step and returns the next state:
  //   kPrompt     the console decides about the trial at the cursor (every trial done: kLastChance)
  //   kLastChance after the last trial, the console may redo the last one (else kEnd)
  //   kSkip       the trial stored as skipped; back to kPrompt
  //   kRedo       the done attempt superseded (the one redo path); back to kPrompt, which offers it
  //   kRun        preflight (the lab answers), countdown, the attempt, its result noted; kRest
  //               (a lab that does not answer, or an interrupted countdown: kPrompt, nothing started)
  //   kRest       the rest before the next trial (none when the belt did not run); then kPrompt
  //   kEnd        quit, end of protocol or a terminating signal
  enum class LoopState { kPrompt, kLastChance, kSkip, kRedo, kRun, kRest, kEnd };
  struct Loop;  // what the states share (session_runner.cc)
  RunSummary RunLoop(const Protocol& protocol, RunSummary summary, store::Participant participant,
                     ProtocolProgress progress);
  LoopState Prompt(Loop* loop);
  LoopState LastChance(Loop* loop);
  LoopState Skip(Loop* loop);
  LoopState Redo(Loop* loop);
  LoopState CountdownAndRun(Loop* loop);
  LoopState Rest(Loop* loop);
  void SayWhereTheRunResumes(Loop* loop);
  /// kEnd with the summary marked terminated when a terminating signal is set, else `otherwise`.
  LoopState EndIfTerminating(Loop* loop, LoopState otherwise) const;
  void RefreshProgress(Loop* loop);
  /// The writer lock let go (RunnerOptions::release_lock_between_trials) / taken back, trying for
  /// `wait_s` (then false, with what holds it in `*why`); a terminating signal ends the wait.
  void ReleaseLock();
  bool RetakeLock(double wait_s, std::string* why);
  void ClearInterrupt();
  /// Stores the note the console took with the last skip or redo (event `note`), if any.
  void StoreNote(std::optional<std::int64_t> trial_id, const std::string& what);
  /// Runs one attempt of `plan`; returns how it ended.
  TrialResult RunTrial(const Protocol& protocol, const store::Participant& participant, const lab::TrialPlan& plan,
                       int attempt, RunSummary* summary);
  void Supersede(const IndexProgress& index, int next_attempt);

  store::Database* db_;
  store::Recorder* recorder_;
  lab::TrialExecutor* executor_;
  OperatorConsole* console_;
  RunnerOptions options_;
  std::int64_t session_id_{0};
  std::int64_t clock_origin_us_{0};  // MonotonicUs at Run
  std::int64_t skipped_us_{0};  // fast mode: simulated time not spent on the steady clock
};

}  // namespace slb::protocol
