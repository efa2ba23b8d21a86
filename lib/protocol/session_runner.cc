#include "protocol/session_runner.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <exception>
#include <thread>

#include "common/clock.h"
#include "common/error.h"
#include "common/realtime.h"

namespace slb::protocol {

namespace {

// "frontal_bow NoComp 2/5" in the protocol's names.
std::string Describe(const Protocol& protocol, const lab::TrialPlan& plan) {
  return protocol.TaskLabel(plan.task) + " " + protocol.ConditionLabel(plan.condition) + " " +
         std::to_string(plan.repetition) + "/" + std::to_string(plan.repetitions);
}

std::string FormatSeconds(double s) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3f s", s);
  return text;
}

}  // namespace

SessionRunner::SessionRunner(store::Database* db, store::Recorder* recorder, lab::TrialExecutor* executor,
                             OperatorConsole* console, RunnerOptions options)
    : db_(db), recorder_(recorder), executor_(executor), console_(console), options_(std::move(options)) {
  SLB_DEMAND(db_ != nullptr && recorder_ != nullptr && executor_ != nullptr && console_ != nullptr,
             "SessionRunner needs a database, a recorder, an executor and a console");
}

std::unique_lock<std::mutex> SessionRunner::LockDb() const {
  if (options_.db_mutex == nullptr) return {};
  return std::unique_lock<std::mutex>(*options_.db_mutex);
}

// The session clock (µs since Run began): the monotonic clock plus what fast mode skipped. A fast
// (not real-time) run simulates its trials, countdowns and rests faster than they would take, so
// the clock is moved on by what was skipped: everything a session stores (events, trials'
// start_utime, samples on the trial clock) lies on one timeline whose trials never overlap.
std::int64_t SessionRunner::NowUs() const {
  return MonotonicUs() - clock_origin_us_ + skipped_us_;
}

void SessionRunner::AdvanceTo(std::int64_t session_us) {
  const std::int64_t now = NowUs();
  if (session_us > now) skipped_us_ += session_us - now;
}

bool SessionRunner::Interrupted() const {
  return (options_.abort != nullptr && options_.abort->load()) || Terminating();
}

bool SessionRunner::Terminating() const { return options_.terminate != nullptr && options_.terminate->load(); }

bool SessionRunner::Pause(double seconds, const std::function<void(int)>& tick,
                          const std::function<bool()>& end_early) {
  if (seconds <= 0) return !Interrupted();
  if (!options_.real_time) {
    AdvanceTo(NowUs() + static_cast<std::int64_t>(std::llround(seconds * 1e6)));
    return !Interrupted();
  }
  // Slices of at most 50 ms, so an interrupt ends the wait within 50 ms.
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int shown = -1;
  for (;;) {
    if (Interrupted()) return false;
    const auto now = std::chrono::steady_clock::now();
    if (now >= end) return true;
    const double left = std::chrono::duration<double>(end - now).count();
    const int whole = static_cast<int>(std::ceil(left - 1e-9));
    if (tick && whole != shown) {
      tick(whole);
      shown = whole;
    }
    if (end_early && end_early()) return false;
    std::this_thread::sleep_for(std::min(std::chrono::duration<double>(0.05), std::chrono::duration<double>(left)));
  }
}

namespace {

std::string SignalText() {
  const int s = LastStopSignal();
  return s == SIGTERM ? "SIGTERM" : s == SIGHUP ? "SIGHUP" : s == SIGINT ? "SIGINT" : "a stop request";
}

}  // namespace

