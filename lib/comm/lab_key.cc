#include "comm/lab_key.h"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/error.h"

namespace slb::comm {
namespace {

void InitSodium() {
  if (sodium_init() < 0) throw Error("libsodium could not be initialised (sodium_init)");
}

std::string ModeText(mode_t mode) {
  char text[8];
  std::snprintf(text, sizeof text, "%04o", static_cast<unsigned>(mode & 07777));
  return text;
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

void WriteNewLabKey(const std::filesystem::path& path) {
  InitSodium();
  LabKey key;
  randombytes_buf(key.bytes.data(), key.bytes.size());
  std::string text;
  for (std::uint8_t b : key.bytes) {
    static constexpr char kHex[] = "0123456789abcdef";
    text += kHex[b >> 4];
    text += kHex[b & 15];
  }
  text += '\n';
  sodium_memzero(key.bytes.data(), key.bytes.size());
  // O_EXCL: never over an existing file (a key in use is not lost); 0600 whatever the umask.
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    throw Error(
        "lab key file '" + path.string() + "': cannot create it (" + std::strerror(errno) +
        (errno == EEXIST ? "; a key is never overwritten: remove it first or choose another name" : "") +
        ")");
  }
  const auto fail = [&](const char* what) {
    const std::string why = std::strerror(errno);
    close(fd);
    std::filesystem::remove(path);
    throw Error("lab key file '" + path.string() + "': " + what + " failed (" + why + ")");
  };
  if (fchmod(fd, 0600) != 0) fail("chmod 0600");
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("write");
    done += static_cast<std::size_t>(n);
  }
  sodium_memzero(text.data(), text.size());
  if (fsync(fd) != 0) fail("fsync");
  if (close(fd) != 0) {
    const std::string why = std::strerror(errno);
    std::filesystem::remove(path);
    throw Error("lab key file '" + path.string() + "': close failed (" + why + ")");
  }
}

LabKey ReadLabKey(const std::filesystem::path& path) {
  const std::string name = "lab key file '" + path.string() + "'";
  // Opened first and checked on the open file (fstat), so the file checked is the file read.
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(name + ": cannot open it (" + std::strerror(errno) + ")");
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    close(fd);
    throw Error(name + ": not a regular file");
  }
  if ((st.st_mode & 077) != 0) {
    close(fd);
    throw Error(
        name + " has mode " + ModeText(st.st_mode) +
        ": its group or others may read it; a lab key must be readable by its owner only (chmod 600 '" +
        path.string() + "')");
  }
  char buf[kLabKeyBytes * 2 + 3] = {};
  std::size_t got = 0;
  while (got < sizeof buf) {
    const ssize_t n = read(fd, buf + got, sizeof buf - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const std::string why = std::strerror(errno);
      close(fd);
      throw Error(name + ": read failed (" + why + ")");
    }
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  close(fd);
  std::size_t len = got;
  if (len > 0 && buf[len - 1] == '\n') --len;
  LabKey key;
  bool ok = len == kLabKeyBytes * 2;
  for (std::size_t i = 0; ok && i < kLabKeyBytes; ++i) {
    const int hi = HexDigit(buf[2 * i]), lo = HexDigit(buf[2 * i + 1]);
    ok = hi >= 0 && lo >= 0;
    key.bytes[i] = static_cast<std::uint8_t>((hi << 4) | lo);
  }
  sodium_memzero(buf, sizeof buf);
  if (!ok) {
    throw Error(name + ", line 1: not a lab key (expected one line of " + std::to_string(kLabKeyBytes * 2) +
                " hex digits, as `slb lab keygen --out FILE` writes)");
  }
  InitSodium();
  return key;
}

std::optional<LabKey> ResolveLabKey(const LabKeyChoice& choice, std::string* what) {
  std::filesystem::path file = choice.file;
  if (file.empty()) {
    const char* env = std::getenv("SLB_LAB_KEY");
    if (env != nullptr && *env != '\0') file = env;
  }
  if (!file.empty()) {
    LabKey key = ReadLabKey(file);
    if (what != nullptr) *what = "lab key " + file.string();
    return key;
  }
  const char* env = std::getenv("SLB_INSECURE_NO_LAB_KEY");
  if (choice.insecure || (env != nullptr && std::string(env) == "1")) {
    if (what != nullptr) *what = kInsecureWords;
    return std::nullopt;
  }
  throw Error(
      "no lab key: pass --lab-key FILE or set SLB_LAB_KEY=FILE (make one with `slb lab keygen --out FILE` "
      "and "
      "copy it to every machine of the lab, mode 0600), or run unauthenticated with --insecure-no-lab-key "
      "(README, Security and safety)");
}

}  // namespace slb::comm
