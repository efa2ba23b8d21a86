#include "common/file_write.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "common/error.h"

namespace slb {
namespace {

constexpr std::size_t kBufferBytes = 1 << 16;

[[noreturn]] void Fail(const std::filesystem::path& path, const char* what, int err) {
  const bool full = err == ENOSPC || err == EDQUOT;
  if (full || err == EIO) {
    throw EnvironmentError(path.string() + ": " + what + " (" + std::strerror(err) + (full ? ": disk full" : "") + ")");
  }
  throw Error(path.string() + ": " + what + " (" + std::strerror(err) + (full ? ": disk full" : "") + ")" +
              (err == ELOOP ? ": it is a symbolic link; outputs are never written through links" : ""));
}

// System folders no output goes into (an `--out` there is a mistake or an attack: the lab's
// processes often run as root).
constexpr const char* kSystemFolders[] = {"/bin", "/boot", "/dev",  "/etc", "/lib", "/lib32", "/lib64",
                                          "/libx32", "/proc", "/root", "/run", "/sbin", "/sys", "/usr", "/var"};
constexpr const char* kAllowedUnder[] = {"/var/tmp", "/run/user", "/usr/local/share"};

bool Under(const std::string& path, const std::string& folder) {
  return path == folder || (path.size() > folder.size() && path.compare(0, folder.size(), folder) == 0 &&
                            path[folder.size()] == '/');
}

}  // namespace

FileWriter::FileWriter(std::filesystem::path path) : path_(std::move(path)) {
  // O_NOFOLLOW: a link planted where an output goes is refused, never written through.
  do {
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, 0644);
  } while (fd_ < 0 && errno == EINTR);
  if (fd_ < 0) Fail(path_, "cannot create the file", errno);
  struct stat st {};
  regular_ = ::fstat(fd_, &st) == 0 && S_ISREG(st.st_mode);  // only a regular file is removed on failure
  buffer_.reserve(kBufferBytes);
}

FileWriter::~FileWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void FileWriter::Abandon() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (regular_) ::unlink(path_.c_str());  // no half (or empty) file is left behind (never a device)
}

void FileWriter::Write(std::string_view bytes) {
  SLB_DEMAND(fd_ >= 0, "FileWriter used after Close()");
  if (buffer_.size() + bytes.size() > kBufferBytes) Flush();
  if (bytes.size() > kBufferBytes) {
    WriteAll(bytes);
  } else {
    buffer_.append(bytes);
  }
}

void FileWriter::Flush() {
  WriteAll(buffer_);
  buffer_.clear();
}

void FileWriter::WriteAll(std::string_view bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      Abandon();
      Fail(path_, "write failed", err);
    }
    done += static_cast<std::size_t>(n);
  }
}

void FileWriter::Sync() {
  SLB_DEMAND(fd_ >= 0, "FileWriter used after Close()");
  Flush();
  if (::fsync(fd_) != 0) {
    const int err = errno;
    Abandon();
    Fail(path_, "cannot sync the file", err);
  }
}

void FileWriter::Close() {
  SLB_DEMAND(fd_ >= 0, "FileWriter closed twice");
  Flush();  // abandons the file when it fails
  const int fd = fd_;
  fd_ = -1;
  // close() reports a deferred write error (NFS, some full disks); EINTR leaves the descriptor
  // closed on Linux, so it is not retried.
  if (::close(fd) != 0 && errno != EINTR) {
    const int err = errno;
    if (regular_) ::unlink(path_.c_str());
    Fail(path_, "write failed when the file was closed", err);
  }
}

void CheckOutputFolder(const std::filesystem::path& folder) {
  if (folder.empty()) throw Error("the output folder is empty");
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::weakly_canonical(std::filesystem::absolute(folder, ec), ec);
  const std::string a = absolute.string();
  bool allowed = false;
  for (const char* ok : kAllowedUnder) allowed = allowed || Under(a, ok);
  if (a == "/" || a.empty()) throw Error(folder.string() + ": refusing to write outputs into the root folder '/'");
  for (const char* system : kSystemFolders) {
    if (!allowed && Under(a, system)) {
      throw Error(folder.string() + ": refusing to write outputs into the system folder " + a + " (under " + system +
                  "); give a folder of your own");
    }
  }
}

std::filesystem::path MakeOutputFolder(const std::filesystem::path& folder) {
  CheckOutputFolder(folder);
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw Error(folder.string() + ": cannot create the output folder (" + ec.message() + ")");
  if (!std::filesystem::is_directory(folder, ec)) throw Error(folder.string() + ": exists and is not a folder");
  return folder;
}

std::filesystem::path MakeOutputSubfolder(const std::filesystem::path& folder,
                                          const std::filesystem::path& sub) {
  if (sub.is_absolute())
    throw Error(sub.string() + ": an output subfolder must be relative to " + folder.string());
  std::filesystem::path at = folder;
  for (const std::filesystem::path& part : sub) {
    if (part == "..")
      throw Error((folder / sub).string() + ": an output subfolder must stay inside " + folder.string());
    if (part.empty() || part == ".") continue;
    at /= part;
    struct stat st {};
    if (::lstat(at.c_str(), &st) == 0) {
      if (S_ISLNK(st.st_mode)) {
        throw Error(at.string() + ": is a symbolic link inside the output folder " + folder.string() +
                    "; outputs are never written through links (remove it)");
      }
      if (!S_ISDIR(st.st_mode)) throw Error(at.string() + ": exists and is not a folder");
      continue;
    }
    if (::mkdir(at.c_str(), 0755) != 0 && errno != EEXIST) {
      Fail(at, "cannot create the output folder", errno);
    }
  }
  return at;
}

void WriteFile(const std::filesystem::path& path, std::string_view bytes) {
  FileWriter out(path);
  out.Write(bytes);
  out.Close();
}

void WriteFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
  const std::filesystem::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  try {
    FileWriter out(tmp);
    out.Write(bytes);
    out.Sync();
    out.Close();
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    Fail(path, "cannot replace the file", err);
  }
  // The rename reaches the disk with its folder.
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  if (const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
}

}  // namespace slb