RunSummary SessionRunner::Run(const Protocol& protocol, const std::string& participant_id) {
  clock_origin_us_ = MonotonicUs();
  skipped_us_ = 0;
  RunSummary summary;
  store::Participant participant;
  ProtocolProgress progress;
  {
    auto lock = LockDb();
    const auto found = db_->GetParticipant(participant_id);
    if (!found) {
      throw Error(db_->path() + ": no participant '" + participant_id + "' (add it with `slb participant add`)");
    }
    participant = *found;
    // Check that the stored trials fit the protocol before anything is written.
    progress = ReadProgress(db_, participant_id, protocol);
    if (options_.recover_interrupted) summary.recovered = db_->RecoverInterruptedTrials();
    if (summary.recovered > 0) progress = ReadProgress(db_, participant_id, protocol);
    store::SessionInfo info;
    info.participant_id = participant_id;
    info.protocol_name = protocol.name;
    info.protocol_toml = protocol.source_text;
    info.software_version = options_.software_version;
    info.lab_backend = executor_->backend();
    info.seed = options_.seed;
    session_id_ = db_->CreateSession(info);
    summary.session_id = session_id_;
    db_->AddEvent(session_id_, std::nullopt, NowUs(), model::EventKind::kSessionStart,
                  "protocol " + protocol.name + ": " + std::to_string(progress.trials.size() - progress.remaining) +
                      " of " + std::to_string(progress.trials.size()) + " trials done before this run; " +
                      std::to_string(summary.recovered) + " interrupted trial(s) marked incomplete; order " +
                      DescribeOrder(protocol, progress.order));
  }
  try {
    summary = RunLoop(protocol, summary, participant, std::move(progress));
    std::string why;
    if (!RetakeLock(5.0, &why)) {
      console_->OnMessage("the session cannot be closed while another writer holds the database: " + why +
                          "; waiting for it (the session stays open if this process is stopped now)");
      if (!RetakeLock(1e9, &why)) throw Error(why);
    }
  } catch (const std::exception& e) {
    // Never leave the session open: close it with what went wrong, then report the error.
    try {
      std::string why;
      RetakeLock(5.0, &why);
      auto lock = LockDb();
      db_->AddEvent(session_id_, std::nullopt, NowUs(), model::EventKind::kSessionEnd, std::string("error: ") + e.what());
      db_->EndSession(session_id_);
    } catch (const std::exception&) {
      // The database itself failed: the next run recovers (RecoverInterruptedTrials).
    }
    throw;
  }
  {
    auto lock = LockDb();
    const ProtocolProgress end = ReadProgress(db_, participant_id, protocol);
    summary.remaining = end.remaining;
    const std::string why = summary.terminated ? "ended by " + SignalText()
                            : summary.quit     ? std::string("operator quit")
                                               : std::string("end of protocol");
    db_->AddEvent(session_id_, std::nullopt, NowUs(), model::EventKind::kSessionEnd,
                  why + "; " + std::to_string(summary.remaining) + " trial(s) remaining");
    db_->EndSession(session_id_);
  }
  return summary;
}

// What the states of one run share.
struct SessionRunner::Loop {
  const Protocol& protocol;
  store::Participant participant;
  ProtocolProgress progress;
  RunSummary summary;
  int total{0};
  int cursor{-1};  // the trial the prompt offers; -1: every trial is done
  int index{-1};   // the trial kSkip, kRedo and kRun act on
  /// The last done trial handled in this run (what a redo repeats while it stays done).
  std::optional<int> last_done_here{};
  int fault_index{-1};  // the trial whose last attempts faulted, faults_in_a_row of them
  int faults_in_a_row{0};
  std::string last_fault{};
  bool after_abort{false};  // the last trial run was aborted by the operator
  bool rest_due{false};     // the last trial run moved the belt: the participant rests
  bool handled_any{false};  // a trial was offered at the prompt in this run

  IndexProgress& At(int i) { return progress.trials[static_cast<std::size_t>(i)]; }

  // The trial a redo repeats: the last done trial handled in this run; when there is none (a
  // resume) or it is undone again, the last done index before `shown` (-1: before the end).
  std::optional<int> RedoCandidate(int shown) {
    if (last_done_here && *last_done_here != shown && At(*last_done_here).done) return last_done_here;
    for (int i = (shown < 0 ? total : shown) - 1; i >= 0; --i) {
      if (At(i).done) return i;
    }
    return std::nullopt;
  }

