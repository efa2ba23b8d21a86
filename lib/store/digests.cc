#include "store/digests.h"

#include <array>

#include "store/database.h"
#include "store/database_access.h"
#include "store/sample_io.h"
#include "store/sqlite.h"

namespace slb::store {
namespace {

constexpr std::array<Stream, kNumStreams> kStreams = {Stream::kMocap,     Stream::kForcePlate, Stream::kTreadmill,
                                                      Stream::kButton,    Stream::kArmStatus,  Stream::kArmCommand,
                                                      Stream::kController};

// The trial's status and the stream's digest row (NULLs when it has none).
constexpr const char* kSelectDigest =
    "SELECT t.status, d.rows, d.xxh3_64 FROM trials t LEFT JOIN stream_digests d "
    "ON d.trial_id = t.id AND d.stream = ? WHERE t.id = ?";

// The stream_digests.stream word of a digest.
const char* DigestName(Stream stream, Digested part) {
  return part == Digested::kArmJoints ? "arm_status_joints" : StreamTable(stream);
}

std::string Where(Database* db, Stream stream, int64_t trial_id, Digested part = Digested::kWholeStream) {
  return db->path() + ": trial " + std::to_string(trial_id) + ", stream " + StreamTable(stream) +
         (part == Digested::kArmJoints ? " (joint positions)" : "");
}

std::string Advice(Database* db) {
  return ": its rows are not the rows committed when the trial ended (the file was damaged or edited); "
         "`slb store verify --db " +
         db->path() + "` lists every such trial, `slb store recover` copies the sound ones to a new file";
}

}  // namespace

CommittedDigest ReadCommittedDigest(Database* db, Stream stream, int64_t trial_id, Digested part) {
  CommittedDigest out;
  if (db->schema_version() < 3) return out;  // a version-2 file read as it is: no digests
  Statement& s = DatabaseAccess::Prepared(db, kSelectDigest);
  ScopedReset reset(&s);
  s.Bind(1, DigestName(stream, part));
  s.Bind(2, trial_id);
  if (!s.Step()) return out;                     // no such trial: nothing to read either
  if (s.ColumnText(0) == "running") return out;  // still being written
  const std::optional<int64_t> rows = s.ColumnOptionalInt64(1);
  const std::optional<std::string> hex = s.ColumnOptionalText(2);
  if (!rows || !hex || !StreamDigest::ParseHash(*hex, &out.digest.xxh3_64)) {
    out.state = CommittedDigest::State::kMissing;
    return out;
  }
  out.digest.rows = *rows;
  out.state = CommittedDigest::State::kCommitted;
  return out;
}

void CheckDigest(Database* db, Stream stream, int64_t trial_id, const CommittedDigest& committed,
                 const StreamDigest& read, Digested part) {
  switch (committed.state) {
    case CommittedDigest::State::kUnverifiable:
      return;
    case CommittedDigest::State::kMissing:
      throw DigestMismatch(Where(db, stream, trial_id, part) + ": the trial ended but its digest is missing" + Advice(db),
                           trial_id, stream);
    case CommittedDigest::State::kCommitted:
      break;
  }
  if (read == committed.digest) return;
  std::string what;
  if (read.rows != committed.digest.rows) {
    what = std::to_string(read.rows) + " rows read, " + std::to_string(committed.digest.rows) + " committed";
  } else {
    what = "the " + std::to_string(read.rows) + " rows read have XXH3-64 " + read.HashHex() + ", the committed " +
           committed.digest.HashHex();
  }
  throw DigestMismatch(Where(db, stream, trial_id, part) + ": " + what + Advice(db), trial_id, stream);
}

void WriteTrialDigests(Connection* db, int64_t trial_id) {
  Statement insert(db, "INSERT OR REPLACE INTO stream_digests(trial_id, stream, rows, xxh3_64) VALUES (?, ?, ?, ?)");
  auto put = [&](const char* name, const StreamDigest& d) {
    insert.Bind(1, trial_id);
    insert.Bind(2, name);
    insert.Bind(3, d.rows);
    insert.Bind(4, d.HashHex());
    insert.Run();
  };
  for (const Stream stream : kStreams) put(StreamTable(stream), ComputeStreamDigest(db, stream, trial_id));
  put(DigestName(Stream::kArmStatus, Digested::kArmJoints), ComputeArmJointsDigest(db, trial_id));
}

std::vector<StreamProblem> VerifyTrial(Database* db, int64_t trial_id) {
  std::vector<StreamProblem> problems;
  for (const Stream stream : kStreams) {
    const CommittedDigest committed = ReadCommittedDigest(db, stream, trial_id);
    if (committed.state == CommittedDigest::State::kUnverifiable) continue;
    try {
      CheckDigest(db, stream, trial_id, committed, ComputeStreamDigest(DatabaseAccess::ConnectionOf(db), stream, trial_id));
    } catch (const DigestMismatch& e) {
      problems.push_back(StreamProblem{stream, e.what()});
    } catch (const SqliteError& e) {
      problems.push_back(StreamProblem{stream, Where(db, stream, trial_id) + ": unreadable: " + e.what()});
    }
  }
  const CommittedDigest joints = ReadCommittedDigest(db, Stream::kArmStatus, trial_id, Digested::kArmJoints);
  if (joints.state != CommittedDigest::State::kUnverifiable) {
    try {
      CheckDigest(db, Stream::kArmStatus, trial_id, joints,
                  ComputeArmJointsDigest(DatabaseAccess::ConnectionOf(db), trial_id), Digested::kArmJoints);
    } catch (const DigestMismatch& e) {
      problems.push_back(StreamProblem{Stream::kArmStatus, e.what()});
    } catch (const SqliteError& e) {
      problems.push_back(StreamProblem{Stream::kArmStatus, Where(db, Stream::kArmStatus, trial_id, Digested::kArmJoints) +
                                                               ": unreadable: " + e.what()});
    }
  }
  return problems;
}

}  // namespace slb::store
