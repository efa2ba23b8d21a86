// Per trial and stream, the digest of the rows as committed (row_hash.h: row count + XXH3-64 of the rows
// in order), in the table stream_digests (SCHEMA.md, since version 3): written in the transaction that
// ends a trial (Database::FinishTrial, AddSkippedTrial, RecoverInterruptedTrials; the 2 -> 3 migration
// for the trials it found), and checked by every reader of a whole stream (sample_io.h's Read*: what
// they read is hashed as it is read and compared; a mismatch throws DigestMismatch naming the trial and
// the stream). Nothing trusts the file's size or mtime: the rows themselves are hashed.
//
// A running trial has no digest yet (its streams are still being written): it is read unverified. So is
// every trial of a version-2 file opened read-only (it is not migrated; the first read-write open adds
// the digests).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/error.h"
#include "store/row_hash.h"
#include "store/samples.h"

namespace slb::store {

class Connection;
class Database;

/// A trial's stream is not what was committed: rows missing, added, changed, or the digest itself
/// missing. what() names the file, the trial, the stream and what differs.
class DigestMismatch : public Error {
 public:
  DigestMismatch(const std::string& message, int64_t trial_id, Stream stream)
      : Error(message), trial_id_(trial_id), stream_(stream) {}
  int64_t trial_id() const { return trial_id_; }
  Stream stream() const { return stream_; }

 private:
  int64_t trial_id_;
  Stream stream_;
};

/// What a reader checks a stream against.
struct CommittedDigest {
  enum class State {
    kUnverifiable,  // running trial, unknown trial, or a pre-version-3 file read as it is
    kCommitted,     // `digest` is what the trial's end committed
    kMissing,       // the trial ended but its digest row is gone (damage or an edit)
  };
  State state{State::kUnverifiable};
  StreamDigest digest;
};

/// What a digest covers: a whole stream, or of arm_status only the columns the analysis reads
/// (utime, arm, q1..q7: ReadArmJoints), so that reading the joints is verified without reading the
/// velocities and torques (stored as stream `arm_status_joints`).
enum class Digested { kWholeStream, kArmJoints };

/// The committed digest of `stream` (or its `part`) of `trial_id` (a cached statement of `db`).
CommittedDigest ReadCommittedDigest(Database* db, Stream stream, int64_t trial_id,
                                    Digested part = Digested::kWholeStream);

/// Throws DigestMismatch when `read` is not `committed` (kCommitted) or the digest is kMissing.
void CheckDigest(Database* db, Stream stream, int64_t trial_id, const CommittedDigest& committed,
                 const StreamDigest& read, Digested part = Digested::kWholeStream);

/// Computes the digests of every stream of `trial_id` from its stored rows and stores them (replacing
/// any), on `db`, inside the caller's transaction. lib/store's own (Database, migration).
void WriteTrialDigests(Connection* db, int64_t trial_id);

/// One stream that does not verify.
struct StreamProblem {
  Stream stream{Stream::kMocap};
  std::string message;  // as DigestMismatch::what()
};

/// Reads every stream of `trial_id` and checks it against its digest (what a reader would): empty
/// when the trial is whole (or unverifiable, see above). SQLite errors on a damaged page are
/// reported as the stream's problem too.
std::vector<StreamProblem> VerifyTrial(Database* db, int64_t trial_id);

}  // namespace slb::store
