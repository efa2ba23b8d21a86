// What each stream of an LCM trial should have had and what became of it, counted where the
// recorder hears it (lcm_trial.cc): per stream and sender, the messages accepted, refused by
// reason, duplicated, and the gaps between consecutive messages of one plate or arm; at the end,
// store::StreamCompleteness per stream with what makes it not whole (`missing`).
//
// Expected messages: the trial's duration × the stream's nominal rate (comm/channels.h) × its units
// (plates, arms), for the streams the condition needs: motion capture, plates, belt status and
// button always, arm status when the backpack is worn, arm commands and controller status in Comp.
// A stream is not whole when (CompletenessRules) fewer than min_fraction of the expected messages
// arrived or were stored, any accepted message was not stored, an interval between consecutive
// messages of one unit (from the belt's start to the first, from the last to the stop, on the
// senders' stamps) is longer than max_gap_s, any message was a duplicate, or a second sender was heard.
// A second sender of any stream ends the trial (the executor's fault names both): two streams are
// never recorded as one. Senders are told apart by the lab key's sender id and the datagram's source
// (comm::MessageOrigin); on a bus without the key, only by the source.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "comm/bus.h"
#include "model/study.h"
#include "store/completeness.h"
#include "store/samples.h"

namespace slb::lab {

struct CompletenessRules {
  double min_fraction{0.95};  // of the expected messages, arrived and stored
  double max_gap_s{0.25};     // the longest interval between two messages of one plate or arm
};

/// Why the receiver refused a message of a stream (not recorded).
enum class Refusal { kMalformed, kImplausible, kForeign };

class StreamTally {
 public:
  /// Starts counting a trial of `condition`, with `num_plates` plates and `num_arms` arms, whose
  /// belt started at `t0_us` (bus clock).
  void Begin(model::Condition condition, int num_plates, int num_arms, std::int64_t t0_us);

  enum class Verdict { kRecord, kDuplicate, kSecondSender };
  /// A message of `stream` that passed the receiver's checks while the trial records, from
  /// `origin`, of unit `index` (the plate or arm; 0 otherwise), stamped `utime_us` by its sender:
  /// kRecord, or why it must not be recorded.
  Verdict Arrived(store::Stream stream, const comm::MessageOrigin& origin, int index, std::int64_t utime_us);
  void Refused(store::Stream stream, Refusal why);

  /// The first stream heard from a second sender, both senders named ("" while none was).
  const std::string& second_sender() const { return second_sender_; }

  /// The counts of the trial that ran `duration_s` and stopped recording at `stop_us` (bus clock),
  /// with what `stored` says each stream holds in the database, judged by `rules`.
  std::vector<store::StreamCompleteness> Finish(double duration_s, std::int64_t stop_us,
                                                const std::function<std::int64_t(store::Stream)>& stored,
                                                const CompletenessRules& rules) const;

 private:
  struct Unit {  // one plate's or arm's messages from one sender
    std::int64_t last_utime{0};
    std::int64_t gaps{0}, longest_us{0};
    bool any{false};
  };
  // Plates and arms are indexed 0..kMaxUnits-1 (the receiver refuses any other index).
  static constexpr int kMaxUnits = 4;
  struct Counts {
    std::tuple<std::uint64_t, std::uint64_t> first{};  // the stream's sender: the first heard
    bool have_first{false};
    std::int64_t first_messages{0};
    std::map<std::tuple<std::uint64_t, std::uint64_t>, std::int64_t> others;  // (id, address) -> messages
    std::array<Unit, kMaxUnits> units{};                                      // of the first sender
    std::int64_t arrived{0}, duplicates{0};
    std::array<std::int64_t, 3> refused{};
  };
  model::Condition condition_{model::Condition::kHOnly};
  int num_plates_{0}, num_arms_{0};
  std::int64_t t0_us_{0};
  std::array<Counts, store::kNumStreams> counts_{};
  std::string second_sender_;
};

/// "sender 1f2e...9a0b at 127.0.0.1:50123" (either part left out when unknown).
std::string SenderText(std::uint64_t sender_id, std::uint64_t address);

}  // namespace slb::lab
