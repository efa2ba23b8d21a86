#include "store/schema.h"

#include <sqlite3.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>

#include "common/error.h"

namespace slb::store {
namespace {

// Schema version 1. Keep in sync with SCHEMA.md (a test checks every column is documented).
constexpr const char* kSchemaV1 = R"sql(
CREATE TABLE meta(
  key   TEXT PRIMARY KEY,
  value TEXT NOT NULL
);

CREATE TABLE participants(
  id          TEXT PRIMARY KEY CHECK (length(id) > 0),
  height_m    REAL NOT NULL CHECK (height_m BETWEEN 0.5 AND 2.5),
  mass_kg     REAL NOT NULL CHECK (mass_kg BETWEEN 20 AND 300),
  age_y       REAL CHECK (age_y IS NULL OR age_y BETWEEN 0 AND 150),
  sex         TEXT CHECK (sex IS NULL OR sex IN ('F', 'M', 'X')),
  created_utc TEXT NOT NULL
);

CREATE TABLE sessions(
  id               INTEGER PRIMARY KEY,
  participant_id   TEXT NOT NULL REFERENCES participants(id),
  protocol_name    TEXT NOT NULL CHECK (length(protocol_name) > 0),
  protocol_toml    TEXT NOT NULL,
  software_version TEXT NOT NULL,
  lab_backend      TEXT NOT NULL CHECK (length(lab_backend) > 0),
  seed             INTEGER,
  started_utc      TEXT NOT NULL,
  ended_utc        TEXT
);
CREATE INDEX sessions_by_participant ON sessions(participant_id);

CREATE TABLE trials(
  id            INTEGER PRIMARY KEY,
  session_id    INTEGER NOT NULL REFERENCES sessions(id),
  idx           INTEGER NOT NULL CHECK (idx >= 0),
  task          TEXT NOT NULL CHECK (length(task) > 0),
  condition     TEXT NOT NULL CHECK (length(condition) > 0),
  repetition    INTEGER NOT NULL CHECK (repetition >= 1),
  attempt       INTEGER NOT NULL CHECK (attempt >= 1),
  status        TEXT NOT NULL
                CHECK (status IN ('running', 'completed', 'incomplete', 'skipped', 'aborted')),
  stop_reason   TEXT CHECK (stop_reason IS NULL OR stop_reason IN
                  ('timeout', 'button_release', 'foot_lift', 'operator_abort', 'fault')),
  duration_s    REAL CHECK (duration_s IS NULL OR duration_s >= 0),
  started_utc   TEXT NOT NULL,
  ended_utc     TEXT,
  start_utime   INTEGER,
  UNIQUE (session_id, idx, attempt)
);
CREATE INDEX trials_by_session ON trials(session_id, idx);
CREATE UNIQUE INDEX trials_one_running_per_session ON trials(session_id) WHERE status = 'running';

CREATE TABLE markers(
  id         INTEGER PRIMARY KEY,
  name       TEXT NOT NULL UNIQUE CHECK (length(name) > 0)
);

CREATE TABLE mocap_samples(
  trial_id  INTEGER NOT NULL REFERENCES trials(id),
  utime     INTEGER NOT NULL,
  frame     INTEGER NOT NULL,
  marker_id INTEGER NOT NULL REFERENCES markers(id),
  x REAL, y REAL, z REAL,
  occluded  INTEGER NOT NULL CHECK (occluded IN (0, 1)),
  CHECK ((occluded = 1 AND x IS NULL AND y IS NULL AND z IS NULL) OR
         (occluded = 0 AND x IS NOT NULL AND y IS NOT NULL AND z IS NOT NULL))
);
CREATE INDEX mocap_samples_by_trial ON mocap_samples(trial_id, utime);

CREATE TABLE force_plate_samples(
  trial_id INTEGER NOT NULL REFERENCES trials(id),
  utime    INTEGER NOT NULL,
  plate    INTEGER NOT NULL CHECK (plate >= 0),
  fx REAL NOT NULL, fy REAL NOT NULL, fz REAL NOT NULL,
  mx REAL NOT NULL, my REAL NOT NULL, mz REAL NOT NULL,
  origin_x REAL NOT NULL, origin_y REAL NOT NULL, origin_z REAL NOT NULL
);
CREATE INDEX force_plate_samples_by_trial ON force_plate_samples(trial_id, utime);

CREATE TABLE treadmill_samples(
  trial_id      INTEGER NOT NULL REFERENCES trials(id),
  utime         INTEGER NOT NULL,
  commanded_mps REAL NOT NULL,
  measured_mps  REAL NOT NULL
);
CREATE INDEX treadmill_samples_by_trial ON treadmill_samples(trial_id, utime);

CREATE TABLE button_samples(
  trial_id INTEGER NOT NULL REFERENCES trials(id),
  utime    INTEGER NOT NULL,
  pressed  INTEGER NOT NULL CHECK (pressed IN (0, 1))
);
CREATE INDEX button_samples_by_trial ON button_samples(trial_id, utime);

CREATE TABLE arm_status_samples(
  trial_id INTEGER NOT NULL REFERENCES trials(id),
  utime    INTEGER NOT NULL,
  arm      INTEGER NOT NULL CHECK (arm >= 0),
  q1 REAL NOT NULL, q2 REAL NOT NULL, q3 REAL NOT NULL, q4 REAL NOT NULL,
  q5 REAL NOT NULL, q6 REAL NOT NULL, q7 REAL NOT NULL,
  qd1 REAL NOT NULL, qd2 REAL NOT NULL, qd3 REAL NOT NULL, qd4 REAL NOT NULL,
  qd5 REAL NOT NULL, qd6 REAL NOT NULL, qd7 REAL NOT NULL,
  tau1 REAL NOT NULL, tau2 REAL NOT NULL, tau3 REAL NOT NULL, tau4 REAL NOT NULL,
  tau5 REAL NOT NULL, tau6 REAL NOT NULL, tau7 REAL NOT NULL
);
CREATE INDEX arm_status_samples_by_trial ON arm_status_samples(trial_id, utime);

CREATE TABLE arm_command_samples(
  trial_id INTEGER NOT NULL REFERENCES trials(id),
  utime    INTEGER NOT NULL,
  arm      INTEGER NOT NULL CHECK (arm >= 0),
  q1 REAL NOT NULL, q2 REAL NOT NULL, q3 REAL NOT NULL, q4 REAL NOT NULL,
  qd1 REAL NOT NULL, qd2 REAL NOT NULL, qd3 REAL NOT NULL, qd4 REAL NOT NULL,
  qdd1 REAL NOT NULL, qdd2 REAL NOT NULL, qdd3 REAL NOT NULL, qdd4 REAL NOT NULL,
  flags INTEGER NOT NULL CHECK (flags >= 0)
);
CREATE INDEX arm_command_samples_by_trial ON arm_command_samples(trial_id, utime);

CREATE TABLE controller_samples(
  trial_id     INTEGER NOT NULL REFERENCES trials(id),
  utime        INTEGER NOT NULL,
  mode         INTEGER NOT NULL,
  flags        INTEGER NOT NULL CHECK (flags >= 0),
  k_f          REAL NOT NULL,
  com_x REAL NOT NULL, com_y REAL NOT NULL,
  sup_x REAL NOT NULL, sup_y REAL NOT NULL,
  hcom_x REAL NOT NULL, hcom_y REAL NOT NULL,
  solve_us     REAL NOT NULL,
  iterations   INTEGER NOT NULL,
  kkt_residual REAL NOT NULL,
  overruns     INTEGER NOT NULL
);
CREATE INDEX controller_samples_by_trial ON controller_samples(trial_id, utime);

CREATE TABLE events(
  id         INTEGER PRIMARY KEY,
  session_id INTEGER NOT NULL REFERENCES sessions(id),
  trial_id   INTEGER REFERENCES trials(id),
  utime      INTEGER NOT NULL,
  kind       TEXT NOT NULL CHECK (length(kind) > 0),
  detail     TEXT NOT NULL DEFAULT ''
);
CREATE INDEX events_by_session ON events(session_id, utime);
CREATE INDEX events_by_trial ON events(trial_id, utime);

CREATE TABLE analyses(
  id               INTEGER PRIMARY KEY,
  created_utc      TEXT NOT NULL,
  params_json      TEXT NOT NULL CHECK (json_valid(params_json)),
  software_version TEXT NOT NULL
);

CREATE TABLE analysis_results(
  analysis_id    INTEGER NOT NULL REFERENCES analyses(id),
  trial_id       INTEGER REFERENCES trials(id),
  participant_id TEXT REFERENCES participants(id),
  task           TEXT,
  condition      TEXT,
  metric         TEXT NOT NULL CHECK (length(metric) > 0),
  value          REAL,
  CHECK (trial_id IS NOT NULL OR participant_id IS NOT NULL)
);
CREATE UNIQUE INDEX analysis_results_key ON analysis_results(
  analysis_id, ifnull(trial_id, -1), ifnull(participant_id, ''), ifnull(task, ''),
  ifnull(condition, ''), metric);

CREATE VIEW trial_overview AS
  SELECT t.id AS trial_id, s.participant_id, t.session_id, s.protocol_name, s.lab_backend,
         t.idx, t.task, t.condition, t.repetition, t.attempt, t.status, t.stop_reason,
         t.duration_s, t.started_utc, t.ended_utc
  FROM trials t JOIN sessions s ON s.id = t.session_id;

CREATE VIEW mocap_named AS
  SELECT m.trial_id, m.utime, m.frame, k.name AS marker, m.x, m.y, m.z, m.occluded
  FROM mocap_samples m JOIN markers k ON k.id = m.marker_id;
)sql";

// What the first bytes of the file say, before SQLite touches it.
bool HasSqliteMagic(const std::string& path, bool* empty) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  *empty = !ec && size == 0;
  if (ec || size == 0) return true;  // a missing or empty file is a new database for SQLite
  std::ifstream in(path, std::ios::binary);
  char header[16] = {};
  in.read(header, sizeof header);
  return in.gcount() == 16 && std::string_view(header, 16) == std::string_view("SQLite format 3\0", 16);
}

