#include "store/verify.h"

#include <sys/stat.h>

#include <cstdio>
#include <mutex>
#include <set>
#include <sstream>
#include <tuple>
#include <vector>

#include "common/error.h"
#include "store/file_lock.h"
#include "store/sqlite.h"

namespace slb::store {
namespace {

constexpr const char* kNoteTag = "slbalance-verified";
constexpr int kNoteVersion = 1;
// How many of quick_check's messages a refusal quotes.
constexpr int kQuotedProblems = 3;

std::int64_t MtimeNs(const struct stat& st) {
  return static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
}

// Files this process has verified, by path and fingerprint.
struct Memo {
  std::mutex mutex;
  std::set<std::tuple<std::string, std::uint64_t, std::uint64_t, std::int64_t, std::int64_t, std::int64_t,
                      std::int64_t>>
      verified;
  static auto Key(const std::string& path, const FileFingerprint& f) {
    return std::make_tuple(path, f.device, f.inode, f.size, f.mtime_ns, f.wal_size, f.wal_mtime_ns);
  }
};
Memo& ProcessMemo() {
  static Memo memo;
  return memo;
}

void Remember(const std::string& path, const FileFingerprint& f) {
  Memo& memo = ProcessMemo();
  std::lock_guard<std::mutex> lock(memo.mutex);
  memo.verified.insert(Memo::Key(path, f));
}

bool KnownVerified(const std::string& path, const FileFingerprint& f) {
  {
    Memo& memo = ProcessMemo();
    std::lock_guard<std::mutex> lock(memo.mutex);
    if (memo.verified.count(Memo::Key(path, f)) > 0) return true;
  }
  const auto noted = FileFingerprint::FromNote(FileLock::ReadNote(LockPathFor(path)));
  return noted && *noted == f;
}

}  // namespace

std::string FileFingerprint::ToNote() const {
  std::ostringstream out;
  out << kNoteTag << ' ' << kNoteVersion << ' ' << device << ' ' << inode << ' ' << size << ' ' << mtime_ns << ' '
      << wal_size << ' ' << wal_mtime_ns << '\n';
  return out.str();
}

std::optional<FileFingerprint> FileFingerprint::FromNote(const std::string& note) {
  std::istringstream in(note);
  std::string tag;
  int version = 0;
  FileFingerprint f;
  if (!(in >> tag >> version >> f.device >> f.inode >> f.size >> f.mtime_ns >> f.wal_size >> f.wal_mtime_ns)) {
    return std::nullopt;
  }
  if (tag != kNoteTag || version != kNoteVersion) return std::nullopt;
  return f;
}

std::optional<FileFingerprint> Fingerprint(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  FileFingerprint f;
  f.device = static_cast<std::uint64_t>(st.st_dev);
  f.inode = static_cast<std::uint64_t>(st.st_ino);
  f.size = static_cast<std::int64_t>(st.st_size);
  f.mtime_ns = MtimeNs(st);
  struct stat wal {};
  if (::stat((path + "-wal").c_str(), &wal) == 0 && wal.st_size > 0) {
    f.wal_size = static_cast<std::int64_t>(wal.st_size);
    f.wal_mtime_ns = MtimeNs(wal);
  }
  return f;
}

void VerifyDatabase(Connection* db) {
  const std::string& path = db->path();
  const std::optional<FileFingerprint> before = Fingerprint(path);
  // A writer checks every time: what it writes must not go into a damaged file, and a fingerprint
  // (size, mtime) is kept by damage that restores the mtime. A reader may skip a check of the same
  // state: every stream it reads is checked against its digest (digests.h) as it is read.
  if (!db->holds_lock() && before && KnownVerified(path, *before)) return;
  std::vector<std::string> problems;
  try {
    Statement check(db, "PRAGMA quick_check");
    while (check.Step()) problems.push_back(check.ColumnText(0));
  } catch (const SqliteError& e) {
    // SQLite stopped on a page it cannot read: that is the verdict (e.what() has the hint).
    constexpr int kCorrupt = 11, kNotADatabase = 26;  // SQLITE_CORRUPT, SQLITE_NOTADB
    if (e.primary() != kCorrupt && e.primary() != kNotADatabase) throw;
    throw Error(CorruptMessage(path, "PRAGMA quick_check stopped at a page SQLite cannot read, SQLite code " +
                                         std::to_string(e.code())));
  }
  if (problems.size() == 1 && problems[0] == "ok") {
    // Remember the state seen before the check, and only if nothing changed it during the check
    // (a live writer): a changed file is checked again next time.
    if (before && Fingerprint(path) == before) {
      Remember(path, *before);
      // A reader leaves the note too when no writer is active (the lock is free) and the lock file
      // can be written (not on read-only media); a writer notes its file when it closes.
      if (!db->holds_lock()) {
        const FileLock lock = FileLock::TryAcquire(LockPathFor(path));
        if (lock.held() && Fingerprint(path) == before) lock.WriteNote(before->ToNote());
      }
    }
    return;
  }
  std::string quoted;
  for (std::size_t i = 0; i < problems.size() && i < kQuotedProblems; ++i) {
    quoted += (i > 0 ? "; " : "") + problems[i];
  }
  throw Error(CorruptMessage(
      path, "PRAGMA quick_check: " + quoted +
                (problems.size() > kQuotedProblems ? "; " + std::to_string(problems.size()) + " problems in all" : "")));
}

void RecordVerified(const std::string& path, const FileLock* lock) {
  const std::optional<FileFingerprint> now = Fingerprint(path);
  if (!now) return;
  Remember(path, *now);
  if (!lock->WriteNote(now->ToNote())) {
    std::fprintf(stderr, "slb store: %s: could not note the verified state in %s; the next open checks it again\n",
                 path.c_str(), lock->path().c_str());
  }
}

}  // namespace slb::store
