// A full disk on demand: commands run in a private mount namespace (`unshare -m`) with a tmpfs of
// a given size mounted on a folder, made and gone with the namespace (nothing mounted outside it).
// Needs root; a test checks SmallDiskPossible() and skips, saying why, where it is not.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <string>

namespace slb::testing {

inline bool SmallDiskPossible() { return ::geteuid() == 0 && std::system("unshare -m true 2>/dev/null") == 0; }

/// Mounts a tmpfs of `size_kib` KiB on `mount_point` and runs `commands` (sh syntax; inside double
/// quotes, so `$` is written `\\$`) there; the shell's exit status (0: the mount and the script ran).
inline int RunOnSmallDisk(const std::string& mount_point, long size_kib, const std::string& commands) {
  const std::string script =
      "mount -t tmpfs -o size=" + std::to_string(size_kib) + "k tmpfs " + mount_point + " && " + commands;
  return std::system(("unshare -m sh -c \"" + script + "\"").c_str());
}

}  // namespace slb::testing
