// The lab key: the secret every process of one lab holds, and that authenticates the lab's
// messages (message_auth.h). 32 random bytes (libsodium's randombytes_buf, the key size of
// crypto_auth_hmacsha512256), kept in a file of one line: the 64 lower-case hex digits of the key
// and a newline. The file must be readable by its owner only (mode 0600 or 0400): a key file that
// its group or anyone else may read is refused, named, before the key is read.
//
// Which key a process uses: --lab-key FILE, else the file named by the environment variable
// SLB_LAB_KEY; with neither, the process refuses to run unless it is told to run without one
// (--insecure-no-lab-key, or SLB_INSECURE_NO_LAB_KEY=1), and then it says so on its start-up line.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace slb::comm {

inline constexpr std::size_t kLabKeyBytes = 32;

struct LabKey {
  std::array<std::uint8_t, kLabKeyBytes> bytes{};
};

/// A fresh key written to `path`, created with mode 0600 (never an existing file: a key is not
/// overwritten). Throws slb::Error naming the file when it exists or cannot be written.
void WriteNewLabKey(const std::filesystem::path& path);

/// The key in `path`. Throws slb::Error naming the file when it cannot be read, when its group or
/// others may read it (its mode named), or when its content is not one line of 64 hex digits.
LabKey ReadLabKey(const std::filesystem::path& path);

/// What a process was told about its key: the --lab-key file ("" = none given) and the
/// --insecure-no-lab-key flag.
struct LabKeyChoice {
  std::filesystem::path file;
  bool insecure{false};
};

/// The key a process runs with: `choice.file`, else SLB_LAB_KEY's file; none (nullopt) when
/// neither names one and insecure running was asked for (`choice.insecure`, or
/// SLB_INSECURE_NO_LAB_KEY=1). Throws slb::Error when no key is named and insecure running was not
/// asked for, or when the key file is refused (ReadLabKey). `*what` (when given) gets the words for
/// the start-up line: "lab key FILE" or the insecure warning.
std::optional<LabKey> ResolveLabKey(const LabKeyChoice& choice, std::string* what = nullptr);

/// The start-up line's words for running without a key.
inline constexpr const char* kInsecureWords =
    "INSECURE: no lab key (--insecure-no-lab-key): messages are not authenticated, anyone on the bus can "
    "command the belt, the arms and the trial";

}  // namespace slb::comm
