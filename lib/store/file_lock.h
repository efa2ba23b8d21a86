// An exclusive, non-blocking advisory lock on "<database>.lock" (flock(2)), held by the one process
// that writes a database. The kernel releases it when the process exits, however it exits
// (kill -9 included), so a stale lock cannot outlive a crash. The lock file is left in place on
// close: deleting it would race with another process that has just opened it.
//
// The lock file also carries one line of text, written only by the lock's holder: the fingerprint
// of the database as its last writer left it (verify.h), so the next opener can tell whether
// anything but slbalance has changed the file since it was last checked.
#pragma once

#include <string>

namespace slb::store {

class FileLock {
 public:
  FileLock() = default;
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  FileLock(FileLock&& other) noexcept;
  FileLock& operator=(FileLock&& other) noexcept;
  ~FileLock();

  /// Takes the lock on `lock_path` for `database_path` or throws slb::Error naming the database
  /// and saying that another writer holds it.
  static FileLock Acquire(const std::string& database_path, const std::string& lock_path);

  /// Takes the lock if it is free and the lock file can be opened for writing; an unheld lock
  /// otherwise (never throws). For a reader that wants to leave a note while no writer is active.
  static FileLock TryAcquire(const std::string& lock_path);

  bool held() const { return fd_ >= 0; }
  const std::string& path() const { return lock_path_; }

  /// Replaces the lock file's note with `text` (only while held; false if it cannot be written).
  bool WriteNote(const std::string& text) const;
  /// The note of `lock_path`, empty when the file is absent or unreadable.
  static std::string ReadNote(const std::string& lock_path);

 private:
  int fd_{-1};
  std::string lock_path_;
};

/// "<database_path>.lock".
std::string LockPathFor(const std::string& database_path);

/// Who holds the flock of `lock_path`, from the kernel's own table (Linux /proc/locks: the FLOCK
/// WRITE lock on the file's device and inode, then /proc/<pid>/cmdline): "pid 1234 (slb session
/// run --db study.db --participant P01)"; empty when it cannot be told.
std::string LockHolder(const std::string& lock_path);

}  // namespace slb::store
