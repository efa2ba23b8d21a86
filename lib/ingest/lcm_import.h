// `slb import lcm`: an lcm-logger log of the lab's channels (lib/comm/channels.h) into the study
// database, trial by trial, as the session runner records them live (lcm_trial.cc), so a session
// recorded with the standard LCM tools (lcm-logger, LCM's log file format: comm/lcm_log.h) can be
// analysed like one this toolkit ran. rosbag2's bag conversion is the model: read every message,
// keep the channels we know, count what does not decode.
//
// Trials come from SLB_TRIAL_EVENT (lib/comm/trial_wire.h), in log order: "trial_start" (its JSON
// detail gives task, condition, participant, height, mass) opens a trial; "treadmill_on" starts
// the recording (its utime is the trial's start_utime); "trial_end" (detail: the stop reason) ends
// it. Between the two, every message of the sample channels is stored with its own utime (the
// lab's clock, microseconds since the epoch, which is the imported session's clock). The belt
// command is the latest SLB_TREADMILL_COMMAND. Status from the stop reason as the runner does:
// fault -> incomplete, operator_abort -> aborted, otherwise completed; a trial the log cuts short
// (no trial_end, or a new trial_start) is incomplete with stop reason fault.
//
// Every decode is guarded: a message that does not decode, a trial_start whose detail is not the
// expected JSON, an unknown stop reason, a sample that fails its checks (lcm_samples.h) is
// counted per channel and reported, never a crash. Trials of another participant than the one
// asked for are left out and counted. Channels the toolkit does not know are counted, not stored.
// With the lab key (LcmImportOptions::key), an event that fails its MAC or replay check is counted,
// reported and left out before it is decoded.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "comm/lab_key.h"
#include "lab/stream_tally.h"
#include "model/study.h"
#include "store/database.h"

namespace slb::ingest {

struct LcmImportOptions {
  std::string participant;               // only this participant's trials are imported
  std::string protocol_name{"lcm_log"};  // sessions.protocol_name of the new session
  std::string software_version;
  /// A log damaged or cut short at byte N: false (the default) refuses it before anything is written,
  /// naming the byte; true imports the events before it, the trial cut there incomplete (a fault).
  bool partial{false};
  // The lab key the log's messages were signed with (comm/message_auth.h): each event is verified
  // (MAC, replay) and its trailer removed before it is decoded; one that fails is counted, reported
  // and left out. None: the log's messages are taken as they are (an unauthenticated lab).
  std::optional<comm::LabKey> key;
  // What makes a stream whole (lab/stream_tally.h: the live recorder's rules and defaults), and the
  // units its expected counts are multiplied by: the lab's plates (sim::kNumPlates) and the
  // backpack's arms (data/backpack.toml: two), as the live runner counts them.
  lab::CompletenessRules completeness;
  int num_plates{2};
  int num_arms{2};
};

/// One imported trial: its status and, when a stream was not whole, what it missed.
struct TrialImport {
  std::int64_t trial_id{0};
  model::TrialStatus status{model::TrialStatus::kIncomplete};
  std::string not_whole;  // store::NotWholeText of its streams, and a second sender named; "" : whole
};

struct ChannelCount {
  long messages{0};   // events on the channel
  long stored{0};     // sample rows stored
  long malformed{0};  // did not decode or failed the checks
  long unauthentic{0};  // with a key: unsigned, a MAC that does not verify, or replayed (left out)
};

struct LcmImportSummary {
  std::int64_t session_id{0};
  std::vector<std::int64_t> trial_ids;
  std::vector<TrialImport> trials;  // in trial_ids' order
  long events{0};  // log events read
  std::map<std::string, ChannelCount> channels;
  long other_participant_trials{0};
  bool participant_created{false};
  std::vector<std::string> problems;  // each malformed or cut-short item, with the event number
  std::string damage;  // "byte N: what" where the log stopped being readable (comm/lcm_log.h); empty if whole
};

/// Imports `log_path` into `db`. Throws slb::Error, before anything is written, when the file is not
/// an LCM log (cannot be opened, or no event could be read), is damaged (unless options.partial:
/// the message names the byte), holds no trial of `options.participant` (the message lists the
/// participants it does hold), or none of its trials of the participant starts (no treadmill_on
/// after its trial_start: e.g. a reversed log). The participant is created from the first
/// trial_start's height and mass when the database does not have it.
/// Samples are checked as the live recorder checks them (comm/plausible.h: markers, plates, belt;
/// counted as malformed when outside the device's bounds); a trial with no motion-capture and no
/// force-plate row, or an implausible duration (comm::PlausibleDuration), is stored incomplete
/// (stop reason fault), never completed.
/// Every stream of a trial is counted as the live runner counts it (lab::StreamTally, on the
/// messages' own time stamps from treadmill_on to trial_end; the sender is the lab key's sender id
/// with options.key, else unknown): its completeness rows are stored with the trial
/// (store/completeness.h), and a trial with a stream that is not whole (too few messages, a gap,
/// duplicates, a second sender) is stored incomplete with the reason, as live. A duplicate or a
/// second sender's message is counted and not stored.
LcmImportSummary ImportLcmLog(const std::string& log_path, store::Database* db,
                              const LcmImportOptions& options);

}  // namespace slb::ingest
