#include "lab/stream_tally.h"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>

#include "comm/channels.h"
#include "common/numbers.h"

namespace slb::lab {
namespace {

const char* ChannelOf(store::Stream s) {
  switch (s) {
    case store::Stream::kMocap:
      return comm::kMocapChannel;
    case store::Stream::kForcePlate:
      return comm::kForcePlateChannel;
    case store::Stream::kTreadmill:
      return comm::kTreadmillStatusChannel;
    case store::Stream::kButton:
      return comm::kButtonChannel;
    case store::Stream::kArmStatus:
      return comm::kArmStatusChannel;
    case store::Stream::kArmCommand:
      return comm::kArmCommandChannel;
    case store::Stream::kController:
      return comm::kControllerStatusChannel;
  }
  return "?";
}

// Messages per second of one unit of `s` (comm/channels.h).
double RateHz(store::Stream s) {
  switch (s) {
    case store::Stream::kMocap:
      return comm::kMocapRateHz;
    case store::Stream::kForcePlate:
      return comm::kForcePlateRateHz;
    case store::Stream::kTreadmill:
      return comm::kTreadmillStatusRateHz;
    case store::Stream::kButton:
      return comm::kButtonRateHz;
    case store::Stream::kArmStatus:
      return comm::kArmStatusRateHz;
    case store::Stream::kArmCommand:
      return comm::kArmCommandRateHz;
    case store::Stream::kController:
      return comm::kControllerStatusRateHz;
  }
  return 0;
}

std::string Percent(std::int64_t n, std::int64_t of) {
  char s[32];
  std::snprintf(s, sizeof s, "%.1f %%",
                of > 0 ? 100.0 * static_cast<double>(n) / static_cast<double>(of) : 0.0);
  return s;
}

std::string Ms(double ms) {
  char s[32];
  std::snprintf(s, sizeof s, "%.0f ms", ms);
  return s;
}

}  // namespace

std::string SenderText(std::uint64_t sender_id, std::uint64_t address) {
  std::string text = "sender";
  if (sender_id != 0) {
    char id[24];
    std::snprintf(id, sizeof id, " %016" PRIx64, sender_id);
    text += id;
  }
  const std::string at = comm::AddressText(address);
  if (!at.empty()) text += " at " + at;
  if (sender_id == 0 && at.empty()) text += " (unnamed)";
  return text;
}

void StreamTally::Begin(model::Condition condition, int num_plates, int num_arms, std::int64_t t0_us) {
  condition_ = condition;
  num_plates_ = num_plates;
  num_arms_ = num_arms;
  t0_us_ = t0_us;
  counts_ = {};
  second_sender_.clear();
}

StreamTally::Verdict StreamTally::Arrived(store::Stream stream, const comm::MessageOrigin& origin, int index,
                                          std::int64_t utime_us) {
  Counts& c = counts_[static_cast<std::size_t>(stream)];
  const auto who = std::make_tuple(origin.sender_id, origin.address);
  if (!c.have_first) {
    c.first = who;
    c.have_first = true;
  }
  if (who != c.first) {
    ++c.others[who];
    if (second_sender_.empty()) {
      second_sender_ = std::string(ChannelOf(stream)) + ": " + SenderText(origin.sender_id, origin.address) +
                       " after " + SenderText(std::get<0>(c.first), std::get<1>(c.first));
    }
    return Verdict::kSecondSender;
  }
  ++c.first_messages;
  if (index < 0 || index >= kMaxUnits) index = 0;  // the receiver has refused such a plate or arm
  Unit& u = c.units[static_cast<std::size_t>(index)];
  if (u.any && utime_us <= u.last_utime) {
    ++c.duplicates;
    return Verdict::kDuplicate;
  }
  const double period_us = 1e6 / RateHz(stream);
  const std::int64_t interval = utime_us - (u.any ? u.last_utime : t0_us_);
  if (u.any && interval > 2.0 * period_us) ++u.gaps;
  u.longest_us = std::max(u.longest_us, interval);
  u.last_utime = utime_us;
  u.any = true;
  ++c.arrived;
  return Verdict::kRecord;
}

void StreamTally::Refused(store::Stream stream, Refusal why) {
  ++counts_[static_cast<std::size_t>(stream)].refused[static_cast<std::size_t>(why)];
}

std::vector<store::StreamCompleteness> StreamTally::Finish(
    double duration_s, std::int64_t stop_us, const std::function<std::int64_t(store::Stream)>& stored,
    const CompletenessRules& rules) const {
  std::vector<store::StreamCompleteness> out;
  const bool arms = model::WearsBackpack(condition_), controller = model::ControllerOn(condition_);
  for (std::size_t k = 0; k < store::kNumStreams; ++k) {
    const auto stream = static_cast<store::Stream>(k);
    const Counts& c = counts_[k];
    int units = 1;
    if (stream == store::Stream::kForcePlate) units = num_plates_;
    if (stream == store::Stream::kArmStatus) units = arms ? num_arms_ : 0;
    if (stream == store::Stream::kArmCommand) units = controller ? num_arms_ : 0;
    if (stream == store::Stream::kController) units = controller ? 1 : 0;
    store::StreamCompleteness s;
    s.stream = stream;
    const double d = std::isfinite(duration_s) && duration_s > 0 ? duration_s : 0.0;
    s.expected = static_cast<std::int64_t>(std::floor(d * RateHz(stream))) * units;
    s.arrived = c.arrived;
    s.stored = stored(stream);
    s.duplicates = c.duplicates;
    s.refused_malformed = c.refused[static_cast<std::size_t>(Refusal::kMalformed)];
    s.refused_implausible = c.refused[static_cast<std::size_t>(Refusal::kImplausible)];
    s.refused_foreign = c.refused[static_cast<std::size_t>(Refusal::kForeign)];
    if (c.have_first) {
      s.senders.push_back(store::SenderCount{std::get<0>(c.first), comm::AddressText(std::get<1>(c.first)),
                                             c.first_messages});
    }
    for (const auto& [who, n] : c.others) {
      s.senders.push_back(store::SenderCount{std::get<0>(who), comm::AddressText(std::get<1>(who)), n});
    }
    // The intervals of each unit the stream should have, including a unit never heard (the whole
    // trial) and the time from its last message to the stop.
    std::int64_t longest_us = 0;
    for (int u = 0; u < kMaxUnits; ++u) {
      const Unit& unit = c.units[static_cast<std::size_t>(u)];
      s.gaps += unit.gaps;  // a unit the condition does not need is counted, not judged
      if (u >= units) continue;
      if (!unit.any) {
        longest_us = std::max(longest_us, stop_us - t0_us_);
        continue;
      }
      longest_us = std::max({longest_us, unit.longest_us, stop_us - unit.last_utime});
    }
    s.longest_gap_ms = static_cast<double>(std::max<std::int64_t>(longest_us, 0)) * 1e-3;

    std::vector<std::string> why;
    if (s.expected > 0) {
      const double need = rules.min_fraction * static_cast<double>(s.expected);
      if (static_cast<double>(s.arrived) < need) {
        why.push_back(std::to_string(s.arrived) + " of " + std::to_string(s.expected) +
                      " expected messages arrived (" + Percent(s.arrived, s.expected) + ", below " +
                      FormatNumber(100.0 * rules.min_fraction) + " %)");
      }
      if (s.stored < s.arrived) {
        why.push_back(std::to_string(s.arrived - s.stored) + " accepted message(s) not stored (" +
                      std::to_string(s.stored) + " stored)");
      }
      if (s.longest_gap_ms > rules.max_gap_s * 1e3) {
        why.push_back("a gap of " + Ms(s.longest_gap_ms) + " (limit " + Ms(rules.max_gap_s * 1e3) + ")");
      }
    }
    if (s.duplicates > 0) why.push_back(std::to_string(s.duplicates) + " duplicate message(s)");
    if (s.senders.size() > 1) why.push_back(std::to_string(s.senders.size()) + " senders");
    for (const std::string& w : why) s.missing += (s.missing.empty() ? "" : ", ") + w;
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace slb::lab