int64_t QueryInt(Connection* db, const char* sql, std::string_view what) {
  Statement s(db, sql);
  if (!s.Step()) db->Fail(what, SQLITE_ERROR);
  return s.ColumnInt64(0);
}

struct Identity {
  int64_t application_id;
  int64_t user_version;
  int64_t objects;  // rows in sqlite_schema
};

Identity ReadIdentity(Connection* db) {
  Identity id{};
  id.application_id = QueryInt(db, "PRAGMA application_id", "read the application id");
  id.user_version = QueryInt(db, "PRAGMA user_version", "read the schema version");
  id.objects = QueryInt(db, "SELECT count(*) FROM sqlite_schema", "read the table list");
  return id;
}

bool IsNew(const Identity& id) {
  return id.application_id == 0 && id.user_version == 0 && id.objects == 0;
}

// Throws unless `id` is a supported slbalance database (or, when `allow_new`, an empty one).
void Classify(const std::string& path, const Identity& id, bool allow_new) {
  if (IsNew(id)) {
    if (allow_new) return;
    throw Error(path + ": the database is empty (no slbalance schema); open it read-write to create one");
  }
  if (id.application_id != kApplicationId) {
    char hex[16];
    std::snprintf(hex, sizeof hex, "0x%08llX", static_cast<unsigned long long>(
                                                    static_cast<uint32_t>(id.application_id)));
    throw Error(path + ": not an slbalance database (SQLite application_id " + hex +
                ", expected 0x534C4241 \"SLBA\"; " + std::to_string(id.objects) +
                " schema objects); refusing to touch another application's file");
  }
  if (id.user_version > kSchemaVersion) {
    throw Error(path + ": schema version " + std::to_string(id.user_version) +
                " is newer than this software supports (" + std::to_string(kSchemaVersion) +
                "); use a newer slbalance to open it");
  }
  if (id.user_version < 1) {
    throw Error(path + ": slbalance database with invalid schema version " +
                std::to_string(id.user_version) + " (expected 1.." + std::to_string(kSchemaVersion) + ")");
  }
}

