// Writing and reading the sample tables with prepared statements (reused for every row and every
// trial). SampleInserter is what the Recorder's writer thread uses inside its batched
// transactions, on its own connection; InsertSamples writes a batch through a Database (importers,
// tests). The Read* functions return a trial's stream in time order (utime, then insertion order),
// with the Database's cached statements: a worker thread reads through its own Database.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "store/row_hash.h"
#include "store/samples.h"

namespace slb::store {

class Connection;
class Database;
class Statement;
class Transaction;

/// lib/store's own (the Recorder; on a connection of lib/store): one prepared INSERT per stream.
class SampleInserter {
 public:
  explicit SampleInserter(Connection* db);
  SampleInserter(const SampleInserter&) = delete;
  SampleInserter& operator=(const SampleInserter&) = delete;
  ~SampleInserter();

  // Each returns false, leaving the database unchanged, when the row violates a constraint
  // (unknown trial_id or marker_id, a value out of its documented range); other failures throw.
  bool Insert(const MocapSample& s);
  bool Insert(const ForcePlateSample& s);
  bool Insert(const TreadmillSample& s);
  bool Insert(const ButtonSample& s);
  bool Insert(const ArmStatusSample& s);
  bool Insert(const ArmCommandSample& s);
  bool Insert(const ControllerSample& s);
  bool Insert(const AnySample& s);

 private:
  std::unique_ptr<Statement> mocap_;
  std::unique_ptr<Statement> force_plate_;
  std::unique_ptr<Statement> treadmill_;
  std::unique_ptr<Statement> button_;
  std::unique_ptr<Statement> arm_status_;
  std::unique_ptr<Statement> arm_command_;
  std::unique_ptr<Statement> controller_;
};

/// Streams samples into `db` (read-write) in transactions of its own, for importers that write
/// more rows than fit in memory: a transaction begins at construction; Insert() stores a row (false,
/// and nothing stored, when a constraint refuses it: unknown trial or marker, value out of range);
/// Commit() commits and begins the next one; the destructor rolls back what was not committed.
/// Calls on `db` meanwhile (MarkerId, StartTrial, AddEvent, ...) are part of the open transaction;
/// the Database calls that open their own (AddAnalysisResults, AddMarkers, RecoverInterruptedTrials,
/// SupersedeTrial) must not be made while a SampleWriter is alive. Made inside
/// Database::InOneTransaction, it writes into that transaction: Commit() and Finish() commit nothing
/// (the whole body is kept or none of it).
class SampleWriter {
 public:
  explicit SampleWriter(Database* db);
  SampleWriter(const SampleWriter&) = delete;
  SampleWriter& operator=(const SampleWriter&) = delete;
  ~SampleWriter();

  template <typename Row>
  bool Insert(const Row& row) {
    RequireOpen();
    return inserter_->Insert(row);
  }
  /// Commits the rows inserted so far and begins a new transaction.
  void Commit();
  /// Commits the rows inserted so far; no row may be inserted afterwards.
  void Finish();

 private:
  void RequireOpen() const;
  Database* db_;
  SampleInserter* inserter_;
  std::unique_ptr<Transaction> tx_;
  bool in_callers_{false};  // inside the caller's transaction (InOneTransaction)
  bool finished_{false};
};

/// What InsertSamples did.
struct InsertCounts {
  int64_t written{0};
  int64_t rejected{0};  // rows refused by a constraint (unknown trial or marker, out of range)
};

/// Writes `samples` into `db` (read-write) in one transaction: all of them or, on an I/O error
/// (which throws), none. Rows refused by a constraint are counted and skipped.
InsertCounts InsertSamples(Database* db, const std::vector<AnySample>& samples);

// Every Read* of a finished trial checks what it read against the stream's committed digest
// (digests.h) and throws DigestMismatch, naming the file, the trial and the stream, when the rows are
// not the ones committed; a running trial's streams are read as they are.

/// Rows as stored (marker_id, not name).
std::vector<MocapSample> ReadMocap(Database* db, int64_t trial_id);
/// The trial's motion capture grouped by frame, markers by name (what the analysis wants).
std::vector<MocapFrame> ReadMocapFrames(Database* db, int64_t trial_id);
std::vector<ForcePlateSample> ReadForcePlate(Database* db, int64_t trial_id);
std::vector<TreadmillSample> ReadTreadmill(Database* db, int64_t trial_id);
std::vector<ButtonSample> ReadButton(Database* db, int64_t trial_id);
std::vector<ArmStatusSample> ReadArmStatus(Database* db, int64_t trial_id);
/// The joint positions of arm_status only (about half the cost of ReadArmStatus).
std::vector<ArmJointSample> ReadArmJoints(Database* db, int64_t trial_id);
std::vector<ArmCommandSample> ReadArmCommand(Database* db, int64_t trial_id);
std::vector<ControllerSample> ReadController(Database* db, int64_t trial_id);

/// lib/store's own (digests.cc): the digest of the rows of `stream` stored for `trial_id` now.
StreamDigest ComputeStreamDigest(Connection* db, Stream stream, int64_t trial_id);
/// lib/store's own: the digest of the joint positions of arm_status (what ReadArmJoints reads).
StreamDigest ComputeArmJointsDigest(Connection* db, int64_t trial_id);

/// Rows of `stream` stored for `trial_id`.
int64_t CountSamples(Database* db, Stream stream, int64_t trial_id);
/// Messages of `stream` stored for `trial_id`: its rows, but motion capture's frames (distinct
/// times; a frame is a row per marker). What completeness.h's `stored` counts.
int64_t CountStoredMessages(Database* db, Stream stream, int64_t trial_id);

}  // namespace slb::store
