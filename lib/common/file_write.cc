#include "common/file_write.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "common/error.h"

namespace slb {
namespace {

constexpr std::size_t kBufferBytes = 1 << 16;

[[noreturn]] void Fail(const std::filesystem::path& path, const char* what, int err) {
  throw Error(path.string() + ": " + what + " (" + std::strerror(err) + ")");
}

}  // namespace

FileWriter::FileWriter(std::filesystem::path path) : path_(std::move(path)) {
  do {
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  } while (fd_ < 0 && errno == EINTR);
  if (fd_ < 0) Fail(path_, "cannot create the file", errno);
  buffer_.reserve(kBufferBytes);
}

FileWriter::~FileWriter() {
  if (fd_ >= 0) ::close(fd_);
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
    if (n <= 0) Fail(path_, "write failed", n < 0 ? errno : EIO);
    done += static_cast<std::size_t>(n);
  }
}

void FileWriter::Sync() {
  SLB_DEMAND(fd_ >= 0, "FileWriter used after Close()");
  Flush();
  if (::fsync(fd_) != 0) Fail(path_, "cannot sync the file", errno);
}

void FileWriter::Close() {
  SLB_DEMAND(fd_ >= 0, "FileWriter closed twice");
  try {
    Flush();
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
  const int fd = fd_;
  fd_ = -1;
  // close() reports a deferred write error (NFS, some full disks); EINTR leaves the descriptor
  // closed on Linux, so it is not retried.
  if (::close(fd) != 0 && errno != EINTR) Fail(path_, "write failed when the file was closed", errno);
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