void SetPragmas(Connection* db, const OpenOptions& options) {
  sqlite3_busy_timeout(db->handle(), options.busy_timeout_ms);
  db->Exec("PRAGMA foreign_keys = ON", "enable foreign keys");
}

}  // namespace

const char* SchemaSql() { return kSchemaV1; }

std::string UtcNow() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buffer;
}

std::unique_ptr<Connection> OpenDatabase(const std::string& path, const OpenOptions& options) {
  if (path.empty()) throw Error("database path is empty");
  const bool memory = path == ":memory:";
  if (!memory && !options.secondary) {
    std::error_code ec;
    const bool exists = std::filesystem::exists(path, ec);
    if (options.read_only && !exists) throw Error(path + ": no such database file");
    if (exists && std::filesystem::is_directory(path, ec)) {
      throw Error(path + ": is a directory, expected an SQLite database file");
    }
    bool empty = false;
    if (exists && !HasSqliteMagic(path, &empty)) {
      throw Error(path + ": file is not a database (it does not start with the SQLite header "
                  "\"SQLite format 3\"); refusing to open or overwrite it");
    }
  }
  FileLock lock;
  if (!memory && !options.secondary && !options.read_only) {
    lock = FileLock::Acquire(path, LockPathFor(path));
  }

  const int flags = options.read_only ? SQLITE_OPEN_READONLY
                                      : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  auto db = std::make_unique<Connection>(path, flags);
  db->AdoptLock(std::move(lock));
  SetPragmas(db.get(), options);

  // Only reads until the file is known to be ours (or new): a foreign, newer or locked file is
  // left exactly as it was.
  const Identity identity = ReadIdentity(db.get());
  Classify(path, identity, !options.read_only);
  if (options.read_only) {
    sqlite3_busy_timeout(db->handle(), options.operation_busy_timeout_ms);
    return db;
  }

  if (IsNew(identity)) {
    if (!memory) {
      Statement mode(db.get(), "PRAGMA journal_mode = WAL");
      if (!mode.Step() || mode.ColumnText(0) != "wal") {
        throw Error(path + ": cannot switch the new database to WAL journal mode");
      }
    }
    db->Exec("PRAGMA synchronous = NORMAL", "set synchronous=NORMAL");
    Transaction tx(db.get());
    // Another process may have created the schema between our read and our write lock.
    const Identity again = ReadIdentity(db.get());
    if (IsNew(again)) {
      db->Exec(kSchemaV1, "create the schema");
      Statement meta(db.get(), "INSERT INTO meta(key, value) VALUES (?, ?)");
      const std::pair<const char*, std::string> rows[] = {
          {"application", "slbalance"},
          {"schema_version", std::to_string(kSchemaVersion)},
          {"created_utc", UtcNow()},
          {"sqlite_version", sqlite3_libversion()},
          {"units", "SI (m, s, kg, N, N m, rad); utime and *_utime are int64 microseconds"},
          {"frame", "world frame fixed to the treadmill, z up, x along the belt"},
      };
      for (const auto& [key, value] : rows) {
        meta.Bind(1, key);
        meta.Bind(2, value);
        meta.Run();
      }
      db->Exec("PRAGMA application_id = " + std::to_string(kApplicationId), "set the application id");
      db->Exec("PRAGMA user_version = " + std::to_string(kSchemaVersion), "set the schema version");
    } else {
      Classify(path, again, false);
    }
    tx.Commit();
  } else {
    // Ours and supported. Make sure we can write (another writer holding the lock longer than the
    // busy timeout is reported here, before anything is changed).
    try {
      Transaction probe(db.get());
      probe.Commit();
    } catch (const Error& e) {
      throw Error(std::string(e.what()) +
                  " (BEGIN IMMEDIATE probe: another connection holds the write lock)");
    }
    Statement mode(db.get(), "PRAGMA journal_mode = WAL");
    if (!memory && (!mode.Step() || mode.ColumnText(0) != "wal")) {
      throw Error(path + ": cannot switch the database to WAL journal mode");
    }
    db->Exec("PRAGMA synchronous = NORMAL", "set synchronous=NORMAL");
  }
  sqlite3_busy_timeout(db->handle(), options.operation_busy_timeout_ms);
  return db;
}

}  // namespace slb::store
