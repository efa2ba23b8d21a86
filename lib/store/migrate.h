// Schema migrations, applied when a database of an older version is opened read-write (read-only
// opens read old versions as they are). A file is never rewritten without a copy: before the first
// change the whole database (with what its WAL holds) is copied with SQLite's backup API to
// "<file>.v<N>.bak" (or .v<N>.bak.2, ... when that exists), and a line on stderr says so.
//
// v1 -> v2: trials.status gains 'superseded' (a done attempt replaced by a redo; v1 stored those as
// 'aborted', the same as an operator abort). The trials table is rebuilt with the new CHECK as
// SQLite's documented 12-step procedure does (https://www.sqlite.org/lang_altertable.html,
// "Making Other Kinds Of Table Schema Changes": foreign keys off, new table, copy, drop, rename,
// indexes and views again, foreign_key_check, all in one transaction); then every 'aborted' trial
// named by a `superseded` event (the v1 runner wrote one for each superseded attempt, and only for
// those) becomes 'superseded'. Operator aborts stay 'aborted'.
//
// v2 -> v3: the table stream_digests (digests.h), filled for every trial that is not running from its
// rows as they are at the migration (a version-2 file has no record of what was committed: damage
// older than the migration is not seen; `PRAGMA integrity_check` before migrating is the one check).
#pragma once

#include <string>

namespace slb::store {

class Connection;

struct MigrationReport {
  int from_version{0};
  int to_version{0};
  std::string backup_path;  // the copy of the file as it was before the migration
  int relabelled{0};        // v1 -> v2: trials turned from 'aborted' into 'superseded'
  int digested{0};          // v2 -> v3: trials whose stream digests were computed
};

/// Migrates the open read-write database `db` (holding the writer lock) from `version` to
/// kSchemaVersion, in one transaction per step, after copying the file. Prints the report on stderr.
/// Throws slb::Error naming the file when the copy or a step fails (the file is then unchanged).
MigrationReport MigrateToCurrent(Connection* db, int version);

/// The first of "<path>.v<version>.bak", "<path>.v<version>.bak.2", ... that does not exist.
std::string BackupPathFor(const std::string& path, int version);

}  // namespace slb::store