  // The question for the trial `shown` (-1: every trial is done).
  OperatorPrompt MakePrompt(int shown) {
    OperatorPrompt prompt;
    prompt.total = total;
    prompt.done = total - progress.remaining;
    prompt.after_abort = after_abort;
    prompt.trials = &progress.trials;
    if (shown >= 0) {
      prompt.plan = &At(shown).plan;
      prompt.attempt = At(shown).max_attempt + 1;
      prompt.faults_in_a_row = fault_index == shown ? faults_in_a_row : 0;
      prompt.last_fault = fault_index == shown ? last_fault : "";
    }
    prompt.redo_index = RedoCandidate(shown);
    if (prompt.redo_index) {
      prompt.redo_plan = &At(*prompt.redo_index).plan;
      prompt.redo_attempt = At(*prompt.redo_index).max_attempt + 1;
      prompt.redo_from_earlier_run = !last_done_here || *last_done_here != *prompt.redo_index;
    }
    return prompt;
  }

  // Counts consecutive faults of one trial, and trials not whole (what AutoOperator's retry-once
  // rule reads).
  void NoteResult(const TrialResult& result) {
    if (result.status == model::TrialStatus::kIncomplete) {
      faults_in_a_row = (fault_index == index) ? faults_in_a_row + 1 : 1;
      fault_index = index;
      last_fault = result.outcome.detail;
    } else if (fault_index == index) {
      fault_index = -1;
      faults_in_a_row = 0;
    }
    after_abort = result.outcome.reason == model::StopReason::kOperatorAbort;
  }
};

RunSummary SessionRunner::RunLoop(const Protocol& protocol, RunSummary summary,
                                  store::Participant participant, ProtocolProgress progress) {
  Loop loop{protocol, std::move(participant), std::move(progress), summary};
  loop.total = static_cast<int>(loop.progress.trials.size());
  loop.cursor = loop.progress.NextUndone(0);
  SayWhereTheRunResumes(&loop);
  LoopState state = LoopState::kPrompt;
  while (state != LoopState::kEnd) {
    switch (state) {
      case LoopState::kPrompt:
        state = Prompt(&loop);
        break;
      case LoopState::kLastChance:
        state = LastChance(&loop);
        break;
      case LoopState::kSkip:
        state = Skip(&loop);
        break;
      case LoopState::kRedo:
        state = Redo(&loop);
        break;
      case LoopState::kRun:
        state = CountdownAndRun(&loop);
        break;
      case LoopState::kRest:
        state = Rest(&loop);
        break;
      case LoopState::kEnd:
        break;
    }
  }
  return loop.summary;
}

// A resume says where it starts and how the earlier attempt of that trial ended (interrupted by
// a process that died, a fault, an abort, a redo), so the experimenter knows what happened.
void SessionRunner::SayWhereTheRunResumes(Loop* loop) {
  if (loop->summary.recovered > 0) {
    console_->OnMessage(std::to_string(loop->summary.recovered) +
                        " trial(s) were still running when the last run ended (the process stopped): "
                        "stored as incomplete, they are run again");
  }
  if (loop->cursor < 0) return;
  const IndexProgress& at = loop->At(loop->cursor);
  if (loop->cursor == 0 && !at.latest) return;  // a fresh start
  std::string text =
      "resuming at trial " + std::to_string(loop->cursor + 1) + " of " + std::to_string(loop->total);
  if (at.latest) {
    text += "; its last attempt (" + std::to_string(at.latest->spec.attempt) + ") ended " +
            std::string(model::TrialStatusName(at.latest->status));
    if (at.latest->stop_reason)
      text += " (" + std::string(model::StopReasonName(*at.latest->stop_reason)) + ")";
  }
  console_->OnMessage(text);
}

SessionRunner::LoopState SessionRunner::EndIfTerminating(Loop* loop, LoopState otherwise) const {
  if (!Terminating()) return otherwise;
  loop->summary.quit = loop->summary.terminated = true;
  loop->summary.stop_signal = LastStopSignal();
  return LoopState::kEnd;
}

void SessionRunner::ClearInterrupt() {
  if (options_.abort != nullptr) options_.abort->store(false);
}

void SessionRunner::StoreNote(std::optional<std::int64_t> trial_id, const std::string& what) {
  const std::string note = console_->TakeNote();
  if (note.empty()) return;
  auto lock = LockDb();
  db_->AddEvent(session_id_, trial_id, NowUs(), model::EventKind::kNote, what + ": " + note);
}

