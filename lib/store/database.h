// slb::store::Database: the one writer of an slbalance database (participants, sessions, trials,
// events, markers, analyses). Its connection holds the file's writer lock (FileLock), so a
// second writer process is refused at open; the Recorder (recorder.h) writes the sample streams
// on its own connection under this same lock. Single-threaded: use it from one thread (a worker
// thread opens its own read-only Database on the same file).
// Statements are prepared on first use and reused (bind -> step -> reset). All SQL of the toolkit
// is in lib/store: the connection is not part of this interface (sample_io.h reads and writes the
// sample streams through a Database).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "store/completeness.h"
#include "store/records.h"
#include "store/schema.h"
#include "store/sqlite.h"

namespace slb::store {

class DatabaseAccess;  // lib/store's own access to the connection (database_access.h)
class SampleInserter;

class Database {
 public:
  /// Opens or creates `path` (see OpenDatabase for what is refused). Read-write opens take the
  /// writer lock "<path>.lock".
  explicit Database(const std::string& path, const OpenOptions& options = {});
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database();

  const std::string& path() const { return connection_->path(); }
  bool read_only() const { return options_.read_only; }
  const OpenOptions& options() const { return options_; }
  /// PRAGMA user_version of the open file: kSchemaVersion, or older for a file opened read-only.
  int schema_version() const { return schema_version_; }

  // Participants. AddParticipant validates (ValidateParticipant) and refuses a duplicate id.
  void AddParticipant(const Participant& participant);
  std::optional<Participant> GetParticipant(const std::string& id);
  std::vector<Participant> ListParticipants();  // ordered by id

  // Sessions.
  int64_t CreateSession(const SessionInfo& info);
  Session GetSession(int64_t session_id);
  std::vector<Session> ListSessions(const std::string& participant_id);
  void EndSession(int64_t session_id);

  // Trials. A session has at most one running trial; StartTrial refuses a second.
  int64_t StartTrial(const TrialSpec& spec);
  /// Ends a running trial with `status` (not kRunning); duration_s >= 0 when given. In the same
  /// transaction, the digest of each of its streams as stored now (digests.h): call it after the
  /// trial's last sample is committed (Recorder::Flush). With `completeness`, its streams' counts
  /// at the source (completeness.h) in the same transaction.
  void FinishTrial(int64_t trial_id, model::TrialStatus status, std::optional<model::StopReason> stop_reason,
                   std::optional<double> duration_s,
                   const std::vector<StreamCompleteness>* completeness = nullptr);
  /// Records a trial the protocol skipped (status skipped, never ran).
  int64_t AddSkippedTrial(const TrialSpec& spec);
  /// A redo replaces trial `trial_id` (completed or skipped) by a new attempt `next_attempt` of
  /// its index: in one transaction its status becomes superseded (stop reason, duration and data
  /// kept) and two events are logged at session clock `utime`: `superseded` on the trial and
  /// `redo` on the session. Throws slb::Error when the trial is not completed or skipped.
  void SupersedeTrial(int64_t trial_id, int next_attempt, int64_t utime);
  Trial GetTrial(int64_t trial_id);
  std::vector<Trial> ListTrials(int64_t session_id);  // ordered by idx, attempt
  /// Crash recovery: every trial still 'running' (its process died before FinishTrial) becomes
  /// 'incomplete' with ended_utc = now, and an 'recovered_incomplete' event is logged. Returns
  /// how many. Safe only because this Database holds the writer lock (no live writer exists).
  int RecoverInterruptedTrials();

  /// Runs `body` in one transaction of this connection: all it writes is kept, or none of it when it
  /// throws (an importer: a full disk leaves no empty session and no running trial). SampleWriters
  /// and FinishTrial inside it write into it; calls that open a transaction of their own
  /// (AddAnalysisResults, AddMarkers, RecoverInterruptedTrials, SupersedeTrial) must not be made in it.
  void InOneTransaction(const std::function<void()>& body);

  /// Between a session's trials (lib/protocol, `slb session run`): the writer lock let go while
  /// nothing is written and no trial runs, so another writer (`slb participant add`, another
  /// session's setup) can use the file meanwhile; SQLite's own locking (WAL, busy timeout) keeps
  /// each write whole. Retake it before this Database (or its Recorder) writes again: it throws
  /// slb::Error naming the holder (file_lock.h LockHolder) when another writer has it. Both are
  /// no-ops when this Database holds no lock (":memory:", read-only).
  void ReleaseWriterLock();
  void RetakeWriterLock();

  /// The id of marker `name` in the markers table, inserted on first use.
  int64_t MarkerId(const std::string& name);
  /// Every marker, by id.
  std::vector<Marker> ListMarkers();
  /// Inserts `markers` with their ids, in one transaction (a copy of another database's table);
  /// throws slb::Error when an id or a name is taken by another marker.
  void AddMarkers(const std::vector<Marker>& markers);

  /// Appends one event, of a kind of the study vocabulary or a trial's stop under its reason's word;
  /// trial_id may be absent for session-level events.
  void AddEvent(int64_t session_id, std::optional<int64_t> trial_id, int64_t utime, model::EventKind kind,
                const std::string& detail);
  void AddEvent(int64_t session_id, std::optional<int64_t> trial_id, int64_t utime, model::StopReason reason,
                const std::string& detail);
  /// The session's events in time order (utime, then insertion order).
  std::vector<Event> ListEvents(int64_t session_id);

  // Analyses: one row per run of the analysis with its parameters, results keyed by trial or by
  // (participant, task, condition).
  int64_t CreateAnalysis(const std::string& params_json, const std::string& software_version);
  void AddAnalysisResults(const std::vector<AnalysisResult>& results);  // one transaction
  std::vector<AnalysisResult> ReadAnalysisResults(int64_t analysis_id);
  /// Every analysis, by id.
  std::vector<AnalysisInfo> ListAnalyses();

  /// PRAGMA integrity_check: "ok" for a sound file, SQLite's problems otherwise.
  std::string IntegrityCheck();

  /// Reads the file through memory mapping, up to `bytes` (PRAGMA mmap_size): for reading the
  /// sample tables of a whole study once, sequentially (the analysis).
  void UseMemoryMappedReads(int64_t bytes);

 private:
  void AddEventRow(int64_t session_id, std::optional<int64_t> trial_id, int64_t utime, std::string_view kind,
                   const std::string& detail);
  friend class DatabaseAccess;
  /// The statement for `sql`, prepared once and reset before it is handed out.
  Statement& Prepared(const char* sql);
  void RequireWritable(const char* what) const;

  OpenOptions options_;
  int schema_version_{0};
  std::unique_ptr<Connection> connection_;  // holds the writer lock when read-write
  // Declared after connection_: finalised before it closes.
  std::map<const char*, std::unique_ptr<Statement>> statements_;
  std::unique_ptr<SampleInserter> inserter_;  // sample_io's InsertSamples, prepared on first use
};

}  // namespace slb::store
