#include "comm/message_auth.h"

#include <sodium.h>

#include <cstring>

#include "common/error.h"

namespace slb::comm {
namespace {

void PutBe64(std::uint64_t v, std::uint8_t* out) {
  for (int i = 7; i >= 0; --i) {
    out[i] = static_cast<std::uint8_t>(v & 0xff);
    v >>= 8;
  }
}

std::uint64_t GetBe64(const std::uint8_t* in) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | in[i];
  return v;
}

constexpr const char* kOtherChannels = "(other)";

}  // namespace

const char* AuthFaultKey(AuthFault fault) {
  switch (fault) {
    case AuthFault::kUnsigned:
      return "unsigned";
    case AuthFault::kBadMac:
      return "bad_mac";
    case AuthFault::kReplayed:
      return "replayed";
    case AuthFault::kCount:
      break;
  }
  return "?";
}

std::uint64_t ChannelAuthCounts::total_refused() const {
  std::uint64_t n = 0;
  for (std::uint64_t r : refused) n += r;
  return n;
}

MessageAuth::MessageAuth(const LabKey& key, std::uint64_t sender_id) : sender_id_(sender_id) {
  if (sodium_init() < 0) throw Error("libsodium could not be initialised (sodium_init)");
  crypto_auth_hmacsha512256_init(&keyed_, key.bytes.data(), key.bytes.size());
  while (sender_id_ == 0) randombytes_buf(&sender_id_, sizeof sender_id_);
  counts_.reserve(16);
  Count(kOtherChannels);
}

MessageAuth::~MessageAuth() { sodium_memzero(&keyed_, sizeof keyed_); }

void MessageAuth::Tag(std::string_view channel, const std::uint8_t* payload, std::size_t size,
                      const std::uint8_t* head, std::uint8_t* tag) const {
  crypto_auth_hmacsha512256_state st = keyed_;
  const std::uint8_t nul = 0;
  crypto_auth_hmacsha512256_update(&st, reinterpret_cast<const unsigned char*>(channel.data()),
                                   channel.size());
  crypto_auth_hmacsha512256_update(&st, &nul, 1);
  crypto_auth_hmacsha512256_update(&st, payload, size);
  crypto_auth_hmacsha512256_update(&st, head, kAuthTrailerBytes - kAuthTagBytes);
  crypto_auth_hmacsha512256_final(&st, tag);
}

void MessageAuth::Sign(std::string_view channel, const std::uint8_t* payload, std::size_t size,
                       std::uint8_t* trailer) {
  std::memcpy(trailer, kAuthMagic, 4);
  PutBe64(sender_id_, trailer + 4);
  PutBe64(++seq_, trailer + 12);
  Tag(channel, payload, size, trailer, trailer + 20);
}

bool MessageAuth::Verify(std::string_view channel, const std::uint8_t* data, std::size_t size,
                         std::size_t* payload_size) {
  ChannelAuthCounts& c = CountsOf(channel);
  const auto refuse = [this, &c](AuthFault f) {
    ++c.refused[static_cast<int>(f)];
    last_fault_ = f;
    return false;
  };
  if (size < kAuthTrailerBytes) return refuse(AuthFault::kUnsigned);
  const std::size_t n = size - kAuthTrailerBytes;
  const std::uint8_t* trailer = data + n;
  if (std::memcmp(trailer, kAuthMagic, 4) != 0) return refuse(AuthFault::kUnsigned);
  std::uint8_t tag[kAuthTagBytes];
  Tag(channel, data, n, trailer, tag);
  if (crypto_verify_32(tag, trailer + 20) != 0) return refuse(AuthFault::kBadMac);
  if (!window_.Accept(GetBe64(trailer + 4), GetBe64(trailer + 12))) return refuse(AuthFault::kReplayed);
  ++c.verified;
  last_sender_ = GetBe64(trailer + 4);
  *payload_size = n;
  return true;
}

void MessageAuth::Count(std::string_view channel) {
  for (const ChannelAuthCounts& c : counts_) {
    if (c.channel == channel) return;
  }
  counts_.push_back(ChannelAuthCounts{std::string(channel), 0, {}});
}

ChannelAuthCounts& MessageAuth::CountsOf(std::string_view channel) {
  for (ChannelAuthCounts& c : counts_) {
    if (c.channel == channel) return c;
  }
  return counts_.front();  // kOtherChannels
}

std::uint64_t MessageAuth::refused() const {
  std::uint64_t n = 0;
  for (const ChannelAuthCounts& c : counts_) n += c.total_refused();
  return n;
}

nlohmann::json ToJson(const MessageAuth* auth) {
  if (auth == nullptr) return {{"insecure", true}};
  std::uint64_t verified = 0;
  nlohmann::json by_channel = nlohmann::json::object();
  for (const ChannelAuthCounts& c : auth->counts()) {
    verified += c.verified;
    if (c.total_refused() == 0) continue;
    nlohmann::json reasons = nlohmann::json::object();
    for (int i = 0; i < static_cast<int>(AuthFault::kCount); ++i) {
      if (c.refused[i] > 0) reasons[AuthFaultKey(static_cast<AuthFault>(i))] = c.refused[i];
    }
    by_channel[c.channel] = reasons;
  }
  return {{"verified", verified}, {"refused", auth->refused()}, {"refused_by_channel", by_channel}};
}

}  // namespace slb::comm