SessionRunner::LoopState SessionRunner::Prompt(Loop* loop) {
  if (Terminating()) return EndIfTerminating(loop, LoopState::kEnd);
  ClearInterrupt();  // a Ctrl-C already handled (rest, countdown) does not quit the prompt
  if (loop->cursor < 0) return LoopState::kLastChance;
  loop->handled_any = true;
  const OperatorPrompt prompt = loop->MakePrompt(loop->cursor);
  ReleaseLock();  // the file is free while the experimenter decides
  const OperatorAction action = console_->Decide(prompt);
  if (Terminating()) return EndIfTerminating(loop, LoopState::kEnd);
  if (std::string why; action != OperatorAction::kQuit && !RetakeLock(5.0, &why)) {
    console_->OnMessage("nothing done: " + why + "; answer again once it is free");
    return LoopState::kPrompt;
  }
  switch (action) {
    case OperatorAction::kQuit:
      loop->summary.quit = true;
      return LoopState::kEnd;
    case OperatorAction::kNext:
      loop->after_abort = false;
      loop->cursor = loop->progress.NextUndone(loop->cursor + 1);
      return LoopState::kPrompt;
    case OperatorAction::kSkip:
      loop->index = loop->cursor;
      return LoopState::kSkip;
    case OperatorAction::kRedo:
      if (!prompt.redo_index) {
        console_->OnMessage("nothing to redo yet");
        return LoopState::kPrompt;
      }
      loop->index = *prompt.redo_index;
      return LoopState::kRedo;
    case OperatorAction::kStart:
      break;
  }
  loop->index = loop->cursor;
  return LoopState::kRun;
}

// Every trial is done: one last chance to redo the last one.
SessionRunner::LoopState SessionRunner::LastChance(Loop* loop) {
  if (!loop->handled_any) return LoopState::kEnd;
  const OperatorPrompt last = loop->MakePrompt(-1);
  if (!last.redo_index) return LoopState::kEnd;
  ReleaseLock();
  if (console_->Decide(last) != OperatorAction::kRedo) return LoopState::kEnd;
  if (std::string why; !RetakeLock(5.0, &why)) {
    console_->OnMessage("nothing done: " + why + "; answer again once it is free");
    return LoopState::kLastChance;
  }
  loop->index = *last.redo_index;
  return EndIfTerminating(loop, LoopState::kRedo);
}

SessionRunner::LoopState SessionRunner::Skip(Loop* loop) {
  const lab::TrialPlan& plan = loop->At(loop->index).plan;
  std::int64_t id = 0;
  {
    auto lock = LockDb();
    const store::TrialSpec spec{session_id_,    plan.index,      plan.task,
                                plan.condition, plan.repetition, loop->At(loop->index).max_attempt + 1,
                                NowUs()};
    id = db_->AddSkippedTrial(spec);
    db_->AddEvent(session_id_, id, NowUs(), model::EventKind::kSkip,
                  Describe(loop->protocol, plan) + " skipped by the operator");
  }
  StoreNote(id, "skip of trial " + std::to_string(plan.index + 1));
  ++loop->summary.skipped;
  console_->OnSkipped(plan);
  loop->last_done_here = loop->index;
  loop->after_abort = false;
  RefreshProgress(loop);
  loop->cursor = loop->progress.NextUndone(loop->index + 1);
  return LoopState::kPrompt;
}

// The one redo path (from the prompt and after the last trial): the done attempt is superseded
// (with the operator's note on it), then the trial runs again.
SessionRunner::LoopState SessionRunner::Redo(Loop* loop) {
  IndexProgress& target = loop->At(loop->index);
  const int attempt = target.max_attempt + 1;
  console_->OnMessage("redo: trial " + std::to_string(loop->index + 1) + " again as attempt " +
                      std::to_string(attempt));
  const std::optional<std::int64_t> superseded =
      target.latest ? std::optional<std::int64_t>(target.latest->id) : std::nullopt;
  Supersede(target, attempt);
  StoreNote(superseded, "redo of trial " + std::to_string(loop->index + 1));
  ++loop->summary.redos;
  // Back to the prompt, as after a skip: it offers the superseded trial (Enter runs it); once it
  // is done again the cursor moves on to the first undone trial after it.
  RefreshProgress(loop);
  loop->cursor = loop->index;
  return LoopState::kPrompt;
}

