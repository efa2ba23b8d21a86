// Writing an output file, one rule for every writer of the toolkit (reports, exports, sweep results,
// data-file overlays): the file is created or truncated, written, and closed, and a failure at any
// of the three steps is an slb::Error "<file>: <what failed> (<the system's reason>)". The check is
// made through the close: a full disk often shows only when the last buffer is written out, so a
// file is never reported written before it is closed. JSON files have one layout: an indent of
// kJsonIndent spaces and a final newline.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace slb {

/// An output file being written: buffered, closed (and checked) by Close(). Destroying a
/// FileWriter that was not closed closes it without a check (an error is already on its way).
/// A symbolic link at `path` is refused (O_NOFOLLOW: never written through, issue 22); a write,
/// sync or close that fails removes the file (no half or 0-byte output), and a full disk says
/// "disk full".
class FileWriter {
 public:
  /// Creates or truncates `path` (mode 0644 before the umask).
  explicit FileWriter(std::filesystem::path path);
  FileWriter(const FileWriter&) = delete;
  FileWriter& operator=(const FileWriter&) = delete;
  ~FileWriter();

  void Write(std::string_view bytes);
  /// Writes what is buffered and asks the disk to keep it (fsync); throws when that failed.
  void Sync();
  /// Writes what is buffered and closes the file; throws when any write or the close failed.
  void Close();
  const std::filesystem::path& path() const { return path_; }

 private:
  void Flush();
  void WriteAll(std::string_view bytes);
  void Abandon();  // closes and removes the file
  std::filesystem::path path_;
  int fd_{-1};
  bool regular_{false};  // a regular file (removed when a write fails), not a device such as /dev/full
  std::string buffer_;
};

/// `bytes` as the whole content of `path` (FileWriter: created, written, closed, checked).
void WriteFile(const std::filesystem::path& path, std::string_view bytes);

/// `bytes` as the whole content of `path`, replaced whole or not at all: written to a temporary
/// file beside it, synced, renamed over `path` and the folder synced, so a kill or a power cut
/// leaves either the old file or the new one (a sweep shard's result, read again by --resume).
void WriteFileAtomically(const std::filesystem::path& path, std::string_view bytes);

/// An `--out` folder: created (with its parents) and returned; refuses, before creating anything,
/// the root folder and the system folders (/etc, /usr, /var, /proc, ... except /var/tmp), by the
/// folder's absolute path with links resolved.
std::filesystem::path MakeOutputFolder(const std::filesystem::path& folder);
/// `folder` / `sub` (a relative path: "figures", "sub-01/ses-1/motion"), each of its folders created
/// as needed and none of them a symbolic link: a link planted inside an output folder (figures ->
/// /etc) is refused, naming it, never followed; returns the folder.
std::filesystem::path MakeOutputSubfolder(const std::filesystem::path& folder,
                                          const std::filesystem::path& sub);
/// MakeOutputFolder's refusal alone, creating nothing (before the work that fills the folder).
void CheckOutputFolder(const std::filesystem::path& folder);

/// The indent of every JSON file the toolkit writes.
inline constexpr int kJsonIndent = 2;
/// The JSON text of a file: `json` (an nlohmann::json: a template, so lib/common needs no JSON
/// library) dumped with kJsonIndent and a final newline.
template <class Json>
std::string JsonFileText(const Json& json) {
  return json.dump(kJsonIndent) + "\n";
}
template <class Json>
void WriteJsonFile(const std::filesystem::path& path, const Json& json) {
  WriteFile(path, JsonFileText(json));
}

}  // namespace slb
