#include "store/file_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <utility>

#include "common/error.h"

namespace slb::store {

std::string LockPathFor(const std::string& database_path) { return database_path + ".lock"; }

std::string LockHolder(const std::string& lock_path) {
  struct stat st {};
  if (::stat(lock_path.c_str(), &st) != 0) return "";
  // /proc/locks: "3: FLOCK  ADVISORY  WRITE 9107 fe:00:11264035 0 EOF" (major:minor in hex).
  std::ifstream locks("/proc/locks");
  std::string line;
  while (std::getline(locks, line)) {
    std::istringstream in(line);
    std::string n, kind, mode, access, pid, file;
    if (!(in >> n >> kind >> mode >> access)) continue;
    if (access == "->") continue;  // a waiter, not the holder
    if (!(in >> pid >> file) || kind != "FLOCK" || access != "WRITE") continue;
    unsigned major = 0, minor = 0;
    unsigned long long inode = 0;
    if (std::sscanf(file.c_str(), "%x:%x:%llu", &major, &minor, &inode) != 3) continue;
    if (inode != st.st_ino || major != ::major(st.st_dev) || minor != ::minor(st.st_dev)) continue;
    std::ifstream cmd("/proc/" + pid + "/cmdline", std::ios::binary);
    std::string args((std::istreambuf_iterator<char>(cmd)), std::istreambuf_iterator<char>());
    while (!args.empty() && args.back() == '\0') args.pop_back();
    for (char& c : args) c = c == '\0' ? ' ' : c;
    return "pid " + pid + (args.empty() ? "" : " (" + args + ")");
  }
  return "";
}

FileLock::FileLock(FileLock&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), lock_path_(std::move(other.lock_path_)) {}

FileLock& FileLock::operator=(FileLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    lock_path_ = std::move(other.lock_path_);
  }
  return *this;
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the descriptor releases the flock
}

FileLock FileLock::Acquire(const std::string& database_path, const std::string& lock_path) {
  const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    std::string hint;
    if (err == EROFS || err == EACCES || err == EPERM) {
      hint = " (read-only media or folder? reading works without the lock: slb report, "
             "slb session status and slb export open the database read-only)";
    }
    throw Error(database_path + ": cannot open the writer lock file " + lock_path + ": " +
                std::strerror(err) + hint);
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd);
    if (err == EWOULDBLOCK) {
      const std::string holder = LockHolder(lock_path);
      throw Error(database_path + ": the database is locked by another writer (the lock file " + lock_path +
                  " is held by " + (holder.empty() ? "another slbalance process or connection" : holder) +
                  "); close it first. A `slb session run` holds it only while a trial runs and is stored: "
                  "add a participant (`slb participant add`) or set up another session while it waits at its "
                  "prompt or rests");
    }
    throw Error(database_path + ": cannot lock " + lock_path + ": " + std::strerror(err));
  }
  FileLock lock;
  lock.fd_ = fd;
  lock.lock_path_ = lock_path;
  return lock;
}

FileLock FileLock::TryAcquire(const std::string& lock_path) {
  FileLock lock;
  const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return lock;
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return lock;
  }
  lock.fd_ = fd;
  lock.lock_path_ = lock_path;
  return lock;
}

bool FileLock::WriteNote(const std::string& text) const {
  if (fd_ < 0) return false;
  if (::ftruncate(fd_, 0) != 0) return false;
  const ssize_t n = ::pwrite(fd_, text.data(), text.size(), 0);
  return n == static_cast<ssize_t>(text.size());
}

std::string FileLock::ReadNote(const std::string& lock_path) {
  std::ifstream in(lock_path, std::ios::binary);
  if (!in) return {};
  std::string text;
  std::getline(in, text);  // one line; a note is never longer
  return text;
}

}  // namespace slb::store
