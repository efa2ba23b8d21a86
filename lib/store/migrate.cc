#include "store/migrate.h"

#include <sqlite3.h>

#include <cstdio>
#include <filesystem>
#include <vector>

#include "common/error.h"
#include "store/digests.h"
#include "store/schema.h"
#include "store/schema_sql.h"
#include "store/sqlite.h"

namespace slb::store {
namespace {

// Copies the whole database behind `db` (main file + WAL content) to `backup_path`.
void CopyDatabase(Connection* db, const std::string& backup_path) {
  Connection copy(backup_path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  sqlite3_backup* backup = sqlite3_backup_init(copy.handle(), "main", db->handle(), "main");
  if (backup == nullptr) copy.Fail("copy " + db->path() + " before migrating it", sqlite3_errcode(copy.handle()));
  const int rc = sqlite3_backup_step(backup, -1);  // all pages at once: we hold the write lock
  sqlite3_backup_finish(backup);
  if (rc != SQLITE_DONE) copy.Fail("copy " + db->path() + " before migrating it", rc);
}

int64_t Count(Connection* db, const char* sql) {
  Statement s(db, sql);
  return s.Step() ? s.ColumnInt64(0) : 0;
}

// v1 -> v2 inside the caller's transaction; returns the trials relabelled 'superseded'.
int MigrateV1ToV2(Connection* db) {
  db->Exec("DROP VIEW trial_overview", "drop trial_overview (rebuilt below)");
  db->Exec(TrialsTableSql("trials_v2"), "create the v2 trials table");
  db->Exec("INSERT INTO trials_v2(id, session_id, idx, task, condition, repetition, attempt, status, stop_reason, "
           "duration_s, started_utc, ended_utc, start_utime) "
           "SELECT id, session_id, idx, task, condition, repetition, attempt, status, stop_reason, duration_s, "
           "started_utc, ended_utc, start_utime FROM trials",
           "copy the trials");
  db->Exec("DROP TABLE trials", "drop the v1 trials table");
  db->Exec("ALTER TABLE trials_v2 RENAME TO trials", "rename the v2 trials table");
  db->Exec(TrialsIndexesSql(), "create the trials indexes");
  db->Exec(TrialOverviewViewSql(), "create trial_overview");
  db->Exec("UPDATE trials SET status = 'superseded' WHERE status = 'aborted' AND id IN "
           "(SELECT trial_id FROM events WHERE kind = 'superseded' AND trial_id IS NOT NULL)",
           "relabel superseded attempts");
  const int relabelled = static_cast<int>(db->Changes());
  if (Count(db, "SELECT count(*) FROM pragma_foreign_key_check") != 0) {
    throw Error(db->path() + ": migration 1 -> 2: foreign key check failed after rebuilding trials");
  }
  Statement note(db, "INSERT OR REPLACE INTO meta(key, value) VALUES ('migrated_1_to_2_utc', ?)");
  note.Bind(1, UtcNow());
  note.Run();
  return relabelled;
}

// v2 -> v3 inside the caller's transaction; returns the trials digested.
int MigrateV2ToV3(Connection* db) {
  db->Exec(StreamDigestsTableSql(), "create stream_digests");
  std::vector<int64_t> trials;
  {
    Statement list(db, "SELECT id FROM trials WHERE status <> 'running' ORDER BY id");
    while (list.Step()) trials.push_back(list.ColumnInt64(0));
  }
  for (const int64_t id : trials) WriteTrialDigests(db, id);
  Statement note(db, "INSERT OR REPLACE INTO meta(key, value) VALUES ('migrated_2_to_3_utc', ?)");
  note.Bind(1, UtcNow());
  note.Run();
  return static_cast<int>(trials.size());
}

// v3 -> v4 inside the caller's transaction: the completeness tables, empty (the trials already
// stored were not counted at the source).
void MigrateV3ToV4(Connection* db) {
  db->Exec(CompletenessTablesSql(), "create stream_completeness and stream_senders");
  Statement note(db, "INSERT OR REPLACE INTO meta(key, value) VALUES ('migrated_3_to_4_utc', ?)");
  note.Bind(1, UtcNow());
  note.Run();
}

}  // namespace

std::string BackupPathFor(const std::string& path, int version) {
  const std::string base = path + ".v" + std::to_string(version) + ".bak";
  std::error_code ec;
  if (!std::filesystem::exists(base, ec)) return base;
  for (int k = 2;; ++k) {
    const std::string candidate = base + "." + std::to_string(k);
    if (!std::filesystem::exists(candidate, ec)) return candidate;
  }
}

MigrationReport MigrateToCurrent(Connection* db, int version) {
  MigrationReport report;
  report.from_version = version;
  report.to_version = kSchemaVersion;
  if (version >= kSchemaVersion) return report;
  report.backup_path = BackupPathFor(db->path(), version);
  CopyDatabase(db, report.backup_path);
  // The rebuild drops a table other tables refer to: foreign keys off (not possible inside a
  // transaction), on again afterwards whatever happens.
  db->Exec("PRAGMA foreign_keys = OFF", "disable foreign keys for the migration");
  try {
    Transaction tx(db);
    for (int v = version; v < kSchemaVersion; ++v) {
      if (v == 1) report.relabelled = MigrateV1ToV2(db);
      if (v == 2) report.digested = MigrateV2ToV3(db);
      if (v == 3) MigrateV3ToV4(db);
    }
    db->Exec("UPDATE meta SET value = '" + std::to_string(kSchemaVersion) + "' WHERE key = 'schema_version'",
             "update meta.schema_version");
    db->Exec("PRAGMA user_version = " + std::to_string(kSchemaVersion), "set the schema version");
    tx.Commit();
  } catch (const Error& e) {
    db->Exec("PRAGMA foreign_keys = ON", "enable foreign keys");
    throw Error(std::string(e.what()) + " (migration from schema version " + std::to_string(version) +
                " rolled back; the file is unchanged; a copy is at " + report.backup_path + ")");
  }
  db->Exec("PRAGMA foreign_keys = ON", "enable foreign keys");
  std::string changes;
  if (version < 2) {
    changes += "trial status 'superseded' for redone attempts: " + std::to_string(report.relabelled) +
               " trial(s) relabelled from 'aborted'; ";
  }
  if (version < 3)
    changes += "stream digests of " + std::to_string(report.digested) + " trial(s) as they are now; ";
  changes += "per-stream completeness recorded for the trials stored from now on (none for the " +
             std::to_string(Count(db, "SELECT count(*) FROM trials")) + " trial(s) already there)";
  std::fprintf(stderr, "slb store: %s: schema version %d -> %d (%s); the version-%d file was first copied to %s\n",
               db->path().c_str(), version, kSchemaVersion, changes.c_str(), version, report.backup_path.c_str());
  return report;
}

}  // namespace slb::store
