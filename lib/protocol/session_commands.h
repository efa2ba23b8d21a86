// What `slb session run` and `slb session status` do, behind their command lines (the rules of
// sessions, redo, skip and resume: lib/protocol/README.md).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lab/executors.h"
#include "protocol/session_runner.h"

namespace slb::protocol {

struct SessionRunRequest {
  std::string db_path, participant;
  std::filesystem::path protocol_path;  // empty: protocols/balance_study.toml
  lab::LabKind lab{lab::LabKind::kSim};
  std::string lcm_url;
  bool fast{false}, yes{false};
  bool line_mode{false};      // one line per event even on a terminal of 80 columns or more (no fixed screen)
  bool allow_lcm_ttl{false};  // lcm: take a udpm URL with ttl > 0 (README, Security and safety)
  comm::LabKeyChoice lab_key;  // lcm: --lab-key / --insecure-no-lab-key (comm/lab_key.h)
  std::uint64_t seed{1};
};

/// Checks everything that can be refused before the database is opened for writing (the file,
/// the participant, the protocol against the stored trials, the lab), then runs the session on the
/// terminal. `on_start` is called with one line saying what runs, before the first trial.
RunSummary RunSession(const SessionRunRequest& request, const std::function<void(const std::string&)>& on_start);
/// "session 3: 5 trial(s) run, ...": the summary line.
std::string SummaryLine(const RunSummary& s);
/// The exit code of `slb session run`: 0 when the protocol is done or the operator quit (q, or
/// Ctrl-C at a prompt), 1 when trials remain after faults, 128 + the signal when SIGTERM or
/// SIGHUP ended the run (the session is closed all the same).
int ExitCode(const RunSummary& s);

struct SessionStatusRequest {
  std::string db_path, participant;
  std::filesystem::path protocol_path;  // empty: the protocol of the latest session, else the default
};
/// One trial index of the protocol and its latest attempt (any session).
struct TrialIndexStatus {
  int index{0};
  model::Task task{model::Task::kFrontalBow};
  model::Condition condition{model::Condition::kHOnly};
  int repetition{1};
  int attempt{0};                             // the highest attempt; 0 when never attempted
  std::optional<model::TrialStatus> status;   // none: pending (never attempted)
  std::optional<model::StopReason> stop_reason;
  std::optional<double> duration_s;
  std::string damaged;  // the latest attempt's data do not verify (store/digests.h): the first problem; empty when whole
  std::string not_whole;  // what its streams missed at the source (store/completeness.h); "": whole or not counted
};

/// Where a participant stands in a protocol (progress.h), as `slb session status` shows it.
struct SessionStatusReport {
  std::string participant, protocol;
  int completed{0}, skipped{0}, incomplete{0}, remaining{0};
  std::vector<TrialIndexStatus> trials;  // one per protocol trial index; total = trials.size()
  int damaged{0};                        // trials whose latest attempt does not verify (`slb session status` exits 2)

  /// {participant, protocol, total, completed, skipped, incomplete, remaining, trials[{index (0-based),
  /// trial (index + 1: the number the prompt and the text show), task, condition, repetition,
  /// attempt, status ("pending" when never attempted), stop_reason, duration_s, not_whole (null or what its
  /// streams missed), damaged (null or the problem)}], damaged}: what `slb session status --json` prints.
  nlohmann::json ToJson() const;
};

SessionStatusReport SessionStatus(const SessionStatusRequest& request);
/// The same as a table.
std::string SessionStatusText(const SessionStatusReport& status);

}  // namespace slb::protocol
