// The on-disk format of an slbalance database: SQLite, identified by PRAGMA application_id =
// kApplicationId, versioned by PRAGMA user_version = kSchemaVersion. The tables are documented
// column by column (with units and frames) in lib/store/SCHEMA.md.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "store/sqlite.h"

namespace slb::store {

/// "SLBA" in ASCII, stored big-endian at offset 68 of the database header.
inline constexpr int32_t kApplicationId = 0x534C4241;
/// The schema this software writes and reads. A database with a larger user_version is refused;
/// one with a smaller version (down to kOldestSchemaVersion) is read as it is when opened
/// read-only, and migrated (after a backup copy, migrate.h) when opened read-write.
inline constexpr int kSchemaVersion = 4;
inline constexpr int kOldestSchemaVersion = 1;

struct OpenOptions {
  /// Open without write access (analysis, report); the file must exist and be an slbalance
  /// database of a supported version.
  bool read_only{false};
  /// How long a statement waits for a lock held by another connection before failing, ms.
  /// Small so that a database held by another writer is reported promptly.
  int busy_timeout_ms{250};
  /// Once open, how long a statement waits for a lock held by another connection, ms: the
  /// Recorder's batch commits (a few ms), readers' checkpoints, and another tool's write
  /// transaction (an sqlite3 shell, a script). Long: a FinishTrial or EndSession must not fail,
  /// leaving the session open, because someone held the database for a few seconds.
  int operation_busy_timeout_ms{60'000};
  /// Check the file with PRAGMA quick_check before anything else (verify.h; skipped when the file
  /// is exactly as it was last verified). Off only for tests that need to read a damaged file.
  bool verify{true};
  /// A second connection of a process that already holds this database's writer lock (the
  /// Recorder's writer thread): the file is known to be ours, so no header check and no lock.
  bool secondary{false};
};

/// Opens (and in read-write mode creates, if the file is new or empty) an slbalance database:
/// WAL journal, synchronous=NORMAL, foreign_keys=ON, the busy timeout of `options`. lib/store's own
/// (it returns the raw connection): the rest of the toolkit opens a Database.
/// Throws slb::Error naming the file, and leaves the file as it was, when it is not an SQLite
/// database, is another application's database, has a newer schema version, is corrupt
/// (verify.h: PRAGMA quick_check, with the read-only recovery in the message), or is locked by
/// another writer. A read-write open of an older schema migrates it (migrate.h, after a copy).
/// A read-only open of a WAL database whose folder is not writable and that has no -shm (read-only
/// media) reads it as immutable when its -wal is empty, and refuses it otherwise.
/// Locking is checked two ways, in this order:
///  1. read-write opens (not ":memory:", not `secondary`) take the exclusive flock of FileLock
///     on "<path>.lock" and the returned connection holds it until it is closed, so a second
///     writer (another process or another primary connection) is refused;
///  2. a `BEGIN IMMEDIATE` probe, which fails after busy_timeout_ms when any other connection
///     (e.g. the sqlite3 shell) holds the write lock.
std::unique_ptr<Connection> OpenDatabase(const std::string& path, const OpenOptions& options = {});

/// Current UTC time as ISO 8601 with milliseconds, "2026-12-13T08:00:00.123Z".
std::string UtcNow();

}  // namespace slb::store
