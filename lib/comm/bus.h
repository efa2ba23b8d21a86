// The lab's LCM bus as a process sees it: LCM publishes, and we receive. On a udpm:// URL the
// datagrams are read from our own multicast socket (bound and joined as liblcm's udpm provider
// does: the group and port of the URL, SO_REUSEADDR + SO_REUSEPORT, a 2 MB receive buffer or the
// URL's recv_buf_size) and parsed by LcmDatagramParser, so no datagram ever reaches liblcm's
// receive thread, which a single hostile datagram can crash (lcm_datagram.h). liblcm opens its own
// receive socket only on its first subscription or handle call (lcm_udpm.c, _setup_recv_parts),
// and a Bus never makes either on a udpm URL. Any other URL (memq:// in tests, file://) is received
// through liblcm, whose sizes are then checked by the subscriber (safe_decode.h).
//
// Messages go to the subscribers of their exact channel name (no regular expressions), in the
// thread that calls Handle / HandleReady; nothing here allocates per short message.
//
// With the lab key (lab_key.h) every message this bus publishes is signed and every message it
// receives is verified before a subscriber sees it (message_auth.h: the MAC and the replay window,
// the refusals counted per channel and reason); without one, messages go and come as they are.
#pragma once

#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "comm/bus_trust.h"
#include "comm/lcm_datagram.h"
#include "comm/message_auth.h"

namespace slb::comm {

/// A subscriber of one channel. Deliver gets every whole message; Refuse every datagram on the
/// channel that was refused before it became a message (the bus-level fault, DatagramFaultName).
class MessageSink {
 public:
  virtual ~MessageSink() = default;
  virtual void Deliver(const void* data, std::uint32_t size) = 0;
  virtual void Refuse(DatagramFault fault) = 0;
};

/// {"datagrams", "messages", "unsubscribed", "refused", "refused_by_reason": {reason: n}} (reasons
/// with a count only), for a process's summary.
nlohmann::json ToJson(const DatagramCounts& counts);
/// {"wrong_sender", "wrong_session", "wrong_trial", "replayed", "bad_time"}: the messages a
/// process's TrialEventInbox refused, as both processes' summaries give them.
nlohmann::json ToJson(const TrustCounts& counts);

/// The parts of an LCM URL a receiver needs (udpm://GROUP:PORT?opt=value&...).
struct UdpmAddress {
  std::string group{"239.255.76.67"};
  int port{7667};
  int recv_buf_bytes{0};  // 0: LCM's default, 2 MB
};
/// Reads a udpm:// URL; throws slb::Error naming the URL when it is not one.
UdpmAddress ParseUdpmUrl(const std::string& url);

/// Who sent the message a subscriber is being given: the lab key's sender id (message_auth.h, signed:
/// a process holding the key cannot take another's) and the datagram's source (IPv4 address << 16 |
/// port, as the kernel gave it: not signed). 0 where there is none (no key; a bus that does not
/// read its own socket).
struct MessageOrigin {
  std::uint64_t sender_id{0};
  std::uint64_t address{0};
};
/// "a.b.c.d:port" of MessageOrigin::address ("" for 0).
std::string AddressText(std::uint64_t address);

class Bus {
 public:
  /// Opens `url` (throws slb::Error when LCM cannot, or the socket cannot be bound or joined);
  /// with `key`, signs what it publishes and verifies what it receives.
  explicit Bus(const std::string& url, const std::optional<LabKey>& key = std::nullopt);
  ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  /// LCM itself (what it publishes is not signed: the processes publish through Publish).
  lcm::LCM& lcm() { return lcm_; }

  /// Publishes `size` bytes on `channel`, signed when the bus has a key. False when LCM refused.
  bool Publish(const std::string& channel, const void* data, std::size_t size);
  /// Encodes `m` into the bus's own buffer (grown to the largest message yet, then reused) and
  /// publishes it as above.
  template <typename Msg>
  bool Publish(const std::string& channel, const Msg& m) {
    const int n = m.getEncodedSize();
    if (n < 0) return false;
    if (out_.size() < static_cast<std::size_t>(n) + kAuthTrailerBytes) out_.resize(static_cast<std::size_t>(n) + kAuthTrailerBytes);
    if (m.encode(out_.data(), 0, n) != n) return false;
    return PublishInPlace(channel, out_.data(), static_cast<std::size_t>(n));
  }
  /// Publishes the `size` bytes at `buffer`, which has kAuthTrailerBytes more room after them for
  /// the trailer (comm::FixedPublisher: nothing copied, nothing allocated).
  bool PublishInPlace(const std::string& channel, std::uint8_t* buffer, std::size_t size);
  /// The key's signer and verifier (null without a key), for the summaries' counts.
  const MessageAuth* auth() const { return auth_.get(); }
  const std::string& url() const { return url_; }
  /// True when this bus reads its own socket (a udpm:// URL).
  bool own_receiver() const { return fd_ >= 0; }

  void Subscribe(const std::string& channel, MessageSink* sink);
  void Unsubscribe(MessageSink* sink);

  /// Waits up to `timeout_ms` (0: not at all) for one datagram and handles it. 1 when one was
  /// read (whatever became of it), 0 on timeout, -1 on a receive error.
  int Handle(int timeout_ms);
  /// Handles the datagrams already waiting, at most `max` (so a flood cannot hold a 1 kHz loop:
  /// what is left waits in the socket, whose buffer then drops the excess). Returns how many.
  int HandleReady(int max = 256);

  /// How long the message being delivered (its last datagram) waited in the socket before this
  /// process read it, µs: now minus the kernel's receive time (SO_TIMESTAMPNS), so a receiver can
  /// stamp a message's arrival on any of its clocks as `clock now − age` however late its loop read
  /// the socket (the clock exchange's t2 and t4, comm/clock_exchange.h). 0 when the kernel gave no
  /// time (non-udpm URLs), at most kMaxArrivalAgeUs (a step of the wall clock, which the kernel
  /// stamps with, is bounded there). Valid inside a subscriber's Deliver.
  std::int64_t arrival_age_us() const { return arrival_age_us_; }
  static constexpr std::int64_t kMaxArrivalAgeUs = 10'000'000;
  /// The sender of the message being delivered (valid inside a subscriber's handler).
  const MessageOrigin& origin() const { return origin_; }

  /// Datagram-level counts (udpm only; zero otherwise).
  const DatagramCounts& datagrams() const { return parser_.counts(); }

 private:
  struct Route {
    std::string channel;
    MessageSink* sink;
  };
  class LcmTrampoline;
  bool Wanted(std::string_view channel) const;
  void Dispatch(std::string_view channel, const std::uint8_t* data, std::uint32_t size);
  void Refuse(DatagramFault fault, std::string_view channel);
  int ReadOne();

  std::string url_;
  lcm::LCM lcm_;
  int fd_{-1};
  LcmDatagramParser parser_;
  std::vector<Route> routes_;
  std::vector<std::unique_ptr<LcmTrampoline>> trampolines_;  // non-udpm URLs: liblcm subscriptions
  std::vector<std::uint8_t> buffer_;                         // one datagram
  std::unique_ptr<MessageAuth> auth_;                        // with a lab key
  std::vector<std::uint8_t> out_;                            // Publish's encoding buffer
  std::int64_t arrival_age_us_{0};                           // of the datagram last read
  MessageOrigin origin_;                                     // of the datagram being handled
};

}  // namespace slb::comm