void SessionRunner::RefreshProgress(Loop* loop) {
  auto lock = LockDb();
  loop->progress = ReadProgress(db_, loop->participant.id, loop->protocol);
}

// Runs the next attempt of trial loop->index after a countdown; an interrupted countdown starts
// nothing (back to the prompt, which offers that trial if it is undone, as a superseded one is).
SessionRunner::LoopState SessionRunner::CountdownAndRun(Loop* loop) {
  const int index = loop->index;
  const lab::TrialPlan plan = loop->At(index).plan;
  // Before the countdown, not after it: does the lab answer? What is missing and what to start,
  // and nothing is started or stored (back to the prompt, which offers the same trial).
  if (const std::string missing = executor_->Preflight(&plan); !missing.empty()) {
    console_->OnNotStarted(plan, missing);
    RefreshProgress(loop);
    if (!loop->At(index).done) loop->cursor = index;
    return LoopState::kPrompt;
  }
  if (options_.real_time && loop->protocol.countdown_s > 0) {
    const bool done = Pause(loop->protocol.countdown_s, [&](int left) { console_->OnCountdown(plan, left); });
    if (!done) {
      ClearInterrupt();
      console_->OnMessage("countdown interrupted: trial " + std::to_string(index + 1) + " not started");
      RefreshProgress(loop);
      if (!loop->At(index).done) loop->cursor = index;
      return LoopState::kPrompt;
    }
  }
  const TrialResult result =
      RunTrial(loop->protocol, loop->participant, plan, loop->At(index).max_attempt + 1, &loop->summary);
  RefreshProgress(loop);
  loop->NoteResult(result);
  loop->rest_due = result.outcome.belt_ran;
  if (loop->At(index).done) {
    loop->last_done_here = index;
    // The shown trial done: on to the next undone one. A done redo of an earlier trial leaves the
    // cursor where it was.
    if (index == loop->cursor) loop->cursor = loop->progress.NextUndone(loop->cursor + 1);
  } else {
    loop->cursor = index;  // a fault or an abort: offer the same trial again (retry / next / quit)
  }
  return LoopState::kRest;
}

SessionRunner::LoopState SessionRunner::Rest(Loop* loop) {
  if (loop->cursor < 0 || Terminating() || loop->protocol.rest_s <= 0) return LoopState::kPrompt;
  if (!loop->rest_due) {
    console_->OnMessage("no rest: the belt did not run");
    return LoopState::kPrompt;
  }
  const lab::TrialPlan* next = &loop->At(loop->cursor).plan;
  ReleaseLock();  // the trial is stored: the file is free during the rest (the prompt takes it back)
  const bool rested = Pause(
      loop->protocol.rest_s, [&](int left) { console_->OnRest(next, left); },
      [&] { return console_->RestEndRequested(); });
  console_->OnRest(next, 0);
  if (!rested && !Terminating()) console_->OnMessage("rest ended early");
  return LoopState::kPrompt;
}

void SessionRunner::ReleaseLock() {
  if (!options_.release_lock_between_trials) return;
  auto lock = LockDb();
  db_->ReleaseWriterLock();
}

