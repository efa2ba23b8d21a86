// Every message of the lab authenticated by the lab key (lab_key.h), as it travels: the LCM payload
// is sent unchanged and a trailer follows it in the same LCM message:
//
//   | LCM payload (the type's fingerprint and fields) | "SLB1" | sender id | seq | tag |
//                                                     4 bytes   8 (BE)      8 (BE) 32
//
//   tag = HMAC-SHA-512-256(lab key, channel name ‖ 0x00 ‖ payload ‖ "SLB1" ‖ sender id ‖ seq)
//
// (libsodium's crypto_auth_hmacsha512256; no cryptography of our own). The channel name is in the
// MAC, so a message signed for one channel is refused on another (the belt's status and command
// share a type). The sender id (64 random bits drawn per process, in the signed part) and the
// sequence number (1, 2, ... per process, over all its channels) feed the receiver's replay window
// (replay_window.h). LCM decoders read a type's fields from the front and ignore what follows
// them, so lcm-spy, lcm-logger and the generated Python and Java decoders still show the messages
// (tests/comm/message_auth_test.cc decodes a signed message with the generated Python bindings).
//
// A receiver refuses, counts per channel and reason, and drops: a message without a trailer
// (unsigned), a tag that does not verify (bad_mac: a spoof, another key, a changed byte) and a
// sequence number its window has seen or left behind (replayed). Nothing here allocates per
// message after the set-up (the 1 kHz loops sign and verify).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>
#include <sodium.h>

#include "comm/lab_key.h"
#include "comm/replay_window.h"

namespace slb::comm {

inline constexpr std::size_t kAuthTagBytes = 32;
inline constexpr std::size_t kAuthTrailerBytes = 4 + 8 + 8 + kAuthTagBytes;  // 52
inline constexpr char kAuthMagic[4] = {'S', 'L', 'B', '1'};

enum class AuthFault : int { kUnsigned = 0, kBadMac, kReplayed, kCount };
const char* AuthFaultKey(AuthFault fault);  // "unsigned", "bad_mac", "replayed"

/// One channel's refused messages, by reason.
struct ChannelAuthCounts {
  std::string channel;
  std::uint64_t verified{0};
  std::array<std::uint64_t, static_cast<int>(AuthFault::kCount)> refused{};
  std::uint64_t total_refused() const;
};

/// The lab key's two sides for one process: its own messages signed, others' verified.
class MessageAuth {
 public:
  /// `sender_id` 0: 64 random bits (libsodium's randombytes_buf).
  explicit MessageAuth(const LabKey& key, std::uint64_t sender_id = 0);
  MessageAuth(const MessageAuth&) = delete;
  MessageAuth& operator=(const MessageAuth&) = delete;
  ~MessageAuth();

  std::uint64_t sender_id() const { return sender_id_; }

  /// Writes the trailer of `payload` (`size` bytes) on `channel` to `trailer`
  /// (kAuthTrailerBytes), with this process's next sequence number.
  void Sign(std::string_view channel, const std::uint8_t* payload, std::size_t size, std::uint8_t* trailer);

  /// Checks a received message (payload and trailer, `size` bytes) on `channel`: the tag, then the
  /// replay window. On success returns true and sets `*payload_size` to the LCM payload's length;
  /// else counts the refusal under `channel` and returns false.
  bool Verify(std::string_view channel, const std::uint8_t* data, std::size_t size,
              std::size_t* payload_size);
  /// Why the last Verify that failed did.
  AuthFault last_fault() const { return last_fault_; }
  /// The sender id of the last message Verify accepted (its signed trailer).
  std::uint64_t last_sender() const { return last_sender_; }

  /// Registers a channel to be counted (the bus does so at each subscription; a channel verified
  /// without one is counted under "(other)").
  void Count(std::string_view channel);
  const std::vector<ChannelAuthCounts>& counts() const { return counts_; }
  std::uint64_t refused() const;

 private:
  void Tag(std::string_view channel, const std::uint8_t* payload, std::size_t size, const std::uint8_t* head,
           std::uint8_t* tag) const;
  ChannelAuthCounts& CountsOf(std::string_view channel);

  // HMAC's keyed state (the key's inner and outer pads hashed once), copied per message.
  crypto_auth_hmacsha512256_state keyed_;
  std::uint64_t sender_id_;
  std::uint64_t seq_{0};
  ReplayWindow window_;
  AuthFault last_fault_{AuthFault::kUnsigned};
  std::uint64_t last_sender_{0};
  std::vector<ChannelAuthCounts> counts_;
};

/// {"verified": n, "refused": n, "refused_by_channel": {channel: {reason: n}}} (channels and
/// reasons with a refusal only), for a process's summary; {"insecure": true} without a key.
nlohmann::json ToJson(const MessageAuth* auth);

}  // namespace slb::comm
