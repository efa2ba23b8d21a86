#include "store/database.h"

#include <sqlite3.h>

#include <cmath>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

#include "common/error.h"
#include "store/database_access.h"
#include "store/digests.h"
#include "store/sample_io.h"

namespace slb::store {

namespace {

// Every row of the bound statement `s`, each made by read(s); `s` is reset afterwards (also when
// `read` throws): the bind-step-column loop of every List* and Read*, once.
template <class Read>
auto AllRows(Statement& s, Read&& read) {
  ScopedReset reset(&s);
  std::vector<std::decay_t<decltype(read(s))>> out;
  while (s.Step()) out.push_back(read(s));
  return out;
}

constexpr const char* kSelectParticipant =
    "SELECT id, height_m, mass_kg, age_y, sex, created_utc FROM participants WHERE id = ?";
constexpr const char* kListParticipants =
    "SELECT id, height_m, mass_kg, age_y, sex, created_utc FROM participants ORDER BY id";

Participant ReadParticipant(const Statement& s) {
  Participant p;
  p.id = s.ColumnText(0);
  p.height_m = s.ColumnDouble(1);
  p.mass_kg = s.ColumnDouble(2);
  p.age_y = s.ColumnOptionalDouble(3);
  p.sex = s.ColumnOptionalText(4);
  p.created_utc = s.ColumnText(5);
  return p;
}

constexpr const char* kSelectSession =
    "SELECT id, participant_id, protocol_name, protocol_toml, software_version, lab_backend, seed, "
    "started_utc, ended_utc FROM sessions WHERE id = ?";
constexpr const char* kListSessions =
    "SELECT id, participant_id, protocol_name, protocol_toml, software_version, lab_backend, seed, "
    "started_utc, ended_utc FROM sessions WHERE participant_id = ? ORDER BY id";

Session ReadSession(const Statement& s) {
  Session session;
  session.id = s.ColumnInt64(0);
  session.info.participant_id = s.ColumnText(1);
  session.info.protocol_name = s.ColumnText(2);
  session.info.protocol_toml = s.ColumnText(3);
  session.info.software_version = s.ColumnText(4);
  session.info.lab_backend = s.ColumnText(5);
  session.info.seed = s.ColumnOptionalInt64(6);
  session.started_utc = s.ColumnText(7);
  session.ended_utc = s.ColumnOptionalText(8);
  return session;
}

constexpr const char* kSelectTrial =
    "SELECT id, session_id, idx, task, condition, repetition, attempt, status, stop_reason, "
    "duration_s, started_utc, ended_utc, start_utime FROM trials WHERE id = ?";
constexpr const char* kListTrials =
    "SELECT id, session_id, idx, task, condition, repetition, attempt, status, stop_reason, "
    "duration_s, started_utc, ended_utc, start_utime FROM trials WHERE session_id = ? "
    "ORDER BY idx, attempt";

Trial ReadTrialRow(const Statement& s, const std::string& path) {
  Trial t;
  t.id = s.ColumnInt64(0);
  t.spec.session_id = s.ColumnInt64(1);
  t.spec.idx = s.ColumnInt(2);
  const std::string where = path + ": trials.id " + std::to_string(t.id);
  t.spec.task = ReadTask(s.ColumnText(3), where + " task");
  t.spec.condition = ReadCondition(s.ColumnText(4), where + " condition");
  t.spec.repetition = s.ColumnInt(5);
  t.spec.attempt = s.ColumnInt(6);
  t.status = ReadTrialStatus(s.ColumnText(7), where + " status");
  if (const auto reason = s.ColumnOptionalText(8)) {
    t.stop_reason = ReadStopReason(*reason, where + " stop_reason");
  }
  t.duration_s = s.ColumnOptionalDouble(9);
  t.started_utc = s.ColumnText(10);
  t.ended_utc = s.ColumnOptionalText(11);
  t.spec.start_utime = s.ColumnOptionalInt64(12);
  return t;
}

void ValidateTrialSpec(const std::string& path, const TrialSpec& spec) {
  const std::string where = path + ": trial " + std::to_string(spec.idx) + ": ";
  if (spec.idx < 0) throw Error(where + "idx must be >= 0");
  if (spec.repetition < 1) throw Error(where + "repetition must be >= 1");
  if (spec.attempt < 1) throw Error(where + "attempt must be >= 1");
}

}  // namespace

Database::Database(const std::string& path, const OpenOptions& options) : options_(options) {
  SLB_DEMAND(!options.secondary, "Database is the primary connection; use OpenDatabase");
  connection_ = OpenDatabase(path, options);
  Statement version(connection_.get(), "PRAGMA user_version");
  schema_version_ = version.Step() ? version.ColumnInt(0) : 0;
}

Database::~Database() = default;

void Database::ReleaseWriterLock() { connection_->ReleaseLock(); }

void Database::RetakeWriterLock() { connection_->RetakeLock(); }

SampleInserter& DatabaseAccess::Inserter(Database* db) {
  if (!db->inserter_) db->inserter_ = std::make_unique<SampleInserter>(db->connection_.get());
  return *db->inserter_;
}

Statement& Database::Prepared(const char* sql) {
  auto& slot = statements_[sql];
  if (!slot) slot = std::make_unique<Statement>(connection_.get(), sql);
  slot->Reset();
  return *slot;
}

void Database::RequireWritable(const char* what) const {
  if (options_.read_only) {
    throw Error(connection_->path() + ": " + what + ": the database was opened read-only");
  }
}

void Database::AddParticipant(const Participant& participant) {
  RequireWritable("add participant");
  ValidateParticipant(participant);
  Statement& s = Prepared(
      "INSERT INTO participants(id, height_m, mass_kg, age_y, sex, created_utc) "
      "VALUES (?, ?, ?, ?, ?, ?)");
  s.Bind(1, participant.id);
  s.Bind(2, participant.height_m);
  s.Bind(3, participant.mass_kg);
  s.Bind(4, participant.age_y);
  s.Bind(5, participant.sex);
  s.Bind(6, participant.created_utc.empty() ? UtcNow() : participant.created_utc);
  const int rc = s.RunAllowingConstraint();
  if (rc == SQLITE_CONSTRAINT_PRIMARYKEY || rc == SQLITE_CONSTRAINT_UNIQUE) {
    throw Error(path() + ": participant '" + participant.id + "' already exists");
  }
  if (rc != SQLITE_OK) {
    throw Error(path() + ": participant '" + participant.id + "' rejected by the schema (" +
                sqlite3_errstr(rc) + ")");
  }
}

std::optional<Participant> Database::GetParticipant(const std::string& id) {
  Statement& s = Prepared(kSelectParticipant);
  ScopedReset reset(&s);
  s.Bind(1, id);
  if (!s.Step()) return std::nullopt;
  return ReadParticipant(s);
}

std::vector<Participant> Database::ListParticipants() {
  return AllRows(Prepared(kListParticipants), ReadParticipant);
}

int64_t Database::CreateSession(const SessionInfo& info) {
  RequireWritable("create session");
  if (info.protocol_name.empty()) throw Error(path() + ": session: protocol_name is empty");
  if (info.lab_backend.empty()) throw Error(path() + ": session: lab_backend is empty");
  if (!GetParticipant(info.participant_id)) {
    throw Error(path() + ": session: no participant '" + info.participant_id +
                "' (add it with `slb participant add`)");
  }
  Statement& s = Prepared(
      "INSERT INTO sessions(participant_id, protocol_name, protocol_toml, software_version, "
      "lab_backend, seed, started_utc) VALUES (?, ?, ?, ?, ?, ?, ?)");
  s.Bind(1, info.participant_id);
  s.Bind(2, info.protocol_name);
  s.Bind(3, info.protocol_toml);
  s.Bind(4, info.software_version);
  s.Bind(5, info.lab_backend);
  s.Bind(6, info.seed);
  s.Bind(7, UtcNow());
  s.Run();
  return connection_->LastInsertRowId();
}

Session Database::GetSession(int64_t session_id) {
  Statement& s = Prepared(kSelectSession);
  ScopedReset reset(&s);
  s.Bind(1, session_id);
  if (!s.Step()) throw Error(path() + ": no session with id " + std::to_string(session_id));
  return ReadSession(s);
}

std::vector<Session> Database::ListSessions(const std::string& participant_id) {
  Statement& s = Prepared(kListSessions);
  s.Bind(1, participant_id);
  return AllRows(s, ReadSession);
}

void Database::EndSession(int64_t session_id) {
  RequireWritable("end session");
  Statement& s = Prepared("UPDATE sessions SET ended_utc = ? WHERE id = ? AND ended_utc IS NULL");
  s.Bind(1, UtcNow());
  s.Bind(2, session_id);
  s.Run();
  if (connection_->Changes() != 1) {
    throw Error(path() + ": end session " + std::to_string(session_id) +
                ": no such open session");
  }
}

int64_t Database::StartTrial(const TrialSpec& spec) {
  RequireWritable("start trial");
  ValidateTrialSpec(path(), spec);
  GetSession(spec.session_id);  // throws for an unknown session
  Statement& s = Prepared(
      "INSERT INTO trials(session_id, idx, task, condition, repetition, attempt, status, "
      "started_utc, start_utime) VALUES (?, ?, ?, ?, ?, ?, 'running', ?, ?)");
  s.Bind(1, spec.session_id);
  s.Bind(2, spec.idx);
  s.Bind(3, model::TaskName(spec.task));
  s.Bind(4, model::ConditionName(spec.condition));
  s.Bind(5, spec.repetition);
  s.Bind(6, spec.attempt);
  s.Bind(7, UtcNow());
  s.Bind(8, spec.start_utime);
  const int rc = s.RunAllowingConstraint();
  if (rc != SQLITE_OK) {
    throw Error(path() + ": start trial idx " + std::to_string(spec.idx) + " attempt " +
                std::to_string(spec.attempt) + " of session " + std::to_string(spec.session_id) +
                ": refused (another trial of the session is running, or this attempt exists)");
  }
  return connection_->LastInsertRowId();
}

void Database::FinishTrial(int64_t trial_id, model::TrialStatus status,
                           std::optional<model::StopReason> stop_reason, std::optional<double> duration_s,
                           const std::vector<StreamCompleteness>* completeness) {
  RequireWritable("finish trial");
  const std::string where = path() + ": finish trial " + std::to_string(trial_id) + ": ";
  if (status == model::TrialStatus::kRunning) throw Error(where + "the new status must not be 'running'");
  if (status == model::TrialStatus::kSuperseded) {
    throw Error(where + "a running trial is not superseded (SupersedeTrial replaces a finished one)");
  }
  if (duration_s && (!std::isfinite(*duration_s) || *duration_s < 0)) {
    throw Error(where + "duration_s must be finite and >= 0");
  }
  Statement& s = Prepared(
      "UPDATE trials SET status = ?, stop_reason = ?, duration_s = ?, ended_utc = ? "
      "WHERE id = ? AND status = 'running'");
  s.Bind(1, model::TrialStatusName(status));
  if (stop_reason) {
    s.Bind(2, model::StopReasonName(*stop_reason));
  } else {
    s.BindNull(2);
  }
  s.Bind(3, duration_s);
  s.Bind(4, UtcNow());
  s.Bind(5, trial_id);
  // One transaction for the status and the digests (or the caller's, an importer's SampleWriter).
  std::optional<Transaction> tx;
  if (sqlite3_get_autocommit(connection_->handle()) != 0) tx.emplace(connection_.get());
  s.Run();
  if (connection_->Changes() != 1) throw Error(where + "no such running trial");
  WriteTrialDigests(connection_.get(), trial_id);
  if (completeness != nullptr) WriteCompleteness(connection_.get(), trial_id, *completeness);
  if (tx) tx->Commit();
}

int64_t Database::AddSkippedTrial(const TrialSpec& spec) {
  RequireWritable("add skipped trial");
  ValidateTrialSpec(path(), spec);
  GetSession(spec.session_id);
  Statement& s = Prepared(
      "INSERT INTO trials(session_id, idx, task, condition, repetition, attempt, status, "
      "started_utc, ended_utc, start_utime) VALUES (?, ?, ?, ?, ?, ?, 'skipped', ?, ?, ?)");
  const std::string now = UtcNow();
  s.Bind(1, spec.session_id);
  s.Bind(2, spec.idx);
  s.Bind(3, model::TaskName(spec.task));
  s.Bind(4, model::ConditionName(spec.condition));
  s.Bind(5, spec.repetition);
  s.Bind(6, spec.attempt);
  s.Bind(7, now);
  s.Bind(8, now);
  s.Bind(9, spec.start_utime);
  std::optional<Transaction> tx;
  if (sqlite3_get_autocommit(connection_->handle()) != 0) tx.emplace(connection_.get());
  if (s.RunAllowingConstraint() != SQLITE_OK) {
    throw Error(path() + ": skip trial idx " + std::to_string(spec.idx) + " attempt " +
                std::to_string(spec.attempt) + ": this attempt exists already");
  }
  const int64_t id = connection_->LastInsertRowId();
  WriteTrialDigests(connection_.get(), id);  // no rows: a row added later shows
  if (tx) tx->Commit();
  return id;
}

void Database::SupersedeTrial(int64_t trial_id, int next_attempt, int64_t utime) {
  RequireWritable("supersede trial");
  const Trial old = GetTrial(trial_id);
  const std::string where = path() + ": supersede trial " + std::to_string(trial_id) + ": ";
  if (old.status != model::TrialStatus::kCompleted && old.status != model::TrialStatus::kSkipped) {
    throw Error(where + "it is " + std::string(model::TrialStatusName(old.status)) + "; only a completed or skipped attempt is superseded");
  }
  if (next_attempt <= old.spec.attempt) {
    throw Error(where + "the new attempt " + std::to_string(next_attempt) + " must come after attempt " +
                std::to_string(old.spec.attempt));
  }
  Transaction tx(connection_.get());
  Statement& s = Prepared(
      "UPDATE trials SET status = 'superseded' WHERE id = ? AND status IN ('completed', 'skipped')");
  s.Bind(1, trial_id);
  s.Run();
  if (connection_->Changes() != 1) throw Error(where + "the trial changed meanwhile");
  AddEvent(old.spec.session_id, trial_id, utime, model::EventKind::kSuperseded,
           "attempt " + std::to_string(old.spec.attempt) + " (" + std::string(model::TrialStatusName(old.status)) + ") of trial index " +
               std::to_string(old.spec.idx) + " superseded by a redo (attempt " + std::to_string(next_attempt) +
               "); status set to superseded");
  AddEvent(old.spec.session_id, std::nullopt, utime, model::EventKind::kRedo,
           "trial index " + std::to_string(old.spec.idx) + " again as attempt " + std::to_string(next_attempt));
  tx.Commit();
}

Trial Database::GetTrial(int64_t trial_id) {
  Statement& s = Prepared(kSelectTrial);
  ScopedReset reset(&s);
  s.Bind(1, trial_id);
  if (!s.Step()) throw Error(path() + ": no trial with id " + std::to_string(trial_id));
  return ReadTrialRow(s, path());
}

std::vector<Trial> Database::ListTrials(int64_t session_id) {
  Statement& s = Prepared(kListTrials);
  s.Bind(1, session_id);
  return AllRows(s, [this](const Statement& row) { return ReadTrialRow(row, path()); });
}

void Database::InOneTransaction(const std::function<void()>& body) {
  RequireWritable("write in one transaction");
  Transaction tx(connection_.get());
  body();
  tx.Commit();
}

int Database::RecoverInterruptedTrials() {
  RequireWritable("recover interrupted trials");
  Transaction tx(connection_.get());
  const std::string now = UtcNow();
  std::vector<int64_t> running;
  {
    Statement list(connection_.get(), "SELECT id FROM trials WHERE status = 'running'");
    while (list.Step()) running.push_back(list.ColumnInt64(0));
  }
  connection_->Exec(
      "INSERT INTO events(session_id, trial_id, utime, kind, detail) "
      "SELECT session_id, id, coalesce(start_utime, 0), 'recovered_incomplete', "
      "'trial was running when its process ended; marked incomplete on reopen' "
      "FROM trials WHERE status = 'running'",
      "log recovered trials");
  Statement& s = Prepared("UPDATE trials SET status = 'incomplete', ended_utc = ? WHERE status = 'running'");
  s.Bind(1, now);
  s.Run();
  const int changed = static_cast<int>(connection_->Changes());
  for (const int64_t id : running) WriteTrialDigests(connection_.get(), id);  // what survived, kept as it is
  tx.Commit();
  return changed;
}

int64_t Database::MarkerId(const std::string& name) {
  if (name.empty()) throw Error(path() + ": marker name is empty");
  {
    Statement& find = Prepared("SELECT id FROM markers WHERE name = ?");
    ScopedReset reset(&find);
    find.Bind(1, name);
    if (find.Step()) return find.ColumnInt64(0);
  }
  RequireWritable("add marker");
  Statement& add = Prepared("INSERT INTO markers(name) VALUES (?)");
  add.Bind(1, name);
  add.Run();
  return connection_->LastInsertRowId();
}

std::vector<Marker> Database::ListMarkers() {
  return AllRows(Prepared("SELECT id, name FROM markers ORDER BY id"), [](const Statement& s) {
    return Marker{s.ColumnInt64(0), s.ColumnText(1)};
  });
}

void Database::AddMarkers(const std::vector<Marker>& markers) {
  RequireWritable("add markers");
  Transaction tx(connection_.get());
  Statement& s = Prepared("INSERT INTO markers(id, name) VALUES (?, ?)");
  for (const Marker& m : markers) {
    s.Bind(1, m.id);
    s.Bind(2, m.name);
    if (s.RunAllowingConstraint() != SQLITE_OK) {
      throw Error(path() + ": marker " + std::to_string(m.id) + " '" + m.name +
                  "': the id or the name is taken by another marker");
    }
  }
  tx.Commit();
}

void Database::AddEvent(int64_t session_id, std::optional<int64_t> trial_id, int64_t utime, model::EventKind kind,
                        const std::string& detail) {
  AddEventRow(session_id, trial_id, utime, model::EventKindName(kind), detail);
}

void Database::AddEvent(int64_t session_id, std::optional<int64_t> trial_id, int64_t utime, model::StopReason reason,
                        const std::string& detail) {
  AddEventRow(session_id, trial_id, utime, model::StopReasonName(reason), detail);
}

void Database::AddEventRow(int64_t session_id, std::optional<int64_t> trial_id, int64_t utime, std::string_view kind,
                           const std::string& detail) {
  RequireWritable("add event");
  Statement& s =
      Prepared("INSERT INTO events(session_id, trial_id, utime, kind, detail) VALUES (?, ?, ?, ?, ?)");
  s.Bind(1, session_id);
  s.Bind(2, trial_id);
  s.Bind(3, utime);
  s.Bind(4, kind);
  s.Bind(5, detail);
  if (s.RunAllowingConstraint() != SQLITE_OK) {
    throw Error(path() + ": event '" + std::string(kind) + "': unknown session or trial");
  }
}

std::vector<Event> Database::ListEvents(int64_t session_id) {
  Statement& s = Prepared(
      "SELECT id, session_id, trial_id, utime, kind, detail FROM events WHERE session_id = ? "
      "ORDER BY utime, id");
  s.Bind(1, session_id);
  return AllRows(s, [](const Statement& row) {
    Event e;
    e.id = row.ColumnInt64(0);
    e.session_id = row.ColumnInt64(1);
    e.trial_id = row.ColumnOptionalInt64(2);
    e.utime = row.ColumnInt64(3);
    e.kind = row.ColumnText(4);
    e.detail = row.ColumnText(5);
    return e;
  });
}

int64_t Database::CreateAnalysis(const std::string& params_json, const std::string& software_version) {
  RequireWritable("create analysis");
  Statement& s = Prepared(
      "INSERT INTO analyses(created_utc, params_json, software_version) VALUES (?, ?, ?)");
  s.Bind(1, UtcNow());
  s.Bind(2, params_json);
  s.Bind(3, software_version);
  if (s.RunAllowingConstraint() != SQLITE_OK) {
    throw Error(path() + ": analysis parameters are not valid JSON: " + params_json.substr(0, 80));
  }
  return connection_->LastInsertRowId();
}

void Database::AddAnalysisResults(const std::vector<AnalysisResult>& results) {
  RequireWritable("add analysis results");
  Transaction tx(connection_.get());
  Statement& s = Prepared(
      "INSERT INTO analysis_results(analysis_id, trial_id, participant_id, task, condition, "
      "metric, value) VALUES (?, ?, ?, ?, ?, ?, ?)");
  for (const auto& r : results) {
    s.Bind(1, r.analysis_id);
    s.Bind(2, r.trial_id);
    s.Bind(3, r.participant_id);
    if (r.task) {
      s.Bind(4, model::TaskName(*r.task));
    } else {
      s.BindNull(4);
    }
    if (r.condition) {
      s.Bind(5, model::ConditionName(*r.condition));
    } else {
      s.BindNull(5);
    }
    s.Bind(6, r.metric);
    if (r.value && std::isfinite(*r.value)) {
      s.Bind(7, *r.value);
    } else {
      s.BindNull(7);
    }
    if (s.RunAllowingConstraint() != SQLITE_OK) {
      throw Error(path() + ": analysis result '" + r.metric + "' of analysis " +
                  std::to_string(r.analysis_id) +
                  " refused (unknown analysis/trial/participant, no key, or a duplicate)");
    }
  }
  tx.Commit();
}

std::vector<AnalysisResult> Database::ReadAnalysisResults(int64_t analysis_id) {
  Statement& s = Prepared(
      "SELECT analysis_id, trial_id, participant_id, task, condition, metric, value "
      "FROM analysis_results WHERE analysis_id = ? ORDER BY rowid");
  s.Bind(1, analysis_id);
  return AllRows(s, [this](const Statement& row) {
    AnalysisResult r;
    r.analysis_id = row.ColumnInt64(0);
    r.trial_id = row.ColumnOptionalInt64(1);
    r.participant_id = row.ColumnOptionalText(2);
    const std::string where = path() + ": analysis_results of analysis " + std::to_string(r.analysis_id);
    if (const auto task = row.ColumnOptionalText(3)) r.task = ReadTask(*task, where + " task");
    if (const auto condition = row.ColumnOptionalText(4))
      r.condition = ReadCondition(*condition, where + " condition");
    r.metric = row.ColumnText(5);
    r.value = row.ColumnOptionalDouble(6);
    return r;
  });
}

std::vector<AnalysisInfo> Database::ListAnalyses() {
  return AllRows(Prepared("SELECT id, created_utc, params_json, software_version FROM analyses ORDER BY id"),
                 [](const Statement& s) {
                   return AnalysisInfo{s.ColumnInt64(0), s.ColumnText(1), s.ColumnText(2), s.ColumnText(3)};
                 });
}

void Database::UseMemoryMappedReads(int64_t bytes) {
  connection_->Exec("PRAGMA mmap_size = " + std::to_string(bytes), "enable memory-mapped reads");
}

std::string Database::IntegrityCheck() {
  Statement s(connection_.get(), "PRAGMA integrity_check");
  std::string result;
  while (s.Step()) {
    if (!result.empty()) result += "; ";
    result += s.ColumnText(0);
  }
  return result;
}

}  // namespace slb::store
