// Per trial and stream, what the stream should have had and what became of it, as the recorder
// counted it at the source (SCHEMA.md stream_completeness and stream_senders, since version 4):
// the messages the trial's duration implies at the stream's nominal rate, those that arrived and
// were accepted, those stored, the gaps between consecutive messages, duplicates, the messages
// refused by reason, and who sent them. `missing` says what makes the stream not whole ("" : whole);
// a trial with a stream that is not whole is not `completed` (model::StatusFor). Written in the
// transaction that ends the trial (Database::FinishTrial), read by `session status` and the analysis.
// A trial without rows here was not counted at the source (a C3D import, the in-process lab, a file
// older than version 4); the live LCM runner and `slb import lcm` count every trial.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "store/samples.h"

namespace slb::store {

class Connection;
class Database;

/// The messages of one sender on a stream: the MAC's sender id (message_auth.h; 0 on a bus without
/// the lab key) and the datagrams' source address ("" when the bus does not read its own socket).
struct SenderCount {
  uint64_t sender_id{0};
  std::string address{};  // "a.b.c.d:port"
  int64_t messages{0};
};

struct StreamCompleteness {
  Stream stream{Stream::kMocap};
  int64_t expected{0};       // duration × nominal rate × units (plates, arms); 0: the condition needs none
  int64_t arrived{0};        // accepted while the trial recorded
  int64_t stored{0};         // committed to the stream's table (mocap: frames, not marker rows)
  int64_t gaps{0};           // intervals between consecutive messages (per plate / arm) above 2 periods
  double longest_gap_ms{0};  // the longest interval, including from the belt's start to the first message and
                             // from the last to the stop
  int64_t duplicates{0};     // a message of a time (or frame) already had from its sender
  int64_t refused_malformed{0}, refused_implausible{0}, refused_foreign{0};  // by reason, not recorded
  std::vector<SenderCount> senders{};
  std::string missing{};  // what makes it not whole; "" when whole
};

/// The stream rows of `trial_id`, in Stream order, each with its senders; empty when not counted.
std::vector<StreamCompleteness> ReadCompleteness(Database* db, int64_t trial_id);

/// "mocap_samples: 212 of 532 expected (40 %); ..." for every stream that is not whole; "" when all are.
std::string NotWholeText(const std::vector<StreamCompleteness>& streams);

/// Stores `streams` for `trial_id` on `db` inside the caller's transaction (Database::FinishTrial).
void WriteCompleteness(Connection* db, int64_t trial_id, const std::vector<StreamCompleteness>& streams);

}  // namespace slb::store
