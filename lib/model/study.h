// The study's vocabulary (paper III), the one place it is written: its tasks and conditions, what
// each condition means for the equipment, how a trial can stop and what then becomes of it, and
// the kinds of the events a session records. Everything inside the toolkit speaks these enums; the
// words are made and read only where text is written or read (protocol files, the database's SQL
// binding, the LCM wire, JSON, the terminal, file importers), with the functions below.
//   HOnly  = human only: no backpack, no arms;
//   NoComp = backpack and arms worn, arms held still at their home posture;
//   Comp   = backpack and arms worn, arms driven by the balance controller.
//
// The vocabulary is closed. A protocol file may give a task or a condition its own name
// ("Baseline"), but each such name stands for exactly one of the enums, chosen by its semantics
// (which bow; backpack worn, controller on: ConditionFor), and two names for one enum are refused
// (lib/protocol/protocol.h). So a protocol's name is a label for the experimenter's screen, kept
// in Protocol::TaskLabel/ConditionLabel and in the protocol text each session stores; it never
// needs a representation of its own here, and the store, the wire and the analysis carry the enum.
// A word outside this vocabulary (a database written by hand, a foreign log) is refused where it is
// read, with the place and the list of words.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace slb::model {

enum class Task { kFrontalBow, kLateralBow };
enum class Condition { kHOnly, kNoComp, kComp };

/// What became of a trial attempt (lib/store/SCHEMA.md trials.status):
///  kRunning    started, not finished (at most one per session);
///  kCompleted  ended by a stop rule (timeout, button release, foot lift) with every stream whole:
///              the data the study uses;
///  kIncomplete its process died, it ended by a fault, or a stream was not whole (what is missing:
///              lib/store/completeness.h);
///  kSkipped    the operator skipped it (never ran);
///  kAborted    the operator aborted it while it ran;
///  kSuperseded a completed or skipped attempt the operator redid (a later attempt replaces it;
///              its data are kept; schema v1 stored these as kAborted).
enum class TrialStatus { kRunning, kCompleted, kIncomplete, kSkipped, kAborted, kSuperseded };
/// Why a trial stopped (SCHEMA.md trials.stop_reason; the stop rules are lib/lab/stop_rules.h).
enum class StopReason { kTimeout, kButtonRelease, kFootLift, kOperatorAbort, kFault };
/// The kinds of the events a session records (SCHEMA.md events.kind) besides a trial's stop,
/// which is recorded under its StopReason's word.
enum class EventKind {
  kSessionStart,         // "session_start": the protocol, its order and the lab
  kSessionEnd,           // "session_end"
  kTrialStart,           // "trial_start": the trial in the protocol's names
  kNote,                 // "note": the operator's note
  kSkip,                 // "skip": the operator skipped a trial
  kRedo,                 // "redo": the operator redid a trial
  kSuperseded,           // "superseded": on the attempt a redo replaces
  kFault,                // "fault": a fault outside the stop rules (samples not stored)
  kSamplesDropped,       // "samples_dropped": the recorder could not keep every sample
  kRecoveredIncomplete,  // "recovered_incomplete": a running trial found on reopen
  kLcmImport,            // "lcm_import": the session came from an LCM log
  kC3dImport,            // "c3d_import": the session or trial came from a C3D file
  kC3dEvent,             // "c3d_event": an event of the C3D file (detail: JSON)
};

inline constexpr Task kTasks[] = {Task::kFrontalBow, Task::kLateralBow};
inline constexpr Condition kConditions[] = {Condition::kHOnly, Condition::kNoComp, Condition::kComp};
inline constexpr TrialStatus kTrialStatuses[] = {TrialStatus::kRunning, TrialStatus::kCompleted,
                                                 TrialStatus::kIncomplete, TrialStatus::kSkipped,
                                                 TrialStatus::kAborted, TrialStatus::kSuperseded};
inline constexpr StopReason kStopReasons[] = {StopReason::kTimeout, StopReason::kButtonRelease, StopReason::kFootLift,
                                              StopReason::kOperatorAbort, StopReason::kFault};
inline constexpr EventKind kEventKinds[] = {EventKind::kSessionStart,   EventKind::kSessionEnd,
                                            EventKind::kTrialStart,     EventKind::kNote,
                                            EventKind::kSkip,           EventKind::kRedo,
                                            EventKind::kSuperseded,     EventKind::kFault,
                                            EventKind::kSamplesDropped, EventKind::kRecoveredIncomplete,
                                            EventKind::kLcmImport,      EventKind::kC3dImport,
                                            EventKind::kC3dEvent};

/// The verdict on a trial: a fault leaves it incomplete, the operator's abort aborted, every other
/// stop (timeout, button release, foot lift) completed when its streams are `whole`, else incomplete.
constexpr TrialStatus StatusFor(StopReason reason, bool whole = true) {
  switch (reason) {
    case StopReason::kFault: return TrialStatus::kIncomplete;
    case StopReason::kOperatorAbort: return TrialStatus::kAborted;
    default: return whole ? TrialStatus::kCompleted : TrialStatus::kIncomplete;
  }
}

/// The backpack with its arms is worn (NoComp, Comp).
constexpr bool WearsBackpack(Condition c) { return c != Condition::kHOnly; }
/// The balance controller drives the arms (Comp); otherwise the drivers hold them (NoComp).
constexpr bool ControllerOn(Condition c) { return c == Condition::kComp; }

// The words, as stored, sent and typed.
std::string_view TaskName(Task t);                 // "frontal_bow", "lateral_bow"
std::string_view ConditionName(Condition c);       // "HOnly", "NoComp", "Comp"
std::string_view TrialStatusName(TrialStatus s);   // "running", "completed", ...
std::string_view StopReasonName(StopReason r);     // "timeout", "button_release", ...
std::string_view EventKindName(EventKind k);       // "session_start", ...
std::optional<Task> ParseTask(std::string_view s);
std::optional<Condition> ParseCondition(std::string_view s);
std::optional<TrialStatus> ParseTrialStatus(std::string_view s);
std::optional<StopReason> ParseStopReason(std::string_view s);

/// The words of each list joined by ", " ("frontal_bow, lateral_bow"), for help texts and errors.
std::string TaskWords();
std::string ConditionWords();
std::string TrialStatusWords();
std::string StopReasonWords();

/// A protocol may give its own names to tasks and conditions ("Baseline" for HOnly); each stands
/// for one of the enums above, given by its semantics: which bow, and whether the backpack is worn
/// and the controller is on. The toolkit stores and sends the enums' names; the protocol's names
/// are shown to the experimenter.
std::string_view BowName(Task t);                    // "frontal", "lateral"
std::optional<Task> ParseBow(std::string_view s);
/// The condition with these semantics; none for a controller without the backpack.
std::optional<Condition> ConditionFor(bool wears_backpack, bool controller_on);
/// The equipment in words, for the banner at a condition change: "no backpack", "backpack on,
/// arms held still", "backpack on, arms driven by the balance controller".
std::string_view EquipmentText(Condition c);
/// The condition in a sentence, for data dictionaries (the BIDS participants' levels): "human
/// only: no backpack, no arms", ...
std::string_view ConditionDescription(Condition c);

}  // namespace slb::model
