// `slb store verify` and `slb store recover` (issue 22): a whole study file checked trial by trial
// against its stream digests (digests.h), optionally with SQLite's PRAGMA integrity_check, and the
// trials that verify copied out of a damaged file into a new one.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "store/digests.h"

namespace slb::store {

/// A trial that does not verify: every stream that differs, or why it could not be read.
struct DamagedTrial {
  int64_t trial_id{0};
  std::vector<StreamProblem> problems;
};

struct StoreVerification {
  std::string path;
  int schema_version{0};
  int trials{0};         // every trial of the file
  int verified{0};       // ended trials whose every stream matches its digest
  int unverifiable{0};   // running trials (and every trial of a version-2 file): no digest yet
  std::vector<DamagedTrial> damaged;
  bool full{false};                           // integrity_check was run
  std::vector<std::string> integrity_check;   // its lines ("ok" alone for a sound file)
  /// No damaged trial and, when full, integrity_check "ok".
  bool whole() const;
};

/// Reads every trial of `path` (opened read-only without the quick_check at open, so that a damaged
/// file can be examined) and checks it against its digests; with `full`, PRAGMA integrity_check too.
/// Throws slb::Error when the file cannot be opened at all (not an slbalance database, unreadable).
StoreVerification VerifyStore(const std::string& path, bool full);

struct StoreRecovery {
  std::string from, to;
  std::vector<int64_t> copied;     // trials copied (each verified in the new file)
  std::vector<DamagedTrial> left;  // trials not copied, with the reason
  int participants{0}, sessions{0}, events{0};
};

/// Creates `to` (which must not exist) and copies into it from `from`: participants, sessions,
/// markers, session events, and every trial whose digests verify with its samples, events and digests,
/// under the same ids. Analyses are not copied (recompute them with slb reanalyze or slb report).
/// Each copied trial is verified again in `to`. Throws slb::Error when `to` exists or `from` is not
/// a version-3 slbalance database.
StoreRecovery RecoverStore(const std::string& from, const std::string& to);

}  // namespace slb::store