bool SessionRunner::RetakeLock(double wait_s, std::string* why) {
  if (!options_.release_lock_between_trials) return true;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  for (;;) {
    try {
      auto lock = LockDb();
      db_->RetakeWriterLock();
      return true;
    } catch (const Error& e) {
      *why = e.what();
    }
    if (std::chrono::steady_clock::now() >= end || Terminating()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

void SessionRunner::Supersede(const IndexProgress& index, int next_attempt) {
  auto lock = LockDb();
  if (!index.done || !index.latest) return;  // nothing stands for this index: the redo is a plain rerun
  db_->SupersedeTrial(index.latest->id, next_attempt, NowUs());
}

TrialResult SessionRunner::RunTrial(const Protocol& protocol, const store::Participant& participant,
                                    const lab::TrialPlan& plan, int attempt, RunSummary* summary) {
  TrialResult result;
  result.attempt = attempt;
  std::int64_t start_us = 0;
  {
    auto lock = LockDb();
    start_us = NowUs();
    store::TrialSpec spec{session_id_, plan.index, plan.task, plan.condition, plan.repetition, attempt, start_us};
    result.trial_id = db_->StartTrial(spec);
    db_->AddEvent(session_id_, result.trial_id, start_us, model::EventKind::kTrialStart,
                  Describe(protocol, plan) + " attempt " + std::to_string(attempt));
  }
  ++summary->trials_run;
  const store::Recorder::Stats before = recorder_->GetStats();
  console_->OnTrialStarted(plan, result.trial_id, attempt);
  const std::function<void(const lab::LiveStatus&)> live = [this](const lab::LiveStatus& s) { console_->OnLive(s); };
  try {
    store::Database* lookups = options_.executor_database != nullptr ? options_.executor_database : db_;
    lab::TrialPlan timed = plan;
    timed.clock_origin_us = start_us;
    result.outcome = executor_->Run(timed, participant, result.trial_id, lookups, recorder_, live, options_.abort);
  } catch (const std::exception& e) {
    // The interface says lab faults are returned, not thrown; anything thrown is a fault too.
    result.outcome.reason = model::StopReason::kFault;
    result.outcome.duration_s = static_cast<double>(NowUs() - start_us) * 1e-6;
    result.outcome.detail = std::string("the executor threw: ") + e.what();
  }
  // A Ctrl-C that aborted this trial is handled; a terminating signal stays set (RunLoop ends).
  if (options_.abort != nullptr) options_.abort->store(false);
  std::optional<double> duration;
  if (std::isfinite(result.outcome.duration_s) && result.outcome.duration_s >= 0) duration = result.outcome.duration_s;
  // The trial's samples end at start + duration on the session clock: what follows comes after.
  if (duration) AdvanceTo(start_us + static_cast<std::int64_t>(std::llround(*duration * 1e6)));
  try {
    recorder_->Flush();
  } catch (const std::exception& e) {
    auto lock = LockDb();
    db_->FinishTrial(result.trial_id, model::TrialStatus::kIncomplete, model::StopReason::kFault, duration);
    db_->AddEvent(session_id_, result.trial_id, NowUs(), model::EventKind::kFault, std::string("samples not stored: ") + e.what());
    throw;
  }
  // A trial whose streams are not whole is not completed; the reason joins its outcome's detail.
  const model::TrialStatus status = model::StatusFor(result.outcome.reason, result.outcome.not_whole.empty());
  result.status = status;
  if (!result.outcome.not_whole.empty() && status == model::TrialStatus::kIncomplete &&
      result.outcome.reason != model::StopReason::kFault) {  // a fault says what happened itself
    result.outcome.detail +=
        (result.outcome.detail.empty() ? "" : "; ") + std::string("not whole: ") + result.outcome.not_whole;
  }
  {
    auto lock = LockDb();
    db_->FinishTrial(result.trial_id, status, result.outcome.reason, duration,
                     result.outcome.completeness.empty() ? nullptr : &result.outcome.completeness);
    std::string detail = "after " + FormatSeconds(duration.value_or(0.0));
    if (!result.outcome.detail.empty()) detail += ": " + result.outcome.detail;
    db_->AddEvent(session_id_, result.trial_id, NowUs(), result.outcome.reason, detail);
    // The recorder drops samples rather than block a producer; say so on the trial if it did.
    const store::Recorder::Stats after = recorder_->GetStats();
    std::string dropped;
    for (std::size_t k = 0; k < store::kNumStreams; ++k) {
      const std::int64_t n = after.dropped[k] - before.dropped[k];
      if (n > 0) dropped += (dropped.empty() ? "" : ", ") + std::to_string(n) + " " + store::StreamTable(static_cast<store::Stream>(k));
    }
    if (!dropped.empty()) db_->AddEvent(session_id_, result.trial_id, NowUs(), model::EventKind::kSamplesDropped, "recorder queue full: " + dropped);
  }
  switch (status) {
    case model::TrialStatus::kCompleted: ++summary->completed; break;
    case model::TrialStatus::kAborted: ++summary->aborted; break;
    default: ++summary->faults; break;
  }
  console_->OnTrialFinished(plan, result);
  return result;
}

}  // namespace slb::protocol
