// Replayed messages refused per sender: each authenticated message carries its sender's id and a
// sequence number that the sender increments per message (message_auth.h). A receiver keeps, per
// sender, the highest number taken and a bitmap of the kWindow numbers below it (the anti-replay
// window of IPsec, RFC 4303 §3.4.3 and its Appendix A): a number above the highest is taken and
// slides the window; one inside it is taken once; one below it, or seen before, is refused. A
// message may so arrive out of order by up to kWindow - 1 numbers (a large message's fragments
// complete after later small ones) and is still taken.
//
// The table holds kSenders senders in fixed storage (nothing allocated per message); a new sender
// when it is full takes the place of the one heard from least recently. Only messages whose MAC
// verified reach the window, so only a key holder can add a sender.
#pragma once

#include <array>
#include <cstdint>

namespace slb::comm {

class ReplayWindow {
 public:
  static constexpr int kWindow = 64;
  static constexpr int kSenders = 32;

  /// True (and `seq` remembered) when `seq` was not taken from `sender` before and is not older
  /// than the window; false otherwise. `seq` 0 is never taken (senders count from 1).
  bool Accept(std::uint64_t sender, std::uint64_t seq) {
    if (seq == 0) return false;
    Entry* e = Find(sender);
    ++clock_;
    if (e->sender != sender || !e->used) {  // a new sender: its first number opens the window
      *e = Entry{sender, seq, 1, clock_, true};
      return true;
    }
    e->last_heard = clock_;
    if (seq > e->top) {
      const std::uint64_t shift = seq - e->top;
      e->bits = shift >= kWindow ? 1 : (e->bits << shift) | 1;
      e->top = seq;
      return true;
    }
    const std::uint64_t behind = e->top - seq;
    if (behind >= kWindow) return false;
    const std::uint64_t bit = std::uint64_t{1} << behind;
    if ((e->bits & bit) != 0) return false;
    e->bits |= bit;
    return true;
  }

 private:
  struct Entry {
    std::uint64_t sender{0}, top{0}, bits{0}, last_heard{0};
    bool used{false};
  };
  // The sender's entry, else an unused one, else the least recently heard.
  Entry* Find(std::uint64_t sender) {
    Entry* oldest = &entries_[0];
    for (Entry& e : entries_) {
      if (e.used && e.sender == sender) return &e;
    }
    for (Entry& e : entries_) {
      if (!e.used) return &e;
      if (e.last_heard < oldest->last_heard) oldest = &e;
    }
    return oldest;
  }
  std::array<Entry, kSenders> entries_{};
  std::uint64_t clock_{0};
};

}  // namespace slb::comm
