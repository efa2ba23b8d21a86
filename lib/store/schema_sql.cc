#include "store/schema_sql.h"

namespace slb::store {
namespace {

// Schema version 3 (SCHEMA.md; a test checks every column is documented there). Version 2 was the
// same without stream_digests; version 1 also had no 'superseded' in trials.status (migrate.cc).
constexpr const char* kBeforeTrials = R"sql(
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

)sql";

// The columns and constraints of trials, shared by the schema and the v1 -> v2 rebuild.
constexpr const char* kTrialsBody = R"sql(
  id            INTEGER PRIMARY KEY,
  session_id    INTEGER NOT NULL REFERENCES sessions(id),
  idx           INTEGER NOT NULL CHECK (idx >= 0),
  task          TEXT NOT NULL CHECK (length(task) > 0),
  condition     TEXT NOT NULL CHECK (length(condition) > 0),
  repetition    INTEGER NOT NULL CHECK (repetition >= 1),
  attempt       INTEGER NOT NULL CHECK (attempt >= 1),
  status        TEXT NOT NULL
                CHECK (status IN ('running', 'completed', 'incomplete', 'skipped', 'aborted',
                                  'superseded')),
  stop_reason   TEXT CHECK (stop_reason IS NULL OR stop_reason IN
                  ('timeout', 'button_release', 'foot_lift', 'operator_abort', 'fault')),
  duration_s    REAL CHECK (duration_s IS NULL OR duration_s >= 0),
  started_utc   TEXT NOT NULL,
  ended_utc     TEXT,
  start_utime   INTEGER,
  UNIQUE (session_id, idx, attempt)
)sql";

constexpr const char* kTrialsIndexes = R"sql(
CREATE INDEX trials_by_session ON trials(session_id, idx);
CREATE UNIQUE INDEX trials_one_running_per_session ON trials(session_id) WHERE status = 'running';

)sql";

constexpr const char* kAfterTrials = R"sql(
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

CREATE VIEW mocap_named AS
  SELECT m.trial_id, m.utime, m.frame, k.name AS marker, m.x, m.y, m.z, m.occluded
  FROM mocap_samples m JOIN markers k ON k.id = m.marker_id;
)sql";

// Since version 3 (digests.h, row_hash.h): per trial and stream, the rows committed when the trial
// ended and their XXH3-64.
constexpr const char* kStreamDigests = R"sql(
CREATE TABLE stream_digests(
  trial_id INTEGER NOT NULL REFERENCES trials(id),
  stream   TEXT NOT NULL CHECK (stream IN ('mocap_samples', 'force_plate_samples', 'treadmill_samples',
                                           'button_samples', 'arm_status_samples', 'arm_command_samples',
                                           'controller_samples', 'arm_status_joints')),
  rows     INTEGER NOT NULL CHECK (rows >= 0),
  xxh3_64  TEXT NOT NULL CHECK (length(xxh3_64) = 16),
  PRIMARY KEY (trial_id, stream)
) WITHOUT ROWID;
)sql";

// Since version 4 (completeness.h): per trial and stream, what the recorder counted at the source,
// and per stream the senders it heard.
constexpr const char* kCompleteness = R"sql(
CREATE TABLE stream_completeness(
  trial_id            INTEGER NOT NULL REFERENCES trials(id),
  stream              TEXT NOT NULL CHECK (stream IN ('mocap_samples', 'force_plate_samples', 'treadmill_samples',
                                                      'button_samples', 'arm_status_samples', 'arm_command_samples',
                                                      'controller_samples')),
  expected            INTEGER NOT NULL CHECK (expected >= 0),
  arrived             INTEGER NOT NULL CHECK (arrived >= 0),
  stored              INTEGER NOT NULL CHECK (stored >= 0),
  gaps                INTEGER NOT NULL CHECK (gaps >= 0),
  longest_gap_ms      REAL NOT NULL CHECK (longest_gap_ms >= 0),
  duplicates          INTEGER NOT NULL CHECK (duplicates >= 0),
  refused_malformed   INTEGER NOT NULL CHECK (refused_malformed >= 0),
  refused_implausible INTEGER NOT NULL CHECK (refused_implausible >= 0),
  refused_foreign     INTEGER NOT NULL CHECK (refused_foreign >= 0),
  senders             INTEGER NOT NULL CHECK (senders >= 0),
  missing             TEXT NOT NULL DEFAULT '',
  PRIMARY KEY (trial_id, stream)
) WITHOUT ROWID;
CREATE TABLE stream_senders(
  trial_id INTEGER NOT NULL REFERENCES trials(id),
  stream   TEXT NOT NULL,
  sender   TEXT NOT NULL CHECK (sender = '' OR length(sender) = 16),
  address  TEXT NOT NULL,
  messages INTEGER NOT NULL CHECK (messages >= 0),
  PRIMARY KEY (trial_id, stream, sender, address),
  FOREIGN KEY (trial_id, stream) REFERENCES stream_completeness(trial_id, stream)
) WITHOUT ROWID;
)sql";

constexpr const char* kTrialOverview = R"sql(
CREATE VIEW trial_overview AS
  SELECT t.id AS trial_id, s.participant_id, t.session_id, s.protocol_name, s.lab_backend,
         t.idx, t.task, t.condition, t.repetition, t.attempt, t.status, t.stop_reason,
         t.duration_s, t.started_utc, t.ended_utc
  FROM trials t JOIN sessions s ON s.id = t.session_id;

)sql";

}  // namespace

std::string TrialsTableSql(const std::string& name) {
  return "CREATE TABLE " + name + "(" + kTrialsBody + ");\n";
}
const char* TrialsIndexesSql() { return kTrialsIndexes; }
const char* TrialOverviewViewSql() { return kTrialOverview; }
const char* StreamDigestsTableSql() { return kStreamDigests; }
const char* CompletenessTablesSql() { return kCompleteness; }

const std::string& SchemaSql() {
  static const std::string sql = std::string(kBeforeTrials) + TrialsTableSql("trials") + kTrialsIndexes +
                                 kAfterTrials + kStreamDigests + kCompleteness + kTrialOverview;
  return sql;
}

}  // namespace slb::store
